"""Batched 3-vector helpers, for the small arrays of the physics step and the stacked
arrays of the batched IK, where numpy's general routines cost more in set-up than in
arithmetic."""

from __future__ import annotations

import numpy as np

_NEXT = np.array([1, 2, 0])
_PREV = np.array([2, 0, 1])


def cross(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    """a x b with the components along `axis` (the last, broadcasting like np.cross, or 0
    for component-major (3, ...) arrays); two gathers a side, several times faster than
    np.cross on small arrays."""
    return a.take(_NEXT, axis) * b.take(_PREV, axis) - a.take(_PREV, axis) * b.take(_NEXT, axis)
