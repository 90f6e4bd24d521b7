"""The iterative islands' sub-step in two compiled calls (numba, cached; imported only
where it runs), the stages of engine.physics.pgs in Box2D v3's order: `solve` prepares
the contacts' rows in the sides form (pgs.prepare, island_kernel.sides, row_sweep's
bounds), orders them island by island from the lowest up, runs the one restitution
rule's passes, warm starts from last step's matched impulses and sweeps (pgs._solve);
`settle`, after the caller's exact redo of towers the sweeps left unsettled, stores the
impulses for the next warm start, drifts the positions with the impulses
(tuning_kernel.drift_into) and pushes overlaps apart with split impulses (pgs._relax)
at a bounded speed. engine.physics.contacts._iterative calls them; a sub-step's some
five hundred numpy calls for even one contact are two."""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.contact_rules import iterative
from engine.physics.island_kernel import sides
from engine.physics.joint_kernels import inverse_inertia, spread
from engine.physics.pgs import match, prepare, relax_islands, solve_islands
from engine.physics.rattle_kernel import rotate_all
from engine.physics.restitution_kernel import collision_passes
from engine.physics.row_sweep import contact_bounds
from engine.physics.tuning_kernel import bounded_into, drift_into


@njit(cache=True)
def solve(ia, ib, point, normal, depth, isl, x, r, v, w, inv_mass, inertia, mu, e, fast, old_keys, old_local,
          old_impulse, reach, h, tol, budget, most):
    """The contacts (ia, ib: bodies, the world N; point, normal, depth; isl: each one's
    island) on bodies x, v, w, inv_mass, inertia (N,) with rotation matrices r (N, 3, 3): the rows (body, jac, wjt; eff:
    1 / (J W J^T) per row; lo, hi, bound, mu: their bounds), the accumulated impulses
    lam, the velocities u (N + 1, 6) after the sweeps, the sweep order and the islands'
    starts in it, whether each island converged, and each contact's key and anchor in
    body a's frame (for the next warm start); with each contact's restitution e and
    threshold `fast`, and last step's sorted keys, anchors and world impulses."""
    n, m = len(x), len(ia)
    xp = np.zeros((n + 1, 3))
    xp[:n] = x
    inv_m = np.zeros(n + 1)
    inv_m[:n] = inv_mass
    inv_i = np.zeros((n + 1, 3, 3))
    inv_i[:n] = inverse_inertia(r, inv_mass, inertia)
    lin, ang_a, ang_b, resp_a, resp_b, eff3 = prepare(ia, ib, point, normal, xp, inv_m, inv_i)
    body, jac, wjt = sides(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m, np.zeros((0, 2, 6)),
                           np.zeros((0, 2), dtype=np.int64), inv_i)
    lo, hi, bound, mus = contact_bounds(3 * m, m, mu)
    eff = eff3.reshape(-1).copy()
    order, starts = island_order(isl, point[:, 1])
    u = np.zeros((n + 1, 6))
    u[:n, :3] = v
    u[:n, 3:] = w
    keys = ia * (n + 1) + ib
    local = np.empty((m, 3))
    for c in range(m):
        a = ia[c]
        for i in range(3):
            local[c, i] = (r[a, 0, i] * (point[c, 0] - x[a, 0]) + r[a, 1, i] * (point[c, 1] - x[a, 1])
                           + r[a, 2, i] * (point[c, 2] - x[a, 2]))
    bouncy = np.flatnonzero(e > 0.0)
    if len(bouncy):   # the one restitution rule, first
        collision_passes(bouncy, body, jac, wjt, eff[0::3].copy(), e, fast, u)
    lam = np.zeros(3 * m)
    if len(old_keys):   # last step's impulses on the matching contacts, inside their bounds
        lam = warm_impulses(match(old_keys, old_local, old_impulse, keys, local, reach), lin, mu)
        spread(body, wjt, lam, 1.0, u)
    target = np.zeros(3 * m)
    for c in range(m):
        if depth[c] < 0.0:
            target[3 * c] = depth[c] / h
    _, done = solve_islands(body, jac, wjt, eff, target, lam, lo, hi, bound, mus, u, order, starts, tol, budget, most)
    return body, jac, wjt, eff, lo, hi, bound, mus, lam, u, order, starts, done, keys, local


@njit(cache=True)
def island_order(isl, height):
    """The sweep order: island by island; inside one, contacts from the lowest up (a
    pile's load travels up it in one pass), ties as found (a stable sort by height, then
    a stable one by island); and each island's start in it (with the end)."""
    m = len(isl)
    by_height = np.argsort(height, kind="mergesort")
    order = by_height[np.argsort(isl[by_height], kind="mergesort")].astype(np.int64)
    cuts = 1
    for t in range(1, m):
        if isl[order[t]] != isl[order[t - 1]]:
            cuts += 1
    starts = np.empty(cuts + 1, dtype=np.int64)
    starts[0], starts[cuts], k = 0, m, 1
    for t in range(1, m):
        if isl[order[t]] != isl[order[t - 1]]:
            starts[k] = t
            k += 1
    return order, starts


@njit(cache=True)
def warm_impulses(impulse, dirs, mu):
    """Matched world impulses (M, 3) along each contact's normal and tangents dirs
    (M, 3, 3), as its three rows' impulses (3 M,): the normal pushing only, the friction
    inside its disc."""
    m = len(impulse)
    lam = np.zeros(3 * m)
    for c in range(m):
        for s in range(3):
            lam[3 * c + s] = (dirs[c, s, 0] * impulse[c, 0] + dirs[c, s, 1] * impulse[c, 1]
                              + dirs[c, s, 2] * impulse[c, 2])
        lam[3 * c] = max(lam[3 * c], 0.0)
        size = np.hypot(lam[3 * c + 1], lam[3 * c + 2])
        most_t = mu[c] * lam[3 * c]
        if size > most_t:
            scale = most_t / max(size, 1e-300)
            lam[3 * c + 1] *= scale
            lam[3 * c + 2] *= scale
    return lam


@njit(cache=True)
def settle(body, jac, wjt, eff, lo, hi, bound, mus, lam, order, starts, keys, local, x, q, dv, inv_mass, bias, cap,
           h, tol, budget, most, push_most):
    """After the sweeps (and the caller's redo): last step's warm start for the next
    (keys, anchors and world impulses, sorted by key), the drift of x with the velocity
    change dv (N, 3) capped at `cap` (contact_tuning.drift's rule; 0: none), and the
    split impulses' push-out towards `bias` (M,) moving x in place and returning the new
    q (N, 4). Returns (keys, anchors, impulses, q)."""
    n, m = len(x), len(keys)
    by_key = np.argsort(keys, kind="mergesort")
    impulse = np.zeros((m, 3))
    for c in range(m):
        for k in range(3):
            acc = 0.0
            for s in range(3):
                acc += lam[3 * c + s] * jac[3 * c + s, 0, k]
            impulse[c, k] = acc
    if cap > 0.0:
        drift_into(x, inv_mass, dv, cap, h, np.zeros(n, dtype=np.bool_))
    deepest = 0.0
    for c in range(m):
        deepest = max(deepest, bias[c])
    if deepest > 0.0:
        pu = relax_islands(body, jac, wjt, eff, lo, hi, bound, mus, order, starts, bias, n + 1, tol, budget, most)
        moved = np.zeros(n, dtype=np.bool_)
        for k in range(n):
            for e in range(6):
                if pu[k, e] != 0.0:
                    moved[k] = True
        idx = np.flatnonzero(moved)
        step = np.empty((len(idx), 3))
        bounded_into(pu[idx, :3], push_most, step)
        turn = np.empty((len(idx), 3))
        for t in range(len(idx)):
            for e in range(3):
                x[idx[t], e] += h * step[t, e]
                turn[t, e] = h * pu[idx[t], 3 + e]
        q = q.copy()
        q[idx] = rotate_all(q[idx], turn)
    return keys[by_key], local[by_key], impulse[by_key], q


@njit(cache=True)
def step(skip, a, b, point, normal, depth, label, mu_body, friction, rest, tune, x, r, v, w, q, inv_mass, inertia,
         old_keys, old_local, old_impulse, reach, h, tol, budget, most, cap, push_most):
    """The iterative islands' whole sub-step where every island converges (a ball rolling
    beside a ragdoll): the inputs (contact_rules.iterative, on the step's contacts a, b,
    point, normal, depth less those in `skip`), `solve`, the velocities v, w (N, 3) set
    from its answer and `settle` (x moved in place), in one call. Returns (converged,
    keys, anchors, impulses, q, touched); where an island did not converge nothing is
    changed and the caller runs the stages apart, its exact redo of towers between them."""
    n = len(x)
    ia, ib, pt, nm, d, lab, mu, e, fast, bias, touched = iterative(skip, a, b, point, normal, depth, n, label, mu_body,
                                                                   friction, rest, h, tune)
    body, jac, wjt, eff, lo, hi, bound, mus, lam, u, order, starts, done, keys, local = solve(
        ia, ib, pt, nm, d, lab, x, r, v, w, inv_mass, inertia, mu, e, fast, old_keys, old_local, old_impulse, reach,
        h, tol, budget, most)
    for k in range(len(done)):
        if not done[k]:
            return False, np.empty(0, dtype=np.int64), np.empty((0, 3)), np.empty((0, 3)), q, touched
    dv = np.empty((n, 3))
    for i in range(n):   # v, w = the sweeps' velocities; dv what they changed v by (the drift's input)
        for k in range(3):
            dv[i, k] = u[i, k] - v[i, k]
            v[i, k], w[i, k] = u[i, k], u[i, 3 + k]
    keys_s, local_s, impulse_s, q_new = settle(body, jac, wjt, eff, lo, hi, bound, mus, lam, order, starts, keys, local,
                                               x, q, dv, inv_mass, bias, cap, h, tol, budget, most, push_most)
    return True, keys_s, local_s, impulse_s, q_new, touched
