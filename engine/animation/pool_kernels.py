"""The pose jobs' compiled loops (numba), for one character or a pool of many, each
writing into arrays the caller owns: sampling every track of a clip (LINEAR, STEP,
CUBICSPLINE) straight into members' pose columns, rest fills and cross-fades of members'
columns, local-to-world over every node of every member, and skin palettes. Arithmetic is
float64 (stored in the pose's precision), with numpy's error model: a division by zero
gives inf or NaN, as numpy does, not an exception. The inputs are checked once by the
callers (`sampling.compile_clip`, `Pool`, `local_to_world`, `palette`), not here."""

from __future__ import annotations

import numpy as np
from numba import njit

# the columns of a packed clip's `meta` rows (sampling.PackedClip)
KEY0, NKEYS, INTERP, SLOT, CHAN0, NCHAN, VAL0, ANG0 = range(8)
LINEAR, STEP, CUBIC = 0, 1, 2


@njit(cache=True, error_model="numpy", inline="always")
def key_span(keys, time):
    """(i, u): the key interval [keys[i], keys[i + 1]] holding `time` (clamped to the
    keys) and the fraction u of the way through it (1 at and past the last key)."""
    n = keys.shape[0]
    t = min(max(time, keys[0]), keys[n - 1])
    i = min(np.searchsorted(keys, t, side="right") - 1, n - 2)
    t0 = keys[i]
    return i, (t - t0) / (keys[i + 1] - t0)


@njit(cache=True, error_model="numpy")
def sample_clip(meta, nodes, data, duration, times, loop, cols, T, R, S) -> None:
    """Every track of a packed clip into T, R, S (N, B, 3 / 4 / 3) at the members'
    columns `cols`, each at its clock times[col]: wrapped into [0, duration) where
    loop[col] (`playback.local_time`), then clamped to the keys. LINEAR lerps (rotations
    slerp with the precomputed angles, keys on one hemisphere), STEP holds, CUBICSPLINE is
    glTF's Hermite form (rotations renormalised); a track of one key holds its value."""
    local = np.empty(cols.shape[0])
    for k in range(cols.shape[0]):
        t = times[cols[k]]
        local[k] = (t % duration if duration > 0 else 0.0) if loop[cols[k]] else t
    for tr in range(meta.shape[0]):
        k0, nk, interp, slot = meta[tr, KEY0], meta[tr, NKEYS], meta[tr, INTERP], meta[tr, SLOT]
        c0, nc, v0, a0 = meta[tr, CHAN0], meta[tr, NCHAN], meta[tr, VAL0], meta[tr, ANG0]
        dest = T if slot == 0 else (R if slot == 1 else S)
        dim = 4 if slot == 1 else 3
        m = 3 if interp == CUBIC else 1
        for k in range(cols.shape[0]):
            col = cols[k]
            if nk == 1:
                mid = dim if interp == CUBIC else 0
                for c in range(nc):
                    base = v0 + c * m * dim + mid
                    for d in range(dim):
                        dest[nodes[c0 + c], col, d] = data[base + d]
                continue
            i, u = key_span(data[k0:k0 + nk], local[k])
            if interp == STEP:
                j = nk - 1 if local[k] >= data[k0 + nk - 1] else i
                for c in range(nc):
                    base = v0 + (c * nk + j) * dim
                    for d in range(dim):
                        dest[nodes[c0 + c], col, d] = data[base + d]
                continue
            dt = data[k0 + i + 1] - data[k0 + i]
            if interp == LINEAR:
                _linear(data, nodes[c0:c0 + nc], v0, a0, nk, i, u, slot == 1, dim, col, dest)
            else:
                _cubic(data, nodes[c0:c0 + nc], v0, nk, i, u, dt, slot == 1, dim, col, dest)


@njit(cache=True, error_model="numpy", inline="always")
def _linear(data, chan_nodes, v0, a0, nk, i, u, rotation, dim, col, dest) -> None:
    for c in range(chan_nodes.shape[0]):
        a = v0 + (c * nk + i) * dim
        b = a + dim
        node = chan_nodes[c]
        if rotation:
            ang = a0 + (c * (nk - 1) + i) * 2
            th, inv = data[ang], data[ang + 1]
            wa, wb = np.sin((1.0 - u) * th) * inv, np.sin(u * th) * inv
            for d in range(dim):
                dest[node, col, d] = wa * data[a + d] + wb * data[b + d]
        else:
            for d in range(dim):
                x = data[a + d]
                dest[node, col, d] = x + (data[b + d] - x) * u


@njit(cache=True, error_model="numpy", inline="always")
def _cubic(data, chan_nodes, v0, nk, i, u, dt, rotation, dim, col, dest) -> None:
    # p(u) = h00 v0 + h10 dt b0 + h01 v1 + h11 dt a1 (glTF appendix C); keys hold
    # (in-tangent, value, out-tangent)
    u2, u3 = u * u, u * u * u
    h00, h10 = 2 * u3 - 3 * u2 + 1, (u3 - 2 * u2 + u) * dt
    h01, h11 = -2 * u3 + 3 * u2, (u3 - u2) * dt
    p = np.empty(4)
    for c in range(chan_nodes.shape[0]):
        k_i = v0 + (c * nk + i) * 3 * dim
        k_j = k_i + 3 * dim
        norm = 0.0
        for d in range(dim):
            p[d] = (h00 * data[k_i + dim + d] + h10 * data[k_i + 2 * dim + d] + h01 * data[k_j + dim + d]
                    + h11 * data[k_j + d])
            norm += p[d] * p[d]
        scale = 1.0 / np.sqrt(norm) if rotation else 1.0
        for d in range(dim):
            dest[chan_nodes[c], col, d] = p[d] * scale


@njit(cache=True, error_model="numpy")
def world_matrices(order, parents, T, R, S, world) -> None:
    """World matrices world (N, B, 4, 4) of every member from the local pose (N, B,
    3 / 4 / 3): nodes in `order` (parents first), each local quaternion turned into its
    matrix (`quat.to_matrix`'s formulas), its columns scaled, then composed with the
    parent's."""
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
            out = world[node, b]
            out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0
            if p < 0:
                out[0, 0], out[0, 1], out[0, 2], out[0, 3] = m00, m01, m02, t0
                out[1, 0], out[1, 1], out[1, 2], out[1, 3] = m10, m11, m12, t1
                out[2, 0], out[2, 1], out[2, 2], out[2, 3] = m20, m21, m22, t2
                continue
            par = world[p, b]
            for a in range(3):
                r0, r1, r2 = np.float64(par[a, 0]), np.float64(par[a, 1]), np.float64(par[a, 2])
                out[a, 3] = r0 * t0 + r1 * t1 + r2 * t2 + par[a, 3]
                out[a, 0] = r0 * m00 + r1 * m10 + r2 * m20
                out[a, 1] = r0 * m01 + r1 * m11 + r2 * m21
                out[a, 2] = r0 * m02 + r1 * m12 + r2 * m22


@njit(cache=True, error_model="numpy")
def palette(world, joints, inverse_bind, out) -> None:
    """Skin matrices out[j, b] = world[joints[j], b] @ inverse_bind[j] for every member
    (out (J, B, 4, 4), or (J, B, 3, 4) for the top three rows only, in any layout)."""
    rows = out.shape[2]
    for j in range(joints.shape[0]):
        ib = inverse_bind[j]
        for b in range(world.shape[1]):
            w = world[joints[j], b]
            o = out[j, b]
            for r in range(3):
                w0, w1, w2, w3 = np.float64(w[r, 0]), np.float64(w[r, 1]), np.float64(w[r, 2]), np.float64(w[r, 3])
                for c in range(4):
                    o[r, c] = w0 * ib[0, c] + w1 * ib[1, c] + w2 * ib[2, c] + w3 * ib[3, c]
            if rows == 4:
                for c in range(4):
                    o[3, c] = ib[3, c]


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
