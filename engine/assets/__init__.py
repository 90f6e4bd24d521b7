"""Asset loaders (glTF 2.0, DirectX .x, BVH), the glTF writer, and the procedural character.
`load_model(path)` picks the reader by file extension."""

from __future__ import annotations

from pathlib import Path

from engine.errors import EngineError


def load_model(path: str | Path):
    """Read a .gltf, .glb, .x or .bvh file into a `Model`; bad files raise EngineError."""
    p = Path(path)
    ext = p.suffix.lower()
    if ext in (".gltf", ".glb"):
        from engine.assets.gltf import load_gltf

        return load_gltf(p)
    if ext == ".x":
        from engine.assets.directx import load_x

        return load_x(p)
    if ext == ".bvh":
        from engine.assets.bvh import load_bvh

        return load_bvh(p)
    raise EngineError(f"unknown model format '{ext}' (known: .gltf, .glb, .x, .bvh)", str(path))
