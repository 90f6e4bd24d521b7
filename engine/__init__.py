"""engine: an entity-component framework for character animation and physics.

The packages split the way the seed's modules do: System (`engine.core.system`), ObjectManager
(`engine.core.objects`), Graphics (`engine.graphics`), animation and physics. Importing
`engine` is cheap on purpose: heavy modules (numpy, pyglet) load only when used.

As a library (see `engine.run.sim`)::

    import engine
    with engine.open("games/hw4.yaml", set=["physics.substeps=2"]) as sim:
        sim.step(n=60)
        state = sim.state()                        # the --dump-state object of frame 60
        image = sim.render(width=640, height=360)  # uint8 (360, 640, 3), headless
"""

import os

# The physics solves many small systems a step; BLAS threads only spin against each other
# there (3x slower frames on a busy 2-core machine) and can change rounding between runs.
# Set before numpy loads, so it holds for `engine ...` and for scripts importing engine
# first; a value the user set is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"
__all__ = ["open", "Sim", "__version__"]


def __getattr__(name: str):
    """`engine.open` and `engine.Sim` load `engine.run.sim` (and numpy) on first use."""
    if name in ("open", "Sim"):
        from engine.run import sim

        return getattr(sim, name)
    raise AttributeError(f"module 'engine' has no attribute {name!r}")
