"""A pool's per-frame loops, compiled (numba): sampling a LINEAR track straight into the
pool's pose columns, the rest fills and cross-fades of members' columns, and
local-to-world over every node of every member. The
numpy forms (`sampling.sample_track`, `local_to_world.world_affine_soa`) build a
temporary per operation over (nodes x members) arrays; at a crowd's sizes those
temporaries, not the arithmetic, are the cost. These write into the pool's own arrays,
the same formulas in the same order (float64 arithmetic, stored in the pool's precision;
numpy's error model: a division by zero gives inf or NaN, as numpy does, not an exception).
Imported only by pools of more than one member."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy", inline="always")
def key_span(keys, time):
    """(i, u): the key interval [keys[i], keys[i + 1]] holding `time` (clamped to the
    keys) and the fraction u of the way through it."""
    n = keys.shape[0]
    t = min(max(time, keys[0]), keys[n - 1])
    i = min(np.searchsorted(keys, t, side="right") - 1, n - 2)
    t0 = keys[i]
    return i, (t - t0) / (keys[i + 1] - t0)


@njit(cache=True, error_model="numpy")
def sample_linear(keys, values, theta, inv_sin, nodes, rotation, times, cols, dest) -> None:
    """One LINEAR track at each member's local time into dest[nodes, col] (dest is
    (N, B, dim)); `cols` are the members' columns, times[k] that of cols[k]. Rotations:
    slerp with the track's precomputed angles (keys on one hemisphere); others: lerp."""
    dim = values.shape[2]
    for k in range(cols.shape[0]):
        i, u = key_span(keys, times[k])
        col = cols[k]
        for c in range(nodes.shape[0]):
            node = nodes[c]
            if rotation:
                th = np.float64(theta[c, i, 0])
                inv = np.float64(inv_sin[c, i, 0])
                wa = np.sin((1.0 - u) * th) * inv
                wb = np.sin(u * th) * inv
                for d in range(dim):
                    dest[node, col, d] = wa * values[c, i, d] + wb * values[c, i + 1, d]
            else:
                for d in range(dim):
                    a = np.float64(values[c, i, d])
                    dest[node, col, d] = a + (values[c, i + 1, d] - a) * u


@njit(cache=True, error_model="numpy")
def world_affine(order, parents, T, R, S, rot, tra) -> None:
    """World rotation-scale rot (3, 3, N, B) and translation tra (3, N, B) of every member
    from the local pose (N, B, 3 / 4 / 3): nodes in `order` (parents first), each local
    quaternion turned into its matrix (`quat.to_matrix_soa`'s formulas), its columns
    scaled, then composed with the parent's."""
    for node in order:
        p = parents[node]
        for b in range(T.shape[1]):
            x, y = np.float64(R[node, b, 0]), np.float64(R[node, b, 1])
            z, w = np.float64(R[node, b, 2]), np.float64(R[node, b, 3])
            sx, sy, sz = np.float64(S[node, b, 0]), np.float64(S[node, b, 1]), np.float64(S[node, b, 2])
            m00, m01, m02 = (1 - 2 * (y * y + z * z)) * sx, 2 * (x * y - w * z) * sy, 2 * (x * z + w * y) * sz
            m10, m11, m12 = 2 * (x * y + w * z) * sx, (1 - 2 * (x * x + z * z)) * sy, 2 * (y * z - w * x) * sz
            m20, m21, m22 = 2 * (x * z - w * y) * sx, 2 * (y * z + w * x) * sy, (1 - 2 * (x * x + y * y)) * sz
            t0, t1, t2 = np.float64(T[node, b, 0]), np.float64(T[node, b, 1]), np.float64(T[node, b, 2])
            if p < 0:
                rot[0, 0, node, b], rot[0, 1, node, b], rot[0, 2, node, b] = m00, m01, m02
                rot[1, 0, node, b], rot[1, 1, node, b], rot[1, 2, node, b] = m10, m11, m12
                rot[2, 0, node, b], rot[2, 1, node, b], rot[2, 2, node, b] = m20, m21, m22
                tra[0, node, b], tra[1, node, b], tra[2, node, b] = t0, t1, t2
                continue
            for a in range(3):
                r0, r1, r2 = np.float64(rot[a, 0, p, b]), np.float64(rot[a, 1, p, b]), np.float64(rot[a, 2, p, b])
                tra[a, node, b] = r0 * t0 + r1 * t1 + r2 * t2 + tra[a, p, b]
                rot[a, 0, node, b] = r0 * m00 + r1 * m10 + r2 * m20
                rot[a, 1, node, b] = r0 * m01 + r1 * m11 + r2 * m21
                rot[a, 2, node, b] = r0 * m02 + r1 * m12 + r2 * m22


@njit(cache=True, error_model="numpy")
def fill_rest(nodes, rest, cols, dest) -> None:
    """dest[node, col] = rest[node] for the given nodes and member columns."""
    for node in nodes:
        for col in cols:
            for d in range(rest.shape[1]):
                dest[node, col, d] = rest[node, d]


@njit(cache=True, error_model="numpy")
def blend_into(before, after, cols, weights, rotation) -> None:
    """after[:, col] = `blend.blend`(before[:, col], after[:, col], weight) in place for
    the given columns: lerp, or for rotations `quat.slerp` (short path, normalised
    lerp where the two nearly coincide, renormalised, exact at weights 0 and 1)."""
    for k in range(cols.shape[0]):
        col = cols[k]
        t = weights[k]
        for node in range(after.shape[0]):
            if not rotation:
                for d in range(after.shape[2]):
                    a = np.float64(before[node, col, d])
                    after[node, col, d] = a + (after[node, col, d] - a) * t
                continue
            if t <= 0.0:
                for d in range(4):
                    after[node, col, d] = before[node, col, d]
                continue
            if t >= 1.0:
                continue
            dot = 0.0
            for d in range(4):
                dot += np.float64(before[node, col, d]) * np.float64(after[node, col, d])
            sign = -1.0 if dot < 0 else 1.0
            theta = np.arccos(min(dot * sign, 1.0))
            s = np.sin(theta)
            if s < 1e-6:
                wa, wb = 1.0 - t, t * sign
            else:
                inv = 1.0 / s
                wa, wb = np.sin((1.0 - t) * theta) * inv, np.sin(t * theta) * inv * sign
            q0 = wa * before[node, col, 0] + wb * after[node, col, 0]
            q1 = wa * before[node, col, 1] + wb * after[node, col, 1]
            q2 = wa * before[node, col, 2] + wb * after[node, col, 2]
            q3 = wa * before[node, col, 3] + wb * after[node, col, 3]
            norm = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
            after[node, col, 0], after[node, col, 1] = q0 / norm, q1 / norm
            after[node, col, 2], after[node, col, 3] = q2 / norm, q3 / norm
