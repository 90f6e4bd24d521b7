"""The sample content's generators: the Low Poly Guy, the twist arm and the synthetic walk
capture. They are users of the engine, not parts of it: each writes a committed file under
`assets/` deterministically (`python -m content.lowpoly_guy assets/lowpoly_guy.glb`)."""
