"""The cone-twist limits' measure, compiled (numba, cached; imported only where limits
run): per limit the swing and twist angles and the two rate axes of
engine.physics.cone_twist, in one loop instead of some forty numpy calls a sub-step."""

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
