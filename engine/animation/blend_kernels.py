"""The blending rules' stages (engine/animation/mixer.py) compiled (numba) over a pool's arrays,
(N, B, dim) poses written in place for the given member columns: accumulate a sampled
clip by weight (three.js's PropertyMixer.accumulate; for LINEAR tracks sampled in the
same pass), fill a weight sum below 1 from the rest pose, mix an override layer in over
its joints, and sum and apply additive deltas. Rotations mix by short-path slerp, its
weights from a series where the two are close (no trigonometry), from atan2 and sine
elsewhere. Helpers take and return scalars (no array views per element). Imported only
by pools that blend."""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.animation.pool_kernels import key_span

SERIES_FROM = 0.85   # cos of the 4D angle from which slerp's weights use the series
_I = np.arange(1.0, 11.0)
SERIES_U = 1.0 / (_I * (2.0 * _I + 1.0))     # Eberly's coefficients, i = 1..10
SERIES_V = _I / (2.0 * _I + 1.0)


@njit(cache=True, error_model="numpy", inline="always")
def _series(x, s):
    """sin(s theta) / sin(theta) for cos(theta) = x >= 0.85, without trigonometry: the
    first 10 terms of Eberly's series ("A fast and accurate algorithm for computing
    SLERP", 2011), within 4e-14 of the exact value there."""
    xm1 = x - 1.0
    s2 = s * s
    acc = 1.0
    for i in range(9, -1, -1):
        acc = 1.0 + (SERIES_U[i] * s2 - SERIES_V[i]) * xm1 * acc
    return s * acc


@njit(cache=True, error_model="numpy", inline="always")
def _slerp(ax, ay, az, aw, bx, by, bz, bw, t):
    """slerp(a, b, t) on the short path, renormalised; a at t <= 0, b at t >= 1."""
    if t <= 0.0:
        return ax, ay, az, aw
    if t >= 1.0:
        return bx, by, bz, bw
    dot = ax * bx + ay * by + az * bz + aw * bw
    sign = -1.0 if dot < 0 else 1.0
    d = min(dot * sign, 1.0)
    if d >= SERIES_FROM:
        wa, wb = _series(d, 1.0 - t), _series(d, t) * sign
    else:
        s = np.sqrt(1.0 - d * d)
        theta = np.arctan2(s, d)
        wa, wb = np.sin((1.0 - t) * theta) / s, np.sin(t * theta) / s * sign
    x, y, z, w = wa * ax + wb * bx, wa * ay + wb * by, wa * az + wb * bz, wa * aw + wb * bw
    n = 1.0 / np.sqrt(x * x + y * y + z * z + w * w)
    return x * n, y * n, z * n, w * n


@njit(cache=True, error_model="numpy", inline="always")
def _mul(ax, ay, az, aw, bx, by, bz, bw):
    """The Hamilton product a * b."""
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


@njit(cache=True, error_model="numpy", inline="always")
def _mix_value(acc, node, col, src, t, rotation) -> None:
    """acc[node, col] = mix(acc[node, col], src[node, col], t): lerp, or slerp (t in (0, 1])."""
    if rotation:
        x, y, z, w = _slerp(np.float64(acc[node, col, 0]), np.float64(acc[node, col, 1]),
                            np.float64(acc[node, col, 2]), np.float64(acc[node, col, 3]),
                            np.float64(src[node, col, 0]), np.float64(src[node, col, 1]),
                            np.float64(src[node, col, 2]), np.float64(src[node, col, 3]), t)
        acc[node, col, 0], acc[node, col, 1], acc[node, col, 2], acc[node, col, 3] = x, y, z, w
        return
    for d in range(acc.shape[2]):
        a = np.float64(acc[node, col, d])
        acc[node, col, d] = src[node, col, d] if t >= 1.0 else a + (src[node, col, d] - a) * t


@njit(cache=True, error_model="numpy")
def accumulate(values, nodes, cols, weights, acc, cum, rotation) -> None:
    """Each member's sampled `values` (N, B, dim) at `nodes` into acc by its weight."""
    for node in nodes:
        for k in range(cols.shape[0]):
            col = cols[k]
            w = weights[k]
            if w <= 0.0:
                continue
            c = cum[node, col]
            cum[node, col] = c + w
            if c == 0.0:
                for d in range(acc.shape[2]):
                    acc[node, col, d] = values[node, col, d]
            else:
                _mix_value(acc, node, col, values, w / (c + w), rotation)


@njit(cache=True, error_model="numpy")
def accumulate_linear(keys, values, theta, inv_sin, nodes, rotation, times, cols, weights, acc, cum) -> None:
    """A LINEAR track sampled at each member's time (as pool_kernels.sample_clip samples one) and
    accumulated into acc by the member's weight in the same pass (no scratch pose)."""
    for k in range(cols.shape[0]):
        w = weights[k]
        if w <= 0.0:
            continue
        i, u = key_span(keys, times[k])
        col = cols[k]
        for c in range(nodes.shape[0]):
            node = nodes[c]
            cw = cum[node, col]
            cum[node, col] = cw + w
            mix = 1.0 if cw == 0.0 else w / (cw + w)
            if rotation:
                th = np.float64(theta[c, i, 0])
                inv = np.float64(inv_sin[c, i, 0])
                wa = np.sin((1.0 - u) * th) * inv
                wb = np.sin(u * th) * inv
                bx = wa * values[c, i, 0] + wb * values[c, i + 1, 0]
                by = wa * values[c, i, 1] + wb * values[c, i + 1, 1]
                bz = wa * values[c, i, 2] + wb * values[c, i + 1, 2]
                bw = wa * values[c, i, 3] + wb * values[c, i + 1, 3]
                x, y, z, q = _slerp(np.float64(acc[node, col, 0]), np.float64(acc[node, col, 1]),
                                    np.float64(acc[node, col, 2]), np.float64(acc[node, col, 3]),
                                    bx, by, bz, bw, mix)
                acc[node, col, 0], acc[node, col, 1], acc[node, col, 2], acc[node, col, 3] = x, y, z, q
            else:
                for d in range(values.shape[2]):
                    a = np.float64(values[c, i, d])
                    v = a + (values[c, i + 1, d] - a) * u
                    old = np.float64(acc[node, col, d])
                    acc[node, col, d] = v if mix >= 1.0 else old + (v - old) * mix


@njit(cache=True, error_model="numpy")
def fill_from_rest(acc, cum, rest, cols, rotation) -> None:
    """Where the weights so far sum below 1, mix towards the rest pose (N, dim) by
    1 - sum (a node nothing reached becomes rest); resets `cum` for the next blend."""
    dim = acc.shape[2]
    for node in range(acc.shape[0]):
        for col in cols:
            c = cum[node, col]
            cum[node, col] = 0.0
            if c >= 1.0 - 1e-12:
                continue
            if c <= 0.0:
                for d in range(dim):
                    acc[node, col, d] = rest[node, d]
            elif rotation:
                x, y, z, w = _slerp(np.float64(acc[node, col, 0]), np.float64(acc[node, col, 1]),
                                    np.float64(acc[node, col, 2]), np.float64(acc[node, col, 3]),
                                    rest[node, 0], rest[node, 1], rest[node, 2], rest[node, 3], 1.0 - c)
                acc[node, col, 0], acc[node, col, 1], acc[node, col, 2], acc[node, col, 3] = x, y, z, w
            else:
                for d in range(dim):
                    a = np.float64(acc[node, col, d])
                    acc[node, col, d] = a + (rest[node, d] - a) * (1.0 - c)


@njit(cache=True, error_model="numpy")
def override(values, nodes, cols, weights, acc, rotation) -> None:
    """An override layer: acc[node] = mix(acc[node], values[node], weight) at its nodes."""
    for node in nodes:
        for k in range(cols.shape[0]):
            if weights[k] > 0.0:
                _mix_value(acc, node, cols[k], values, min(weights[k], 1.0), rotation)


@njit(cache=True, error_model="numpy")
def add_delta(values, nodes, cols, weights, delta, rotation) -> None:
    """Sum an additive clip's sampled differences into `delta` by weight: vectors
    delta + w v; rotations slerp(delta, delta * v, w) (three.js's accumulateAdditive)."""
    for k in range(cols.shape[0]):
        col = cols[k]
        w = weights[k]
        if w <= 0.0:
            continue
        for node in nodes:
            if not rotation:
                for d in range(delta.shape[2]):
                    delta[node, col, d] += w * values[node, col, d]
                continue
            ax, ay, az, aw = delta[node, col, 0], delta[node, col, 1], delta[node, col, 2], delta[node, col, 3]
            px, py, pz, pw = _mul(ax, ay, az, aw, np.float64(values[node, col, 0]), np.float64(values[node, col, 1]),
                                  np.float64(values[node, col, 2]), np.float64(values[node, col, 3]))
            x, y, z, q = _slerp(ax, ay, az, aw, px, py, pz, pw, w)
            delta[node, col, 0], delta[node, col, 1], delta[node, col, 2], delta[node, col, 3] = x, y, z, q


@njit(cache=True, error_model="numpy")
def apply_delta(acc, delta, cols, rotation) -> None:
    """acc += delta (vectors) or acc = acc * delta (rotations), then delta back to identity."""
    for col in cols:
        for node in range(acc.shape[0]):
            if not rotation:
                for d in range(acc.shape[2]):
                    acc[node, col, d] += delta[node, col, d]
                    delta[node, col, d] = 0.0
                continue
            x, y, z, w = _mul(np.float64(acc[node, col, 0]), np.float64(acc[node, col, 1]),
                              np.float64(acc[node, col, 2]), np.float64(acc[node, col, 3]),
                              delta[node, col, 0], delta[node, col, 1], delta[node, col, 2], delta[node, col, 3])
            acc[node, col, 0], acc[node, col, 1], acc[node, col, 2], acc[node, col, 3] = x, y, z, w
            delta[node, col, 0], delta[node, col, 1], delta[node, col, 2], delta[node, col, 3] = 0.0, 0.0, 0.0, 1.0
