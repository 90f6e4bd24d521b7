"""The closest points of two segments, compiled (numba): box edges against each other,
and the capsule and sphere pairs (a sphere is a segment of length 0)."""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def closest(p1, q1, p2, q2):
    """Closest points of segments p1-q1 and p2-q2 (a segment may be a point)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    if a < 1e-12 and e < 1e-12:
        return p1, p2
    if a < 1e-12:
        return p1, p2 + d2 * min(max(f / e, 0.0), 1.0)
    cc = _dot(d1, r)
    if e < 1e-12:
        return p1 + d1 * min(max(-cc / a, 0.0), 1.0), p2
    bb = _dot(d1, d2)
    den = a * e - bb * bb
    s = min(max((bb * f - cc * e) / den, 0.0), 1.0) if den > 1e-12 else 0.0
    t = (bb * s + f) / e
    if t < 0.0:
        t, s = 0.0, min(max(-cc / a, 0.0), 1.0)
    elif t > 1.0:
        t, s = 1.0, min(max((bb - cc) / a, 0.0), 1.0)
    return p1 + d1 * s, p2 + d2 * t
