"""The one Gauss-Seidel row update of every sparse row solver, compiled (numba, cached;
imported only where it runs): the iterative islands' island-by-island solve
(engine.physics.pgs) and the exact islands' passes (engine.physics.island_kernel.
gauss_seidel) both sweep with it, and the restitution passes read their rows with it.

Rows are engine.physics.rows.Rows' fields, the sides form: row r acts on bodies
body[r, 0] and body[r, 1] (the world padded as the last body, zero inverse mass), with
J's six numbers jac[r, s] and W J^T's wjt[r, s] on each side s, its impulse in lo, hi or
bound to another row's times mu; velocities u are (N + 1, 6) (linear, angular). A
contact is three rows in a row, 3 c (normal) and 3 c + 1, 3 c + 2 (tangents, bound to
the normal); rows after the contacts (joints) follow. A row's update drives it
to rhs[r] - J_r u = 0 through inv_d[r] = 1 / (J W J^T)_rr (0: a row nothing moves):

- the normal row first, its accumulated impulse kept in its box (>= 0: pushing only;
  the split impulses' push-out sweeps these rows alone);
- then both tangents from the same velocities, scaled into the disc of radius mu times
  the normal impulse (`disc`: the one friction model, also the dense solver's);
- a row after the contacts (a joint's: free) in its own bounds.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def speed(body, jac, u, r) -> float:
    """J_r u: row r's velocity."""
    a, b = body[r, 0], body[r, 1]
    out = 0.0
    for e in range(6):
        out += jac[r, 0, e] * u[a, e] + jac[r, 1, e] * u[b, e]
    return out


@njit(cache=True)
def move(body, wjt, u, r, delta) -> None:
    """u += W J_r^T delta: an impulse delta along row r."""
    a, b = body[r, 0], body[r, 1]
    for e in range(6):
        u[a, e] += wjt[r, 0, e] * delta
        u[b, e] += wjt[r, 1, e] * delta


@njit(cache=True)
def disc(t0, t1, lim):
    """Two friction impulses scaled into the disc of radius lim (>= 0) where outside it."""
    size = np.sqrt(t0 * t0 + t1 * t1)
    if size > lim:
        scale = lim / size if size > 0.0 else 0.0
        return t0 * scale, t1 * scale
    return t0, t1


@njit(cache=True)
def box(x, lo, hi):
    """x clamped into [lo, hi]: a bounded row's impulse (a normal row: lo = 0, hi = inf)."""
    return min(max(x, lo), hi)


@njit(cache=True)
def sweep(body, jac, wjt, inv_d, rhs, lam, lo, hi, bound, mu, u, order, start, stop, free, friction,
          omega=1.0) -> float:
    """One Gauss-Seidel pass, improving lam and u in place: the contacts order[start:stop]
    (rows 3 c, then 3 c + 1 and 3 c + 2 where `friction`; without it the normal rows
    alone, the split impulses' pass), then the free rows from `free` to the last, each
    row kept in its bounds (lo, hi, bound, mu per row, engine.physics.rows' fields) by
    `bounded` and `disc`; returns the largest impulse change. `omega`: each row's step
    times this (successive over-relaxation; 1, plain Gauss-Seidel, for the piles). One function, not a call
    per row: a compiled call that takes the arrays costs more than the row's 24 products."""
    biggest = 0.0
    for t in range(start, stop):
        i = 3 * order[t]
        new = bounded(lam[i] + omega * (rhs[i] - speed(body, jac, u, i)) * inv_d[i], lam, i, lo, hi, bound, mu)
        delta = new - lam[i]
        biggest = max(biggest, abs(delta))
        if delta != 0.0:
            lam[i] = new
            move(body, wjt, u, i, delta)
        if not friction:
            continue
        t0 = lam[i + 1] + omega * (rhs[i + 1] - speed(body, jac, u, i + 1)) * inv_d[i + 1]   # both from one u
        t1 = lam[i + 2] + omega * (rhs[i + 2] - speed(body, jac, u, i + 2)) * inv_d[i + 2]
        t0, t1 = disc(t0, t1, mu[i + 1] * max(lam[bound[i + 1]], 0.0))
        # each row's update written out, not through a helper: a compiled helper that sets
        # lam and moves u made the ragdoll's passes four to five times slower (measured)
        delta = t0 - lam[i + 1]
        biggest = max(biggest, abs(delta))
        if delta != 0.0:
            lam[i + 1] = t0
            move(body, wjt, u, i + 1, delta)
        delta = t1 - lam[i + 2]
        biggest = max(biggest, abs(delta))
        if delta != 0.0:
            lam[i + 2] = t1
            move(body, wjt, u, i + 2, delta)
    for r in range(free, len(rhs)):
        new = bounded(lam[r] + omega * (rhs[r] - speed(body, jac, u, r)) * inv_d[r], lam, r, lo, hi, bound, mu)
        delta = new - lam[r]
        biggest = max(biggest, abs(delta))
        if delta != 0.0:
            lam[r] = new
            move(body, wjt, u, r, delta)
    return biggest


@njit(cache=True)
def dense_sweep(k, rhs, lam, inv_d, lo, hi, bound, mu, omega=1.0) -> float:
    """One Gauss-Seidel pass on a dense Delassus matrix k (a Schur complement, where the
    joints' rows are eliminated), the same row update as `sweep` with a row's speed read
    as k_r lambda instead of J_r u: a row alone in its bounds (`bounded`), two
    neighbouring rows bound to the same row (a contact's tangents) both from the same
    impulses and into the disc (`disc`). Returns the largest impulse change."""
    n = len(rhs)
    biggest = 0.0
    i = 0
    while i < n:
        if bound[i] >= 0 and i + 1 < n and bound[i + 1] == bound[i]:
            s0, s1 = 0.0, 0.0
            for j in range(n):
                s0 += k[i, j] * lam[j]
                s1 += k[i + 1, j] * lam[j]
            t0 = lam[i] + omega * (rhs[i] - s0) * inv_d[i]
            t1 = lam[i + 1] + omega * (rhs[i + 1] - s1) * inv_d[i + 1]
            t0, t1 = disc(t0, t1, mu[i] * max(lam[bound[i]], 0.0))
            biggest = max(biggest, abs(t0 - lam[i]), abs(t1 - lam[i + 1]))
            lam[i], lam[i + 1] = t0, t1
            i += 2
            continue
        acc = 0.0
        for j in range(n):
            acc += k[i, j] * lam[j]
        new = bounded(lam[i] + omega * (rhs[i] - acc) * inv_d[i], lam, i, lo, hi, bound, mu)
        biggest = max(biggest, abs(new - lam[i]))
        lam[i] = new
        i += 1
    return biggest


@njit(cache=True)
def contact_bounds(n, m, mu):
    """The bounds of n rows whose first 3 m are m contacts' (mu (m,) each's friction):
    lo, hi, bound, mu per row (engine.physics.rows' fields): a normal row pushing only
    (lo 0), its two tangents bound to it with the contact's mu, the rows after free."""
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    bound = np.full(n, -1, dtype=np.int64)
    mus = np.zeros(n)
    for c in range(m):
        i = 3 * c
        lo[i] = 0.0
        bound[i + 1] = bound[i + 2] = i
        mus[i + 1] = mus[i + 2] = mu[c]
    return lo, hi, bound, mus


@njit(cache=True)
def bounded(value, lam, r, lo, hi, bound, mu) -> float:
    """Row r's impulse `value` inside its bounds, one row alone: [lo, hi], or, bound to
    row bound[r] (friction), within mu times that row's impulse lam[bound[r]]."""
    if bound[r] < 0:
        return box(value, lo[r], hi[r])
    lim = mu[r] * max(lam[bound[r]], 0.0)
    return box(value, -lim, lim)


@njit(cache=True)
def project(lam, lo, hi, bound, mu):
    """lambda inside its bounds (the rule the sweeps keep): each row in [lo, hi], then
    the rows bound to another (friction) within mu times its bounded impulse, two
    neighbouring rows bound to the same row (a contact's tangents) in the disc."""
    n = len(lam)
    out = lam.copy()
    for i in range(n):
        if bound[i] < 0:
            out[i] = box(lam[i], lo[i], hi[i])
    i = 0
    while i < n:
        if bound[i] >= 0 and i + 1 < n and bound[i + 1] == bound[i]:
            out[i], out[i + 1] = disc(lam[i], lam[i + 1], mu[i] * max(out[bound[i]], 0.0))
            i += 2
            continue
        if bound[i] >= 0:
            out[i] = bounded(lam[i], out, i, lo, hi, bound, mu)
        i += 1
    return out


@njit(cache=True)
def inverse_diagonal(k):
    """inv_d from a Delassus matrix K: 1 / K_rr, 0 where K_rr is not positive."""
    n = len(k)
    out = np.zeros(n)
    for r in range(n):
        if k[r, r] > 1e-300:
            out[r] = 1.0 / k[r, r]
    return out
