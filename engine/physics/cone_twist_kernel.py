"""The limits' measures, compiled (numba, cached; imported only where limits run): per
cone-twist limit the swing and twist angles and the two rate axes of
engine.physics.cone_twist, per hinge limit its angle and world axis
(engine.physics.limits), each in one loop instead of tens of numpy calls a sub-step."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _turn(q, v):
    """v rotated by the unit quaternion q (xyzw): v + w t + u x t, t = 2 u x v."""
    x, y, z, w = q[0], q[1], q[2], q[3]
    tx, ty, tz = 2.0 * (y * v[2] - z * v[1]), 2.0 * (z * v[0] - x * v[2]), 2.0 * (x * v[1] - y * v[0])
    return np.array([v[0] + w * tx + y * tz - z * ty, v[1] + w * ty + z * tx - x * tz,
                     v[2] + w * tz + x * ty - y * tx])


@njit(cache=True)
def measure(a, b, axis_a, axis_b, ref_a, ref_b, qp):
    """Each limit's swing (0 to pi), twist (-pi to pi), the swing's push axis n =
    unit(u_b x u_a) and the twist's rate axis (u_a + u_b) / (1 + u_a . u_b), for
    orientations qp (N + 1, 4, the world the identity last; b = -1 reads it)."""
    n_lim = len(a)
    swing, twist = np.empty(n_lim), np.empty(n_lim)
    nrm, rate = np.empty((n_lim, 3)), np.empty((n_lim, 3))
    for i in range(n_lim):
        qa, qb = qp[a[i]], qp[b[i]]
        ua, ub = _turn(qa, axis_a[i]), _turn(qb, axis_b[i])
        pa, pb = _turn(qa, ref_a[i]), _turn(qb, ref_b[i])
        c = min(max(ua[0] * ub[0] + ua[1] * ub[1] + ua[2] * ub[2], -1.0), 1.0)
        swing[i] = np.arccos(c)
        x = np.array([ub[1] * ua[2] - ub[2] * ua[1], ub[2] * ua[0] - ub[0] * ua[2], ub[0] * ua[1] - ub[1] * ua[0]])
        # p_b carried onto u_a by the shortest turn from u_b: the quaternion [u_b x u_a, 1 + c]
        size = np.sqrt(x[0] ** 2 + x[1] ** 2 + x[2] ** 2 + (1.0 + c) ** 2)
        size = max(size, 1e-300)
        carried = _turn(np.array([x[0] / size, x[1] / size, x[2] / size, (1.0 + c) / size]), pb)
        cp = np.array([carried[1] * pa[2] - carried[2] * pa[1], carried[2] * pa[0] - carried[0] * pa[2],
                       carried[0] * pa[1] - carried[1] * pa[0]])
        twist[i] = np.arctan2(cp[0] * ua[0] + cp[1] * ua[1] + cp[2] * ua[2],
                              carried[0] * pa[0] + carried[1] * pa[1] + carried[2] * pa[2])
        xs = max(np.sqrt(x[0] ** 2 + x[1] ** 2 + x[2] ** 2), 1e-12)
        d = max(1.0 + ua[0] * ub[0] + ua[1] * ub[1] + ua[2] * ub[2], 1e-6)
        for k in range(3):
            nrm[i, k] = x[k] / xs
            rate[i, k] = (ua[k] + ub[k]) / d
    return swing, twist, nrm, rate


@njit(cache=True)
def hinge_measure(a, b, axis_b, rest, qp):
    """Each hinge limit's angle 2 atan2(d . axis_b, d_w), d = (q_b* q_a) rest*, and its
    axis in the world (q_b turning axis_b), for orientations qp (N + 1, 4, the world's
    identity last; b = -1 reads it): engine.physics.limits' measure in one loop."""
    n_lim = len(a)
    theta = np.empty(n_lim)
    axis = np.empty((n_lim, 3))
    for i in range(n_lim):
        qa, qb = qp[a[i]], qp[b[i]]
        # rel = q_b* q_a, then d = rel rest*
        bx, by, bz, bw = -qb[0], -qb[1], -qb[2], qb[3]
        ax, ay, az, aw = qa[0], qa[1], qa[2], qa[3]
        rx = bw * ax + bx * aw + by * az - bz * ay
        ry = bw * ay - bx * az + by * aw + bz * ax
        rz = bw * az + bx * ay - by * ax + bz * aw
        rw = bw * aw - bx * ax - by * ay - bz * az
        cx, cy, cz, cw = -rest[i, 0], -rest[i, 1], -rest[i, 2], rest[i, 3]
        dx = rw * cx + rx * cw + ry * cz - rz * cy
        dy = rw * cy - rx * cz + ry * cw + rz * cx
        dz = rw * cz + rx * cy - ry * cx + rz * cw
        dw = rw * cw - rx * cx - ry * cy - rz * cz
        theta[i] = 2.0 * np.arctan2(dx * axis_b[i, 0] + dy * axis_b[i, 1] + dz * axis_b[i, 2], dw)
        turned = _turn(qb, axis_b[i])
        for k in range(3):
            axis[i, k] = turned[k]
    return theta, axis
