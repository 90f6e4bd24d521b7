"""The iterative contact solver, compiled (numba): sequential impulses on sparse rows,
island by island, in named stages after Box2D v3's solver:

- `prepare`: per contact (the constraint struct, struct-of-arrays: `ContactRows`) the
  normal and two tangents, the lever arms' angular rows, each row's response W J^T and
  effective mass 1 / (J W J^T); nothing couples two contacts but the bodies they share,
  and no matrix over the scene is ever formed;
- `warm_start`: last step's impulses (matched by body pair and anchor point) applied first,
  so a resting pile starts the iterations where the last step ended;
- `solve`: projected Gauss-Seidel per island (friction within mu times the normal
  impulse, a disc; normal impulses push only, towards a target speed that lets a gap close
  this step and no more) until the largest impulse change is under a relative tolerance
  of the island's largest impulse, or the iteration cap;
- `relax` (integrate positions): split impulses on pseudo-velocities, normal rows only,
  remove BETA of each depth beyond SLOP without adding velocity (no energy gained);
- store impulses: the caller keeps the accumulated impulses for the next warm start.

Body -1 (the world, the floor) is the padded row N: zero inverse mass and inertia.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit


class ContactRows(NamedTuple):
    """The prepared constraint struct: per contact, three rows (normal, tangent 1, tangent 2).
    A named tuple, so the compiled stages take it as one argument and read it by name."""

    a: np.ndarray        # (M,) body pushed along +normal
    b: np.ndarray        # (M,) the other body, N for the world
    dirs: np.ndarray     # (M, 3, 3) normal, tangent 1, tangent 2
    ang_a: np.ndarray    # (M, 3, 3) r_a x d per row
    ang_b: np.ndarray    # (M, 3, 3) r_b x d
    resp_a: np.ndarray   # (M, 3, 3) I_a^-1 (r_a x d)
    resp_b: np.ndarray   # (M, 3, 3)
    eff: np.ndarray      # (M, 3) 1 / (J W J^T) per row


@njit(cache=True)
def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _cross_into(out, a, b) -> None:
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def _mat_into(out, m, v) -> None:
    for k in range(3):
        out[k] = m[k, 0] * v[0] + m[k, 1] * v[1] + m[k, 2] * v[2]


@njit(cache=True)
def prepare(a, b, point, normal, x, inv_m, inv_i):
    """The rows' directions, angular parts, responses and effective masses."""
    m = len(a)
    dirs = np.empty((m, 3, 3))
    ang_a, ang_b = np.empty((m, 3, 3)), np.empty((m, 3, 3))
    resp_a, resp_b = np.empty((m, 3, 3)), np.empty((m, 3, 3))
    eff = np.empty((m, 3))
    ra, rb, axis = np.empty(3), np.empty(3), np.zeros(3)
    for c in range(m):
        n = normal[c]
        axis[0] = axis[1] = axis[2] = 0.0   # element by element: array expressions cost seconds of compile
        axis[0 if abs(n[0]) < 0.9 else 1] = 1.0
        d = dirs[c]
        for k in range(3):
            d[0, k] = n[k]
        _cross_into(d[1], n, axis)
        size = np.sqrt(_dot(d[1], d[1]))
        for k in range(3):
            d[1, k] /= size
        _cross_into(d[2], n, d[1])
        ia, ib = a[c], b[c]
        for k in range(3):
            ra[k] = point[c, k] - x[ia, k]
            rb[k] = point[c, k] - x[ib, k]
        for r in range(3):
            _cross_into(ang_a[c, r], ra, d[r])
            _cross_into(ang_b[c, r], rb, d[r])
            _mat_into(resp_a[c, r], inv_i[ia], ang_a[c, r])
            _mat_into(resp_b[c, r], inv_i[ib], ang_b[c, r])
            k = inv_m[ia] + inv_m[ib] + _dot(ang_a[c, r], resp_a[c, r]) + _dot(ang_b[c, r], resp_b[c, r])
            eff[c, r] = 1.0 / k if k > 1e-12 else 0.0
    return dirs, ang_a, ang_b, resp_a, resp_b, eff


@njit(cache=True)
def _rel(rows, c, r, v, w):
    """Row r of contact c: (v_a - v_b) . d + w_a . (r_a x d) - w_b . (r_b x d)."""
    a, b = rows.a[c], rows.b[c]
    d, aa, ab = rows.dirs[c, r], rows.ang_a[c, r], rows.ang_b[c, r]
    va, vb, wa, wb = v[a], v[b], w[a], w[b]
    return ((va[0] - vb[0]) * d[0] + (va[1] - vb[1]) * d[1] + (va[2] - vb[2]) * d[2]
            + _dot(wa, aa) - _dot(wb, ab))


@njit(cache=True)
def _push(rows, c, r, delta, v, w, inv_m):
    a, b = rows.a[c], rows.b[c]
    d, qa, qb = rows.dirs[c, r], rows.resp_a[c, r], rows.resp_b[c, r]
    sa, sb = inv_m[a] * delta, inv_m[b] * delta
    for k in range(3):
        v[a, k] += sa * d[k]
        v[b, k] -= sb * d[k]
        w[a, k] += delta * qa[k]
        w[b, k] -= delta * qb[k]


@njit(cache=True)
def warm_start(rows, lam, v, w, inv_m):
    """Apply the accumulated impulses (M, 3) from the last step."""
    for c in range(len(rows.a)):
        for r in range(3):
            if lam[c, r] != 0.0:
                _push(rows, c, r, lam[c, r], v, w, inv_m)


@njit(cache=True)
def _sweep(rows, order, lo, hi, lam, target, mu, v, w, inv_m):
    """One Gauss-Seidel pass over contacts order[lo:hi] (floor first, then pairs in index
    order: a stack's load travels up it in one pass): friction first (a disc of radius mu
    times the normal impulse), then the normal row; returns the largest change."""
    eff = rows.eff
    biggest = 0.0
    for t in range(lo, hi):
        c = order[t]
        lim = mu[c] * lam[c, 0]
        t1 = lam[c, 1] - _rel(rows, c, 1, v, w) * eff[c, 1]
        t2 = lam[c, 2] - _rel(rows, c, 2, v, w) * eff[c, 2]
        size = np.sqrt(t1 * t1 + t2 * t2)
        if size > lim:
            scale = lim / size if size > 0.0 else 0.0
            t1, t2 = t1 * scale, t2 * scale
        for r in (1, 2):
            new = t1 if r == 1 else t2
            delta = new - lam[c, r]
            if delta != 0.0:
                lam[c, r] = new
                _push(rows, c, r, delta, v, w, inv_m)
                biggest = max(biggest, abs(delta))
        new = max(0.0, lam[c, 0] + (target[c] - _rel(rows, c, 0, v, w)) * eff[c, 0])
        delta = new - lam[c, 0]
        if delta != 0.0:
            lam[c, 0] = new
            _push(rows, c, 0, delta, v, w, inv_m)
            biggest = max(biggest, abs(delta))
    return biggest


@njit(cache=True)
def _cap(budget, count, most):
    """Passes allowed for an island of `count` contacts: a budget of contact updates
    shared out, at least 8 and at most `most` (small islands converge fully)."""
    return max(8, min(most, budget // max(count, 1)))


@njit(cache=True)
def solve(rows, order, starts, lam, target, mu, v, w, inv_m, tol, budget, most):
    """Projected Gauss-Seidel island by island (contacts order[starts[k]:starts[k+1]]),
    each until its largest change is under tol times its largest impulse or its share of
    the budget is spent; returns the passes used in all and, per island, whether it
    converged."""
    passes = 0
    done = np.zeros(len(starts) - 1, dtype=np.bool_)
    for k in range(len(starts) - 1):
        lo, hi = starts[k], starts[k + 1]
        for _ in range(_cap(budget, hi - lo, most)):
            passes += 1
            biggest = _sweep(rows, order, lo, hi, lam, target, mu, v, w, inv_m)
            scale = 0.0
            for s in range(lo, hi):
                scale = max(scale, lam[order[s], 0])
            if biggest <= tol * scale + 1e-12:
                done[k] = True
                break
    return passes, done


@njit(cache=True)
def relax(rows, order, starts, bias, inv_m, n_pad, tol, budget, most):
    """Split impulses: pseudo-velocities (N + 1, 3) twice (linear, angular) from normal
    rows pushing towards `bias` (m/s of depth to remove), island by island."""
    v = np.zeros((n_pad, 3))
    w = np.zeros((n_pad, 3))
    lam = np.zeros(len(bias))
    eff = rows.eff
    for k in range(len(starts) - 1):
        lo, hi = starts[k], starts[k + 1]
        for _ in range(_cap(budget, hi - lo, most)):
            biggest, scale = 0.0, 0.0
            for t in range(lo, hi):
                c = order[t]
                new = max(0.0, lam[c] + (bias[c] - _rel(rows, c, 0, v, w)) * eff[c, 0])
                delta = new - lam[c]
                if delta != 0.0:
                    lam[c] = new
                    _push(rows, c, 0, delta, v, w, inv_m)
                    biggest = max(biggest, abs(delta))
                scale = max(scale, new)
            if biggest <= tol * scale + 1e-12:
                break
    return v, w


@njit(cache=True)
def match(old_keys, old_local, old_impulse, keys, local, reach):
    """Warm start: each contact's impulse (world vector) from last step's contact of the
    same pair (old_keys sorted) whose anchor in body a's frame lies within `reach`, the
    nearest; each old contact is used once."""
    m = len(keys)
    out = np.zeros((m, 3))
    used = np.zeros(len(old_keys), dtype=np.bool_)
    for c in range(m):
        lo = np.searchsorted(old_keys, keys[c])
        best, pick = reach * reach, -1
        s = lo
        while s < len(old_keys) and old_keys[s] == keys[c]:
            if not used[s]:
                d0, d1, d2 = local[c, 0] - old_local[s, 0], local[c, 1] - old_local[s, 1], local[c, 2] - old_local[s, 2]
                dd = d0 * d0 + d1 * d1 + d2 * d2
                if dd < best:
                    best, pick = dd, s
            s += 1
        if pick >= 0:
            used[pick] = True
            for k in range(3):
                out[c, k] = old_impulse[pick, k]
    return out
