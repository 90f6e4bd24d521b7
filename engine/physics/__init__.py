"""Constrained rigid-body dynamics (hw4), in maximal coordinates: one free body per
object, joints as equality constraints solved with Lagrange multipliers (Witkin's
formulation), state in arrays (structure of arrays), never one Python object per body
per step."""


def __getattr__(name: str):
    """`engine.physics.World`, imported on first use (scenes without physics never load it)."""
    if name == "World":
        from engine.physics.world import World

        return World
    raise AttributeError(f"module 'engine.physics' has no attribute {name!r}")
