"""The direct islands' solve: contacts, limits and joints in one system, for every island
with a jointed body or a near limit (a ragdoll, a crate on a rope bridge, a door on its
stop, the cradle) and a tower the iterations leave unsettled (engine.physics.contacts
picks them); its sub-step after the rows in one compiled call (numba, cached).

The joints' velocity rows (J u = 0) join the contacts' and limits' rows in one system
(J W J^T) lambda = rhs over the island's bodies, solved directly: the joints' impulses
free, contacts that would pull dropped (an active set). Where that answer leaves a
friction disc (|lambda_t| <= mu lambda_n, the one friction model) or a dropped contact
approaching, projected Gauss-Seidel takes over on the contacts' and limits' Schur
complement (the joints' rows eliminated exactly, so the passes do not have to converge
them) from the direct answer clipped, Newton's method finishing its passes (engine.
physics.island_newton); where the system is last step's one (the same contacts, limits
and joint rows: a ragdoll lying still) the passes carry on from last step's impulses in
velocity form instead (engine.physics.island_kernel.impulses). Then the positions drift with the impulses
(engine.physics.tuning_kernel, contact_tuning.drift's one rule) and the split-impulse
push-out (island_kernel.push_eliminated, from the same elimination) holds the joints'
rows (and the motors' not held at their bounds) at 0, so it does not pull the joints
apart, and moves the bodies at a bounded speed.
The joint motors on the island's bodies are rows of the same system (engine.physics.
island_motors): soft rows eliminated with the joints', their torque bounds kept by an
outer active set, so a powered ragdoll on the floor is one solve a sub-step.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.contact_rules import pairs as pair_rules
from engine.physics.contact_rules import speeds as row_speeds
from engine.physics.island_kernel import push_eliminated, speeds
from engine.physics.island_motors import bounded, covered, into_system, next_to, side_of
from engine.physics.island_rows import build
from engine.physics.joint_kernels import blocks, inverse_inertia, rotations
from engine.physics.rattle_kernel import rotate_all
from engine.physics.restitution_kernel import collision_passes
from engine.physics.tuning_kernel import bounded_into, drift_into

ITERATIONS = 120   # Gauss-Seidel passes at most (over-relaxed: island_kernel.SCHUR_OMEGA; Newton's method after
                   # island_kernel.NEWTON_AFTER of them), where the direct answer slides or leaves a row behind ...
WARM_ITERATIONS = 50  # ... and where last step's impulses of the same system start them
TOLERANCE = 1e-10  # impulse change (N s) under which the passes stop

@njit(cache=True)
def step(body, jac, wjt, k, target, u, m, mu, warm, iterations, warm_iterations, tol,
         x, q, v0, inv_mass, bias, h, cap, push_most, hi, soft, m_resp, m_at):
    """From velocities u (N + 1, 6, the world last), the bodies' x (N, 3) and q (N, 4):
    the impulses lambda, the new u, x, q and which bodies the drift or the push-out
    moved (N,). The drift follows the velocity change from v0 (N, 3: before the
    restitution's passes, as the iterative islands' does); `bias` (m,): the push-out's
    speed per contact and limit row; `cap`: the drift's cap |g| h (0: no drift);
    `push_most`: the push-out's speed bound. The rows at m_at are the motors'
    (island_motors.bounded keeps each row within +-hi, `soft` their compliance); the
    drift leaves out their share of the velocity change, which acts over the coming
    drift, not the last (as their response through the joints alone, m_resp (N, 3, R):
    the contacts' reply to a motor's push stays in the drift)."""
    n_b = len(x)
    lam, du, elim, body, wjt, k = bounded(body, jac, wjt, k, target, u, m, mu, warm, iterations, warm_iterations,
                                          tol, hi, soft)
    out = u + du
    moved = np.zeros(n_b, dtype=np.bool_)
    x = x.copy()
    if cap > 0.0:
        dv = np.empty((n_b, 3))
        for i in range(n_b):
            for e in range(3):
                dv[i, e] = out[i, e] - v0[i, e]
                for t in range(len(m_at)):
                    dv[i, e] -= m_resp[i, e, t] * lam[m_at[t]]
        drift_into(x, inv_mass, dv, cap, h, moved)
    most = 0.0
    for i in range(m):
        most = max(most, bias[i])
    if most <= 0.0:
        return lam, out, x, q, moved
    pu = push_eliminated(body, wjt, k, bias, m, len(u), elim)
    lin = np.empty((n_b, 3))
    bounded_into(pu[:n_b, :3], push_most, lin)
    turn = np.zeros((n_b, 3))
    for i in range(n_b):
        if inv_mass[i] > 0.0:
            for e in range(3):
                x[i, e] += h * lin[i, e]
                turn[i, e] = h * pu[i, 3 + e]
                if pu[i, e] != 0.0 or pu[i, 3 + e] != 0.0:
                    moved[i] = True
    return lam, out, x, rotate_all(q, turn), moved


@njit(cache=True)
def island(ids, where, ca, cb, point, normal, la, lb, laxis, depth, fast, bias, mu_c, rest, cons, on, n_rows,
           x, q, v, w, inv_mass, inertia, h, cap, push_most, old_key, old_point, old_lam, reach, resting, spin,
           iterations, warm_iterations, tol, motors):
    """A ragdoll's island on the scene's bodies in one call: bodies `ids` (where: each
    scene body's index among them, -1 for none and for the world, padded last), the nc
    contacts (ca, cb scene bodies, point, normal) and the near limits (la, lb, laxis)
    with their depths (m,: a limit's minus its gap), the restitution's thresholds
    `fast` and the push-out's `bias` (m,), the contacts' friction mu_c (nc,) and the bodies'
    restitution rest (N,), the joints (cons, engine.physics.constraints.arrays; `on`:
    those reaching the island, n_rows rows in all): gathers the island's bodies, builds
    its rows (island_rows.build), runs the one restitution rule's passes where a bouncy
    row approaches fast, then `step`, and writes x, q, v, w (N,) back in place. Warm
    started from last step's impulses old_lam where this step's system is the same one
    (`same_system`) and every island body is slower than `resting` (m/s) and `spin`
    (rad/s): a ragdoll lying down (a falling one's answer changes too much from step to
    step to start from the last). `motors`: the motors' rows (motor_kernel.prepared); those
    of the island's bodies join its system beside their joints' rows (no warm start then).
    Returns lambda, per island body whether the drift or push-out moved it and whether a
    contact or limit touched it, this system's key, and per motor row whether it was
    taken and its impulse."""
    n_b, nc, m = len(ids), len(ca), len(ca) + len(la)
    key = system_key(ca, cb, la, lb, on, first_rows(cons, n_rows))
    still = True
    for i in range(n_b):
        g = ids[i]
        if (v[g, 0] ** 2 + v[g, 1] ** 2 + v[g, 2] ** 2 >= resting ** 2
                or w[g, 0] ** 2 + w[g, 1] ** 2 + w[g, 2] ** 2 >= spin ** 2):
            still = False
    m_body, m_jac, m_target, m_soft, m_hi, m_cols = motors[1], motors[2], motors[3], motors[4], motors[5], motors[6]
    took = covered(m_body, where, inv_mass)
    if np.any(took):   # (the warm start's sweep in velocity form would not see their compliance)
        still = False
    warm = old_lam if still and same_system(old_key, old_point, key, point, reach) else np.zeros(0)
    r_all = rotations(q)
    jb, side, m_row = joint_rows(cons, on, n_rows, x, r_all, where, n_b, m_body, m_jac, took)
    xs, inv_m, u = gather(ids, x, v, w, inv_mass)
    inv_i = np.zeros((n_b + 1, 3, 3))
    inv_i[:n_b] = inverse_inertia(r_all[ids], inv_m[:n_b], inertia[ids])
    ia, ib = np.empty(m, dtype=np.int64), np.empty(m, dtype=np.int64)
    e_row, mu = np.zeros(m), np.zeros(m)   # a limit has no tangent rows nor a bounce
    mu[:nc] = mu_c
    for c in range(m):
        a, b = (ca[c], cb[c]) if c < nc else (la[c - nc], lb[c - nc])
        ia[c] = where[a]
        ib[c] = where[b] if b >= 0 and where[b] >= 0 else n_b
        if c < nc:
            e_row[c] = max(rest[a], rest[b] if b >= 0 else 0.0)
    lin, ang_a, ang_b, resp_a, resp_b, eff, body, jac, wjt, k = build(ia, ib, nc, point, normal, laxis, xs, inv_m,
                                                                     inv_i, jb, side)
    v0 = u[:n_b, :3].copy()
    bouncy = np.flatnonzero(e_row > 0.0)
    if len(bouncy):
        normal_speed = speeds(body, jac, u)
        for c in bouncy:
            if normal_speed[3 * c] < fast[c]:
                collision_passes(bouncy, body, jac, wjt, eff[:, 0].copy(), e_row, fast, u)
                break
    target = np.zeros(len(body))
    for c in range(m):
        if depth[c] < 0.0:
            target[3 * c] = depth[c] / h
    hi, soft, m_resp = into_system(k, target, took, m_row, 3 * m, m_soft, m_target, m_hi, m_cols, ids)
    m_at = np.flatnonzero(took)
    qs = q[ids]
    lam, out, xs_new, qs_new, moved = step(body, jac, wjt, k, target, u, m, mu, warm, iterations, warm_iterations,
                                           tol, xs[:n_b].copy(), qs, v0, inv_m[:n_b].copy(), bias, h, cap, push_most,
                                           hi, soft, m_resp, m_row[m_at])
    touched = np.zeros(n_b, dtype=np.bool_)
    for c in range(m):
        touched[ia[c]] = True
        if ib[c] < n_b:
            touched[ib[c]] = True
    scatter(ids, xs_new, qs_new, out, x, q, v, w)
    m_lam = np.zeros(len(took))
    for r in m_at:
        m_lam[r] = lam[m_row[r]]
    return lam, moved, touched, key, took, m_lam


@njit(cache=True)
def picked(exact, ids, where, on, ca, cb, point, normal, depth, la, lb, laxis, gap, mu_body, friction, rest, cons,
           held, x, q, v, w, inv_mass, inertia, h, cap, tune, old_key, old_point, old_lam, reach, resting, spin,
           iterations, warm_iterations, tol, motors):
    """`island` from the step's whole contact list: the contacts `exact` picks (engine.
    physics.exact_pick) and the near limits (la, lb, laxis and their gaps), with each
    row's depth, restitution threshold and push-out speed and each contact's friction
    (the geometric mean of its bodies' mu_body, `friction` against the world) made here
    (engine.physics.contact_rules; `tune`: BOUNCE_SPEED, SLOP, BETA, PUSH_SPEED). Returns
    lambda, this system's key, the picked contacts' points (the next step's warm start),
    whether the push-out or drift moved a jointed body of an island whose contacts touch
    one (`held` (N,): then the joints are put back), the bodies touched, and which of the
    `motors`' rows (motor_kernel.prepared) the island took with their impulses."""
    sel = np.flatnonzero(exact)
    nc, m = len(sel), len(sel) + len(la)
    pa, pb = ca[sel], cb[sel]
    p = point[sel]
    d = np.empty(m)
    for c in range(m):
        d[c] = depth[sel[c]] if c < nc else -gap[c - nc]
    push_most = tune[3]
    fast_c, bias_c = row_speeds(d[:nc], h, tune, push_most)
    fast_l, bias_l = row_speeds(d[nc:], h, tune, np.inf)   # a limit's push-out is not bounded
    fast, bias = np.concatenate((fast_c, fast_l)), np.concatenate((bias_c, bias_l))
    mu_c = pair_rules(pa, pb, mu_body, friction, rest)[0]
    n_rows = row_count(cons)
    lam, moved, touched, key, took, m_lam = island(ids, where, pa, pb, p, normal[sel], la, lb, laxis, d, fast, bias,
                                                   mu_c, rest, cons, on, n_rows, x, q, v, w, inv_mass, inertia, h,
                                                   cap, push_most, old_key, old_point, old_lam, reach, resting, spin,
                                                   iterations, warm_iterations, tol, motors)
    hit = held_move = False
    for i in range(len(ids)):
        if len(held) and held[ids[i]]:
            hit = hit or touched[i]
            held_move = held_move or moved[i]
    return lam, key, p, hit and held_move, ids[touched], took, m_lam


@njit(cache=True)
def joint_rows(cons, on, n_rows, x, r, where, n_b, m_body, m_jac, took):
    """The rows of the joints `on` (a mask over cons' joints, n_rows rows in all) at the
    scene's x and rotations r, each joint's followed by the motor rows `took` (m_body,
    m_jac: motor_kernel.prepared's) on its two bodies, the motors' rows on no such joint
    last: their blocks (R, 2, 6), each side's island body (`where`; the world, or a body
    outside, the padded n_b) and each motor row's place among them (-1: not taken)."""
    jb_all = np.empty((n_rows, 2, 6))
    blocks(cons, x, r, jb_all)
    ja, jbody, end = cons[1], cons[2], first_rows(cons, n_rows)
    picked = 0
    for k in range(len(on)):
        if on[k]:
            picked += end[k] - cons[7][k]
    for i in range(len(took)):
        picked += 1 if took[i] else 0
    jb = np.empty((picked, 2, 6))
    side = np.empty((picked, 2), dtype=np.int64)
    at = np.full(len(took), -1, dtype=np.int64)
    t = 0
    for k in range(len(on)):
        if not on[k]:
            continue
        for row in range(cons[7][k], end[k]):
            jb[t] = jb_all[row]
            side[t, 0] = where[ja[k]] if where[ja[k]] >= 0 else n_b
            side[t, 1] = where[jbody[k]] if jbody[k] >= 0 and where[jbody[k]] >= 0 else n_b
            t += 1
        for i in range(len(took)):
            if took[i] and at[i] < 0 and next_to(i, m_body, ja[k], jbody[k]):
                t = _motor_row(i, t, m_body, m_jac, where, n_b, jb, side, at)
    for i in range(len(took)):
        if took[i] and at[i] < 0:
            t = _motor_row(i, t, m_body, m_jac, where, n_b, jb, side, at)
    return jb, side, at


@njit(cache=True)
def _motor_row(i, t, m_body, m_jac, where, n_b, jb, side, at):
    """Motor row i placed as row t of `joint_rows`' blocks; returns the next place."""
    jb[t] = m_jac[i]
    side[t, 0], side[t, 1] = side_of(m_body[i, 0], where, n_b), side_of(m_body[i, 1], where, n_b)
    at[i] = t
    return t + 1


@njit(cache=True)
def gather(ids, x, v, w, inv_mass):
    """The island bodies' positions, inverse masses and velocities (N + 1, 6) from the
    scene's, the world padded last (zero)."""
    n_b = len(ids)
    xs = np.zeros((n_b + 1, 3))
    inv_m = np.zeros(n_b + 1)
    u = np.zeros((n_b + 1, 6))
    for i in range(n_b):
        g = ids[i]
        inv_m[i] = inv_mass[g]
        for e in range(3):
            xs[i, e] = x[g, e]
            u[i, e] = v[g, e]
            u[i, 3 + e] = w[g, e]
    return xs, inv_m, u


@njit(cache=True)
def scatter(ids, xs, qs, u, x, q, v, w):
    """The island bodies' new state written back into the scene's arrays, in place."""
    for i in range(len(ids)):
        g = ids[i]
        for e in range(3):
            x[g, e] = xs[i, e]
            v[g, e] = u[i, e]
            w[g, e] = u[i, 3 + e]
        for e in range(4):
            q[g, e] = qs[i, e]


@njit(cache=True)
def row_count(cons) -> int:
    """The joints' stacked rows in all: three a ball joint, two an align, one a distance
    (constraints.Joints.rows' table, for the kernels' tuple, which does not carry it)."""
    n_rows = 0
    for k in range(len(cons[0])):
        n_rows += 3 if cons[0][k] == 0 else (2 if cons[0][k] == 2 else 1)
    return n_rows


@njit(cache=True)
def first_rows(cons, n_rows):
    """Each joint's stacked rows' end (K,): row k's rows run from cons' first[k] to it."""
    first = cons[7]
    end = np.empty(len(first), dtype=np.int64)
    for k in range(len(first)):
        end[k] = first[k + 1] if k + 1 < len(first) else n_rows
    return end


@njit(cache=True)
def system_key(ca, cb, la, lb, on, end):
    """What makes two steps' coupled systems the same one: the contacts' and limits'
    bodies in order, and the joints' rows that take part."""
    count = 2 * (len(ca) + len(la))
    for k in range(len(on)):
        if on[k]:
            count += end[k] - (end[k - 1] if k else 0)
    key = np.empty(count, dtype=np.int64)
    t = 0
    for part in (ca, cb, la, lb):
        for i in range(len(part)):
            key[t] = part[i]
            t += 1
    for k in range(len(on)):
        if on[k]:
            for r in range(end[k - 1] if k else 0, end[k]):
                key[t] = r
                t += 1
    return key


@njit(cache=True)
def same_system(old_key, old_point, key, point, reach):
    """Last step's system is this one: the same key, and every contact within `reach`
    of last step's point (each coordinate)."""
    if len(old_key) != len(key) or old_point.shape[0] != point.shape[0]:
        return False
    for i in range(len(key)):
        if old_key[i] != key[i]:
            return False
    for c in range(point.shape[0]):
        for e in range(3):
            if not abs(old_point[c, e] - point[c, e]) < reach:
                return False
    return True
