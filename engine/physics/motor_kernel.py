"""The motors' stage compiled (numba, cached; imported only where a world has motors):
their rows built from the pose now, each row's response W J^T from the rows' sides
(engine.physics.rows; a motor row is angular only), and the rows' Delassus matrix and
speed over the coming drift from the responses once the joints' projection has folded
into them, solved by the one solver's compiled form (engine.physics.solver_kernels);
`stage` runs the rows' build (`prepare`), the joints' projection and their solve
(`impulses`) in one call (engine.physics.motor_step runs it, engine.physics.motors has the
model)."""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.math.small_kernels import qconj as _qconj
from engine.math.small_kernels import qmul as _qmul
from engine.math.small_kernels import rotate as _rotate
from engine.physics import joint_kernels as jk
from engine.physics.cone_twist_kernel import hinge as _hinge
from engine.physics.rattle_kernel import ensure
from engine.physics.solver_kernels import direct_then_pgs


@njit(cache=True)
def _q(a, k):
    """Row k of a quaternion array as a tuple."""
    return a[k, 0], a[k, 1], a[k, 2], a[k, 3]


@njit(cache=True)
def _v(a, k):
    """Row k of a vector array as a tuple."""
    return a[k, 0], a[k, 1], a[k, 2]


@njit(cache=True)
def _log(q):
    """The rotation vector of a unit quaternion, the short way round."""
    sign = -1.0 if q[3] < 0.0 else 1.0
    x, y, z, w = q[0] * sign, q[1] * sign, q[2] * sign, q[3] * sign
    s = np.sqrt(x * x + y * y + z * z)
    scale = 2.0 * np.arctan2(s, w) / max(s, 1e-300) if s > 1e-12 else 2.0
    return x * scale, y * scale, z * scale


@njit(cache=True)
def _row(r, pos, k, c, limit, h, err, spin, target, soft, hi):
    """Row r's target, compliance and impulse bound: implicit PD for a position motor
    (lambda = -h (k (C + h C') + c C')), a velocity motor's target spin (rigid where c is
    NaN, else soft with gain c)."""
    if pos:
        denom = h * k + c
        target[r] = -err * k / denom
        soft[r] = 1.0 / (h * denom)
    else:
        target[r] = spin
        soft[r] = 0.0 if np.isnan(c) else 1.0 / (h * c)
    hi[r] = limit * h


@njit(cache=True)
def rows(a, b, hinge, axis_b, rest, qp, angle, goal_q, spin, k, c, pos, limit, h):
    """The motors' rows at orientations qp (N + 1, 4, the world last): each hinge's one row
    about its axis (motor order), then each ball joint's three along the world axes.
    Returns each row's motor, its axis (ang_a; ang_b is minus it), target, compliance
    and impulse bound (lo = -hi)."""
    m = len(a)
    n_hinge = 0
    for i in range(m):
        n_hinge += 1 if hinge[i] else 0
    count = n_hinge + 3 * (m - n_hinge)
    owner = np.empty(count, dtype=np.int64)
    axes, target, soft, hi = np.zeros((count, 3)), np.empty(count), np.empty(count), np.empty(count)
    r = 0
    for pass_ in range(2):   # hinges first, then ball joints
        for i in range(m):
            if hinge[i] != (pass_ == 0):
                continue
            qb = _q(qp, b[i])
            rel = _qmul(_qconj(qb), _q(qp, a[i]))
            turn = _rotate(qb, _v(spin, i))
            if hinge[i]:
                theta, world = _hinge(qb, rel, _v(axis_b, i), _q(rest, i))
                off = theta - angle[i]
                owner[r] = i
                axes[r, 0], axes[r, 1], axes[r, 2] = world
                _row(r, pos[i], k[i], c[i], limit[i], h, np.arctan2(np.sin(off), np.cos(off)),
                     turn[0] * world[0] + turn[1] * world[1] + turn[2] * world[2], target, soft, hi)
                r += 1
            else:
                err = _rotate(qb, _log(_qmul(rel, _qconj(_q(goal_q, i)))))
                for e in range(3):
                    owner[r] = i
                    axes[r, e] = 1.0
                    _row(r, pos[i], k[i], c[i], limit[i], h, err[e], turn[e], target, soft, hi)
                    r += 1
    return owner, axes, target, soft, hi


@njit(cache=True)
def responses(body, jac, wjt, q, inertia, inv_mass):
    """W J^T of rows in the sides form (engine.physics.rows: body (R, 2), -1 the world;
    jac (R, 2, 6)) on bodies at orientations q (N, 4) with principal moments `inertia`:
    filled into the rows' wjt (R, 2, 6), as the joints' (joint_kernels.weighted), and
    returned per body as (N + 1, 6, R), what a unit impulse along each row does to every
    body (row N, the world's, zero; a fixed body's too)."""
    n = len(inv_mass)
    inv_inertia = jk.inverse_inertia(jk.rotations(q), inv_mass, inertia)
    jk.weighted(body, jac, inv_mass, inv_inertia, wjt)
    out = np.zeros((n + 1, 6, len(body)))
    for r in range(len(body)):
        for s in range(2):
            k = body[r, s]
            if k >= 0:
                for e in range(6):
                    out[k, e, r] += wjt[r, s, e]
    return out


@njit(cache=True)
def delassus(body, jac, cols, u, force, h):
    """The rows' matrix J cols (R, C) and their speed over the coming drift: J u now
    (u (N, 6) the bodies' velocities) plus the half kick h / 2 of the loads `force`
    (N + 1, 6) through the responses cols."""
    n, count = cols.shape[0] - 1, cols.shape[2]
    out = np.empty((len(body), count))
    column = np.empty(len(body))
    for col in range(count):   # J cols, column by column (each a velocity change of the bodies)
        jk.times(body, jac, cols[:, :, col], column)
        out[:, col] = column
    speed = np.empty(len(body))
    jk.times(body, jac, u, speed)
    for r in range(len(body)):
        kick = 0.0
        for k in range(n):
            for e in range(6):
                kick += cols[k, e, r] * force[k, e]
        speed[r] += 0.5 * h * kick
    return out, speed


@njit(cache=True)
def torques(owner, lam, jac, h, m):
    """Each of the m motors' torque on its body a (m, 3): its rows' impulses along their
    axes (side a's angular J) over the sub-step h."""
    out = np.zeros((m, 3))
    for r in range(len(owner)):
        for e in range(3):
            out[owner[r], e] += lam[r] * jac[r, 0, 3 + e] / h
    return out


@njit(cache=True)
def prepare(a, b, hinge, axis_b, rest, angle, goal_q, spin, k, c, pos, limit, h, q, inertia, inv_mass):
    """The motors' rows (`rows`, at orientations q (N, 4), the world's identity appended
    here) as sides (engine.physics.rows: each row on bodies a and b of its motor,
    angular, side b with a minus) and their responses (`responses`, before the joints'
    projection). Returns owner, body, jac, target, soft, hi and the responses
    (N + 1, 6, R)."""
    n = len(q)
    qp = np.empty((n + 1, 4))
    qp[:n] = q
    qp[n, 0], qp[n, 1], qp[n, 2], qp[n, 3] = 0.0, 0.0, 0.0, 1.0
    owner, axes, target, soft, hi = rows(a, b, hinge, axis_b, rest, qp, angle, goal_q, spin, k, c, pos, limit, h)
    count = len(owner)
    body = np.empty((count, 2), dtype=np.int64)
    jac, wjt = np.zeros((count, 2, 6)), np.zeros((count, 2, 6))
    for r in range(count):
        body[r, 0], body[r, 1] = a[owner[r]], b[owner[r]]
        for e in range(3):
            jac[r, 0, 3 + e] = axes[r, e]
            jac[r, 1, 3 + e] = -axes[r, e]
    return owner, body, jac, target, soft, hi, responses(body, jac, wjt, q, inertia, inv_mass)


@njit(cache=True)
def impulses(body, jac, cols, u, force, h, target, soft, hi, owner, m, regularise, iterations, tol, inv_mass):
    """The rows' impulses (the one solver: (D + diag soft) lambda = target - speed, each
    within +-hi; D and the speed over the coming drift from `delassus`) for the
    responses `cols` (the joints' projection folded in) and velocities u (N, 6): the
    bodies' new (N, 6) velocities (a fixed body's unchanged) and the m motors' torques."""
    matrix, speed = delassus(body, jac, cols, u, force, h)
    count = len(target)
    rhs = np.empty(count)
    for r in range(count):
        matrix[r, r] += soft[r]
        rhs[r] = target[r] - speed[r]
    lam = direct_then_pgs(matrix, rhs, -hi, hi, np.full(count, -1, dtype=np.int64), np.zeros(count), regularise,
                          iterations, tol)
    out = u.copy()
    for i in range(len(u)):
        if inv_mass[i] > 0.0:
            for e in range(6):
                du = 0.0
                for r in range(count):
                    du += cols[i, e, r] * lam[r]
                out[i, e] += du
    return out, torques(owner, lam, jac, h, m)


@njit(cache=True)
def stage(motors, cons, pat, kept, body, force, h):
    """The motors' stage in one compiled call (engine.physics.motor_step.drive's, and a
    ragdoll's or a hanging chain's sub-steps', engine.physics.jointed_frame, jointed_step):
    `prepare`, the joints' projection at the bodies' configuration (rattle_kernel.ensure, joint_kernels.
    project_columns on the joints' solver's cons, pat, kept), `impulses`. `motors`:
    motor_step.kernel_args; `body`: the joints' kernels' body tuple; `force` (N + 1, 6) the
    loads. Returns the new v, w (N, 3) and the motors' torques."""
    a, b, hinge, axis_b, rest, angle, goal_q, spin, k, c, pos, limit, regularise, iterations, tol = motors
    x, q, v, w, inv_mass, mass, inertia, jointed = body
    n = len(q)
    owner, rb, jac, target, soft, hi, cols = prepare(a, b, hinge, axis_b, rest, angle, goal_q, spin, k, c, pos, limit,
                                                     h, q, inertia, inv_mass)
    ensure(cons, pat, kept, body)
    jk.project_columns(pat, kept[2], kept[3], kept[4], cols)
    u = np.empty((n, 6))
    for i in range(n):
        for e in range(3):
            u[i, e], u[i, 3 + e] = v[i, e], w[i, e]
    out, torque = impulses(rb, jac, cols, u, force, h, target, soft, hi, owner, len(a), regularise, iterations, tol,
                           inv_mass)
    return out[:, :3].copy(), out[:, 3:].copy(), torque
