"""The iterative contact solver, compiled (numba): sequential impulses on sparse rows,
island by island, in named stages after Box2D v3's solver:

- `prepare`: per contact the normal and two tangents, the lever arms' angular rows,
  each row's response W J^T and effective mass 1 / (J W J^T); `rows` lays them out as
  engine.physics.rows.Rows, the rows' two sides (engine.physics.island_kernel.sides,
  the exact islands' layout: body (R, 2), J's and W J^T's six numbers on each side)
  with their bounds, three rows per contact;
  nothing couples two contacts but the bodies they share, and no matrix over the scene
  is ever formed;
- `warm_start`: last step's impulses (matched by body pair and anchor point) applied first,
  so a resting pile starts the iterations where the last step ended;
- `solve`: projected Gauss-Seidel per island with the one row update
  (engine.physics.row_sweep, which the exact islands' passes use too: normal impulses
  push only, towards a target speed that lets a gap close this step and no more;
  friction within mu times the normal impulse, a disc) until the largest impulse change
  is under a relative tolerance of the island's largest impulse, or the island's budget;
- `relax` (integrate positions): split impulses on pseudo-velocities, normal rows only
  (the same normal-row update), remove BETA of each depth beyond SLOP without adding
  velocity (no energy gained);
- store impulses: the caller keeps the accumulated impulses for the next warm start.

Velocities are (N + 1, 6), linear then angular; body N (the world, the floor) is the
padded last row: zero inverse mass and inertia.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.joint_kernels import spread
from engine.physics.row_sweep import contact_bounds, sweep
from engine.physics.rows import FRICTION, NORMAL, Rows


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


def rows(a, b, point, normal, x, inv_m, inv_i, mu) -> tuple[Rows, np.ndarray]:
    """The contacts' rows (engine.physics.rows.Rows, the world padded as body N), three
    per contact: the normal (pushing only), then two tangents bound to it with the
    contact's mu (M,); and each row's effective mass (3 M,). Targets and impulses zero."""
    from engine.physics.island_kernel import sides

    lin, ang_a, ang_b, resp_a, resp_b, eff = prepare(a, b, point, normal, x, inv_m, inv_i)
    body, jac, wjt = sides(a, b, lin, ang_a, ang_b, resp_a, resp_b, inv_m, np.zeros((0, 2, 6)),
                           np.zeros((0, 2), dtype=np.int64), inv_i)
    n = len(body)
    lo, hi, bound, mus = contact_bounds(n, len(a), np.ascontiguousarray(mu, dtype=float))
    kind = np.full(n, FRICTION, dtype=np.int64)
    kind[0::3] = NORMAL
    return Rows(kind, body, jac, wjt, np.zeros(n), np.zeros(n), lo, hi, bound, mus, np.zeros(n)), eff.reshape(-1)


def directions(rows: Rows) -> np.ndarray:
    """Each contact's normal and two tangents (M, 3, 3): its rows' linear part on side a."""
    return rows.jac[:, 0, :3].reshape(-1, 3, 3)


def warm_start(rows: Rows, u: np.ndarray) -> None:
    """Apply the rows' accumulated impulses (last step's, matched) to u (N + 1, 6)."""
    spread(rows.body, rows.wjt, rows.lam, 1.0, u)


def solve(rows: Rows, eff: np.ndarray, order: np.ndarray, starts: np.ndarray, u: np.ndarray, tol: float,
          budget: int, most: int) -> tuple[int, np.ndarray]:
    """Projected Gauss-Seidel island by island (contacts order[starts[k]:starts[k+1]]),
    the rows driven to their targets, rows.lam and the velocities u (N + 1, 6) improved in
    place, each island until its largest change is under tol times its largest impulse or
    its share of the budget is spent; returns the passes used in all and, per island,
    whether it converged."""
    return solve_islands(rows.body, rows.jac, rows.wjt, eff, rows.target, rows.lam, rows.lo, rows.hi, rows.bound,
                         rows.mu, u, order, starts, tol, budget, most)


def relax(rows: Rows, eff: np.ndarray, order: np.ndarray, starts: np.ndarray, bias: np.ndarray, n_pad: int,
          tol: float, budget: int, most: int) -> np.ndarray:
    """Split impulses: the pseudo-velocities (n_pad, 6) from the normal rows alone pushing
    towards `bias` (M,: m/s of depth to remove), island by island."""
    return relax_islands(rows.body, rows.jac, rows.wjt, eff, rows.lo, rows.hi, rows.bound, rows.mu, order, starts,
                         np.ascontiguousarray(bias, dtype=float), n_pad, tol, budget, most)


@njit(cache=True)
def _cap(budget, count, most):
    """Passes allowed for an island of `count` contacts: a budget of contact updates
    shared out, at least 8 and at most `most` (small islands converge fully)."""
    return max(8, min(most, budget // max(count, 1)))


@njit(cache=True)
def _largest_normal(lam, order, start, stop):
    """The largest normal impulse of contacts order[start:stop]: the scale of the tolerance."""
    scale = 0.0
    for s in range(start, stop):
        scale = max(scale, lam[3 * order[s]])
    return scale


@njit(cache=True)
def solve_islands(body, jac, wjt, eff, rhs, lam, lo, hi, bound, mu, u, order, starts, tol, budget, most):
    """`solve` on the rows' fields: the compiled loop it and iterative_kernel call."""
    passes = 0
    done = np.zeros(len(starts) - 1, dtype=np.bool_)
    free = len(rhs)   # no rows after the contacts
    for k in range(len(starts) - 1):
        start, stop = starts[k], starts[k + 1]
        for _ in range(_cap(budget, stop - start, most)):
            passes += 1
            biggest = sweep(body, jac, wjt, eff, rhs, lam, lo, hi, bound, mu, u, order, start, stop, free, True)
            if biggest <= tol * _largest_normal(lam, order, start, stop) + 1e-12:
                done[k] = True
                break
    return passes, done


@njit(cache=True)
def relax_islands(body, jac, wjt, eff, lo, hi, bound, mu, order, starts, bias, n_pad, tol, budget, most):
    """`relax` on the rows' fields: the compiled loop it and iterative_kernel call."""
    pu = np.zeros((n_pad, 6))
    lam = np.zeros(3 * len(bias))
    rhs = np.zeros(3 * len(bias))
    for c in range(len(bias)):
        rhs[3 * c] = bias[c]
    for k in range(len(starts) - 1):
        start, stop = starts[k], starts[k + 1]
        for _ in range(_cap(budget, stop - start, most)):
            biggest = sweep(body, jac, wjt, eff, rhs, lam, lo, hi, bound, mu, pu, order, start, stop, len(rhs), False)
            if biggest <= tol * _largest_normal(lam, order, start, stop) + 1e-12:
                break
    return pu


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
