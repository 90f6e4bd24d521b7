"""The motors' rows compiled (numba, cached; imported only where a world has motors):
built from the pose after the integrator, each row's response W J^T from the rows' sides
(engine.physics.rows; a motor row is angular only) through the joints' projection, and
the loads' half kick over the coming drift folded into their targets (`prepared`). A
direct island with contacts takes its motors' rows into its one system (engine.physics.
coupled_kernel); the rows no island took are solved by the one solver's compiled form
(engine.physics.solver_kernels) in `rest`, and `stage` is the two in one call where no
island can take any (engine.physics.motor_step runs them, engine.physics.motors has the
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
def delassus(body, jac, cols, rows):
    """The matrix J cols (len(rows), len(rows)) of the rows `rows`: J of each against the
    responses cols (N + 1, 6, R) of the others."""
    count = len(rows)
    out = np.empty((count, count))
    column = np.empty(len(body))
    for t in range(count):   # J cols, column by column (each a velocity change of the bodies)
        jk.times(body, jac, cols[:, :, rows[t]], column)
        for p in range(count):
            out[p, t] = column[rows[p]]
    return out


@njit(cache=True)
def fold(target, cols, force, h):
    """The rows' targets less the half kick h / 2 of the loads `force` (N + 1, 6) through
    the responses cols over the coming drift: each row then balances the load at the
    drift's middle (J u + J P W F h / 2 = target)."""
    n = cols.shape[0] - 1
    out = target.copy()
    for r in range(len(target)):
        kick = 0.0
        for k in range(n):
            for e in range(6):
                kick += cols[k, e, r] * force[k, e]
        out[r] -= 0.5 * h * kick
    return out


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
def rest(rows, done, lam_done, u, inv_mass, m, regularise, iterations, tol):
    """The motors' rows that no direct island took (`done` (R,) False; `lam_done` the
    impulses of those it did) solved by the one solver: (D + diag soft) lambda = target -
    J u, each within +-hi, D through the joints' projection (`prepared`'s responses), from
    velocities u (N, 6). Returns the bodies' new (N, 6) velocities (a fixed body's
    unchanged) and the m motors' torques from every row's impulse."""
    owner, body, jac, target, soft, hi, cols, h = rows
    left = np.flatnonzero(~done)
    lam = lam_done.copy()
    out = u.copy()
    if len(left):
        matrix = delassus(body, jac, cols, left)
        speed = np.empty(len(body))
        jk.times(body, jac, u, speed)
        count = len(left)
        rhs = np.empty(count)
        for p in range(count):
            r = left[p]
            matrix[p, p] += soft[r]
            rhs[p] = target[r] - speed[r]
        part = direct_then_pgs(matrix, rhs, -hi[left], hi[left], np.full(count, -1, dtype=np.int64), np.zeros(count),
                               regularise, iterations, tol)
        for i in range(len(u)):
            if inv_mass[i] > 0.0:
                for e in range(6):
                    du = 0.0
                    for p in range(count):
                        du += cols[i, e, left[p]] * part[p]
                    out[i, e] += du
        for p in range(count):
            lam[left[p]] = part[p]
    return out, torques(owner, lam, jac, h, m)


@njit(cache=True)
def prepared(motors, cons, pat, kept, body, force, h):
    """The motors' rows after the integrator, in the form the direct islands and `rest`
    take (owner, body, jac, target, soft, hi, the responses (N + 1, 6, R) through the
    joints' projection, h): `prepare` at the bodies' configuration, the joints'
    projection (rattle_kernel.ensure, joint_kernels.project_columns on the joints'
    solver's cons, pat, kept) and the loads' half kick folded into the targets (`fold`).
    `motors`: motor_step.kernel_args; `body`: the joints' kernels' body tuple."""
    a, b, hinge, axis_b, rest_q, angle, goal_q, spin, k, c, pos, limit = motors[:12]
    q, inv_mass, inertia = body[1], body[4], body[6]
    owner, rb, jac, target, soft, hi, cols = prepare(a, b, hinge, axis_b, rest_q, angle, goal_q, spin, k, c, pos,
                                                     limit, h, q, inertia, inv_mass)
    ensure(cons, pat, kept, body)
    jk.project_columns(pat, kept[2], kept[3], kept[4], cols)
    return owner, rb, jac, fold(target, cols, force, h), soft, hi, cols, h


@njit(cache=True)
def prepared_free(motors, q, inertia, inv_mass, force, h):
    """`prepared` in a world without joints: no projection."""
    a, b, hinge, axis_b, rest_q, angle, goal_q, spin, k, c, pos, limit = motors[:12]
    owner, rb, jac, target, soft, hi, cols = prepare(a, b, hinge, axis_b, rest_q, angle, goal_q, spin, k, c, pos,
                                                     limit, h, q, inertia, inv_mass)
    return owner, rb, jac, fold(target, cols, force, h), soft, hi, cols, h


@njit(cache=True)
def none(n):
    """`prepared`'s rows where there are no motors (n bodies), of the same types."""
    e_i, e_f = np.zeros(0, dtype=np.int64), np.zeros(0)
    return (e_i, np.zeros((0, 2), dtype=np.int64), np.zeros((0, 2, 6)), e_f, e_f.copy(), e_f.copy(),
            np.zeros((n + 1, 6, 0)), 0.0)


@njit(cache=True)
def rest_into(rows, took, m_lam, v, w, inv_mass, motors):
    """`rest` on the bodies' v and w (N, 3), moved in place, with `motors`' solver settings
    (motor_step.kernel_args); returns the motors' torques."""
    n = len(v)
    u = np.empty((n, 6))
    for i in range(n):
        for e in range(3):
            u[i, e], u[i, 3 + e] = v[i, e], w[i, e]
    out, torque = rest(rows, took, m_lam, u, inv_mass, len(motors[0]), motors[12], motors[13], motors[14])
    for i in range(n):
        for e in range(3):
            v[i, e], w[i, e] = out[i, e], out[i, 3 + e]
    return torque


@njit(cache=True)
def stage(motors, cons, pat, kept, body, force, h):
    """The motors alone in one compiled call, where no direct island can take any of
    them (a hanging chain's sub-step with nothing near, engine.physics.jointed_step):
    `prepared`, then `rest_into` on every row, the body tuple's v and w moved in place.
    Returns the motors' torques."""
    rows = prepared(motors, cons, pat, kept, body, force, h)
    count = len(rows[0])
    return rest_into(rows, np.zeros(count, dtype=np.bool_), np.zeros(count), body[2], body[3], body[4], motors)
