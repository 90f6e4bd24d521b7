"""Constrained rigid-body dynamics (hw4), in maximal coordinates: one free body per
object, joints as equality constraints solved with Lagrange multipliers (Witkin's
formulation), state in arrays (structure of arrays), never one Python object per body
per step."""
