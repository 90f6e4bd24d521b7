"""The closest points of two segments, compiled (numba): box edges against each other,
and the capsule and sphere pairs (a sphere is a segment of length 0)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _at(p, d, s):
    """p + d s, element by element (array expressions cost seconds of compile time)."""
    out = np.empty(3)
    for k in range(3):
        out[k] = p[k] + d[k] * s
    return out


@njit(cache=True)
def closest(p1, q1, p2, q2):
    """Closest points of segments p1-q1 and p2-q2 (a segment may be a point)."""
    d1, d2, r = np.empty(3), np.empty(3), np.empty(3)
    for k in range(3):
        d1[k], d2[k], r[k] = q1[k] - p1[k], q2[k] - p2[k], p1[k] - p2[k]
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    if a < 1e-12 and e < 1e-12:
        return p1.copy(), p2.copy()
    if a < 1e-12:
        return p1.copy(), _at(p2, d2, min(max(f / e, 0.0), 1.0))
    cc = _dot(d1, r)
    if e < 1e-12:
        return _at(p1, d1, min(max(-cc / a, 0.0), 1.0)), p2.copy()
    bb = _dot(d1, d2)
    den = a * e - bb * bb
    s = min(max((bb * f - cc * e) / den, 0.0), 1.0) if den > 1e-12 else 0.0
    t = (bb * s + f) / e
    if t < 0.0:
        t, s = 0.0, min(max(-cc / a, 0.0), 1.0)
    elif t > 1.0:
        t, s = 1.0, min(max((bb - cc) / a, 0.0), 1.0)
    return _at(p1, d1, s), _at(p2, d2, t)
