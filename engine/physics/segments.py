"""The closest points of two segments, compiled (numba): box edges against each other,
and the capsule and sphere pairs (a sphere is a segment of length 0)."""

from __future__ import annotations

import math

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


@njit(cache=True)
def round_pairs(pairs, kind, x, rot, radius, height, margin, capsule):
    """Contacts of sphere and capsule pairs (neither a box), one call for all: the closest
    points of their segments (a sphere's is its centre). Returns, for the pairs closer
    than `margin`, their row in `pairs`, the point (on b's surface, half the depth in),
    the normal (b towards a) and the depth. `capsule`: the kind code of a capsule."""
    m = len(pairs)
    row = np.empty(m, dtype=np.int64)
    point, normal, depth = np.empty((m, 3)), np.empty((m, 3)), np.empty(m)
    ends = np.empty((2, 2, 3))
    count = 0
    for r in range(m):
        for s in range(2):
            k = pairs[r, s]
            half = 0.5 * height[k] if kind[k] == capsule else 0.0
            for c in range(3):
                ends[s, 0, c] = x[k, c] - rot[k, c, 1] * half
                ends[s, 1, c] = x[k, c] + rot[k, c, 1] * half
        p, q = closest(ends[0, 0], ends[0, 1], ends[1, 0], ends[1, 1])
        d0, d1, d2 = p[0] - q[0], p[1] - q[1], p[2] - q[2]
        dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        i, j = pairs[r, 0], pairs[r, 1]
        dep = radius[i] + radius[j] - dist
        if dep <= -margin:
            continue
        if dist > 1e-12:
            n0, n1, n2 = d0 / dist, d1 / dist, d2 / dist
        else:
            n0, n1, n2 = 0.0, 1.0, 0.0
        reach = radius[j] - 0.5 * dep
        point[count, 0], point[count, 1], point[count, 2] = q[0] + n0 * reach, q[1] + n1 * reach, q[2] + n2 * reach
        normal[count, 0], normal[count, 1], normal[count, 2] = n0, n1, n2
        depth[count] = dep
        row[count] = r
        count += 1
    return row[:count], point[:count], normal[:count], depth[:count]
