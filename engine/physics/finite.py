"""The step's last stage, compiled: the first body gone non-finite (position, turn, or a
speed whose square overflows), so a run stops naming it."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def first_non_finite(x, v, w, q) -> int:
    """The index of the first body with a non-finite position or rotation, or a linear or
    angular speed whose square is not finite; -1 if none."""
    for i in range(len(x)):
        sv = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]
        sw = w[i, 0] * w[i, 0] + w[i, 1] * w[i, 1] + w[i, 2] * w[i, 2]
        ok = math.isfinite(sv) and math.isfinite(sw)
        for k in range(3):
            ok = ok and math.isfinite(x[i, k])
        for k in range(4):
            ok = ok and math.isfinite(q[i, k])
        if not ok:
            return i
    return -1
