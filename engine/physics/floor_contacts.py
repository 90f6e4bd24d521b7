"""The floor plane y = 0's contacts, compiled (numba, cached; imported by engine.physics.
collide only for a world with a floor): each box corner, sphere bottom and capsule end
sphere's bottom at or under the contact margin, in one pass over the bodies' arrays."""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.segments import round_pairs
from engine.physics.shapes import BOX, CAPSULE, SPHERE


@njit(cache=True)
def _add(out_a, out_p, out_d, count, k, p0, p1, p2, depth):
    """Contact `count` = body k at point p, `depth` deep; returns the next count."""
    out_a[count] = k
    out_p[count, 0], out_p[count, 1], out_p[count, 2] = p0, p1, p2
    out_d[count] = depth
    return count + 1


@njit(cache=True)
def _box_corners(k, x, rot, half, margin, out_a, out_p, out_d, count):
    """Box k's corners under `margin` (corner order: x sign, then y, then z, - before +),
    where its lowest point is."""
    r = rot[k]
    low = x[k, 1] - (abs(r[1, 0]) * half[k, 0] + abs(r[1, 1]) * half[k, 1] + abs(r[1, 2]) * half[k, 2])
    if not low < margin:
        return count
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            for sz in (-1.0, 1.0):
                c0, c1, c2 = sx * half[k, 0], sy * half[k, 1], sz * half[k, 2]
                p1 = x[k, 1] + (r[1, 0] * c0 + r[1, 1] * c1 + r[1, 2] * c2)
                if p1 < margin:
                    count = _add(out_a, out_p, out_d, count, k, x[k, 0] + (r[0, 0] * c0 + r[0, 1] * c1 + r[0, 2] * c2),
                                 p1, x[k, 2] + (r[2, 0] * c0 + r[2, 1] * c1 + r[2, 2] * c2), -p1)
    return count


@njit(cache=True)
def contacts(kind, half, radius, height, inv_mass, x, rot, margin):
    """The floor's contacts of the moving shaped bodies: arrays a, point, depth. Boxes
    first (body order, each one's corners in order), then spheres and capsules (body
    order; a capsule's end at -y in its frame, then at +y); a round body's point is the
    bottom of its (end) sphere, counted where it is under `margin` above the floor."""
    n = len(kind)
    cap = 0
    for k in range(n):
        cap += 8 if kind[k] == BOX else 2
    out_a = np.empty(cap, dtype=np.int64)
    out_p = np.empty((cap, 3))
    out_d = np.empty(cap)
    count = 0
    for k in range(n):
        if kind[k] == BOX and inv_mass[k] > 0.0:
            count = _box_corners(k, x, rot, half, margin, out_a, out_p, out_d, count)
    for k in range(n):
        if not (kind[k] == SPHERE or kind[k] == CAPSULE) or not inv_mass[k] > 0.0:
            continue
        reach = 0.5 * height[k] if kind[k] == CAPSULE else 0.0
        for end in range(1 if kind[k] == SPHERE else 2):
            s = reach if end == 1 else -reach
            c0, c1, c2 = x[k, 0] + s * rot[k, 0, 1], x[k, 1] + s * rot[k, 1, 1], x[k, 2] + s * rot[k, 2, 1]
            depth = radius[k] - c1
            if depth > -margin:
                count = _add(out_a, out_p, out_d, count, k, c0, c1 - radius[k], c2, depth)
    return out_a[:count], out_p[:count], out_d[:count]


@njit(cache=True)
def with_round_pairs(floor, pairs, kind, half, radius, height, inv_mass, x, rot, margin):
    """The floor's contacts (where `floor`) and, where no pair of `pairs` has a box, the
    sphere and capsule pairs' (engine.physics.segments.round_pairs) after them, as one
    contact list a, b, point, normal, depth in one call (a ragdoll's every sub-step).
    Returns whether the pairs were done too: where a pair has a box, only the floor's
    are (the caller does the pairs)."""
    a, p, d = contacts(kind, half, radius, height, inv_mass, x, rot, margin) if floor else (
        np.empty(0, dtype=np.int64), np.empty((0, 3)), np.empty(0))
    done = True
    for r in range(len(pairs)):
        if kind[pairs[r, 0]] == BOX or kind[pairs[r, 1]] == BOX:
            done = False
    nf = len(a)
    if done and len(pairs):
        row, rp, rn, rd = round_pairs(pairs, kind, x, rot, radius, height, margin, CAPSULE)
    else:
        row, rp, rn, rd = np.empty(0, dtype=np.int64), np.empty((0, 3)), np.empty((0, 3)), np.empty(0)
    m = nf + len(row)
    out_a, out_b = np.empty(m, dtype=np.int64), np.full(m, -1, dtype=np.int64)
    point, normal, depth = np.empty((m, 3)), np.zeros((m, 3)), np.empty(m)
    out_a[:nf], point[:nf], depth[:nf] = a, p, d
    normal[:nf, 1] = 1.0
    for c in range(len(row)):
        out_a[nf + c], out_b[nf + c] = pairs[row[c], 0], pairs[row[c], 1]
        for e in range(3):
            point[nf + c, e], normal[nf + c, e] = rp[c, e], rn[c, e]
        depth[nf + c] = rd[c]
    return done, out_a, out_b, point, normal, depth
