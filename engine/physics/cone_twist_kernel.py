"""The limits' measures, compiled (numba, cached; imported only where limits run): per
cone-twist limit the swing and twist angles and the two rate axes of
engine.physics.cone_twist, per hinge limit its angle and world axis
(engine.physics.limits), each in one loop instead of tens of numpy calls a sub-step."""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.math.small_kernels import cross, dot, qconj, qmul, rotate


@njit(cache=True)
def _q(a):
    """Row a (4,) as the (x, y, z, w) tuple engine.math.small's compiled helpers take."""
    return (a[0], a[1], a[2], a[3])


@njit(cache=True)
def _v(a):
    """Row a (3,) as an (x, y, z) tuple."""
    return (a[0], a[1], a[2])


@njit(cache=True)
def measure(a, b, axis_a, axis_b, ref_a, ref_b, qp):
    """Each limit's swing (0 to pi), twist (-pi to pi), the swing's push axis n =
    unit(u_b x u_a) and the twist's rate axis (u_a + u_b) / (1 + u_a . u_b), for
    orientations qp (N + 1, 4, the world the identity last; b = -1 reads it)."""
    n_lim = len(a)
    swing, twist = np.empty(n_lim), np.empty(n_lim)
    nrm, rate = np.empty((n_lim, 3)), np.empty((n_lim, 3))
    for i in range(n_lim):
        qa, qb = _q(qp[a[i]]), _q(qp[b[i]])
        ua, ub = rotate(qa, _v(axis_a[i])), rotate(qb, _v(axis_b[i]))
        pa, pb = rotate(qa, _v(ref_a[i])), rotate(qb, _v(ref_b[i]))
        c = min(max(dot(ua, ub), -1.0), 1.0)
        swing[i] = np.arccos(c)
        x = cross(ub, ua)
        # p_b carried onto u_a by the shortest turn from u_b: the quaternion [u_b x u_a, 1 + c]
        size = max(np.sqrt(x[0] ** 2 + x[1] ** 2 + x[2] ** 2 + (1.0 + c) ** 2), 1e-300)
        carried = rotate((x[0] / size, x[1] / size, x[2] / size, (1.0 + c) / size), pb)
        twist[i] = np.arctan2(dot(cross(carried, pa), ua), dot(carried, pa))
        xs = max(np.sqrt(dot(x, x)), 1e-12)
        d = max(1.0 + dot(ua, ub), 1e-6)
        for k in range(3):
            nrm[i, k] = x[k] / xs
            rate[i, k] = (ua[k] + ub[k]) / d
    return swing, twist, nrm, rate


@njit(cache=True)
def hinge(qb, rel, axis_b, rest):
    """One hinge's angle 2 atan2(d . axis_b, d_w) with d = rel rest* (rel = q_b* q_a, the
    tuples of engine.math.small) and its axis in the world, q_b turning axis_b: the
    hinge limits' and the hinge motors' one measure."""
    d = qmul(rel, qconj(rest))
    return 2.0 * np.arctan2(dot((d[0], d[1], d[2]), axis_b), d[3]), rotate(qb, axis_b)


@njit(cache=True)
def hinge_measure(a, b, axis_b, rest, qp):
    """Each hinge limit's angle 2 atan2(d . axis_b, d_w), d = (q_b* q_a) rest*, and its
    axis in the world (q_b turning axis_b), for orientations qp (N + 1, 4, the world's
    identity last; b = -1 reads it): engine.physics.limits' measure in one loop."""
    n_lim = len(a)
    theta = np.empty(n_lim)
    axis = np.empty((n_lim, 3))
    for i in range(n_lim):
        qb = _q(qp[b[i]])
        theta[i], turned = hinge(qb, qmul(qconj(qb), _q(qp[a[i]])), _v(axis_b[i]), _q(rest[i]))
        for k in range(3):
            axis[i, k] = turned[k]
    return theta, axis


@njit(cache=True)
def near_rows(h_a, h_b, h_axis_b, h_rest, h_lo, h_hi, c_a, c_b, c_axis_a, c_axis_b, c_ref_a, c_ref_b, c_swing,
              c_lo, c_hi, qp, margin, wp, reach):
    """The rows of every limit within `margin` of its bound, or nearer than `reach`
    seconds at the speed the two bodies (angular velocities wp (N + 1, 3), the world's
    zero last) close on it: a fast swing gets its row before it can jump the bound in a
    step. Hinge limits' first (their lower bounds, then their upper ones), then the
    cone-twist limits' (swings, then twists' lower and upper bounds): bodies a, b (-1
    the world), the world axis to push along (sign and scale included) and the gap left
    (negative: passed), in the order engine.physics.limits.rows and
    engine.physics.cone_twist.rows give them."""
    theta, hax = hinge_measure(h_a, h_b, h_axis_b, h_rest, qp)
    swing, twist, nrm, rate = measure(c_a, c_b, c_axis_a, c_axis_b, c_ref_a, c_ref_b, qp)
    nh, ncone = len(h_a), len(c_a)
    slots = 2 * nh + 3 * ncone
    gaps = np.empty(slots)
    ax = np.empty((slots, 3))
    ia, ib = np.empty(slots, dtype=np.int64), np.empty(slots, dtype=np.int64)
    for s in range(slots):
        if s < 2 * nh:
            i = s if s < nh else s - nh
            gaps[s] = theta[i] - h_lo[i] if s < nh else h_hi[i] - theta[i]
            ia[s], ib[s] = h_a[i], h_b[i]
            sign = 1.0 if s < nh else -1.0
            for k in range(3):
                ax[s, k] = sign * hax[i, k]
        else:
            t = s - 2 * nh
            kind, i = t // ncone, t % ncone
            gaps[s] = c_swing[i] - swing[i] if kind == 0 else (twist[i] - c_lo[i] if kind == 1 else c_hi[i] - twist[i])
            ia[s], ib[s] = c_a[i], c_b[i]
            for k in range(3):
                ax[s, k] = -nrm[i, k] if kind == 0 else (rate[i, k] if kind == 1 else -rate[i, k])
    near = np.zeros(slots, dtype=np.bool_)
    count = 0
    for s in range(slots):
        closing = 0.0
        for k in range(3):
            closing -= (wp[ia[s], k] - wp[ib[s], k]) * ax[s, k]
        near[s] = gaps[s] < margin + reach * max(closing, 0.0)
        if near[s]:
            count += 1
    a, b = np.empty(count, dtype=np.int64), np.empty(count, dtype=np.int64)
    axis, gap = np.empty((count, 3)), np.empty(count)
    r = 0
    for s in range(slots):
        if near[s]:
            gap[r], a[r], b[r] = gaps[s], ia[s], ib[s]
            for k in range(3):
                axis[r, k] = ax[s, k]
            r += 1
    return a, b, axis, gap
