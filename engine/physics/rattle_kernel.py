"""RATTLE's sub-step as compiled loops (numba, cached; imported only where a world has
joints): the half kick, the drift (the free-rotation splitting of engine.physics.
free_rotation), SHAKE's Newton iterations, the second half kick and the velocity
projection, in one call per sub-step (engine.physics.integrators documents the method).

Arguments are grouped in tuples: `cons` (engine.physics.joint_kernels), `pat` (the
pattern's arrays, engine.physics.joint_solver), `kept` (the last system built: its
configuration x, q, blocks J and W J^T, Cholesky factor, and flags [valid, outcome]),
`body` (x, q, v, w, inverse mass, mass, principal moments, jointed body indices),
`load` (gravity, damping, extra force and torque (N, 3)), `spr` (the springs, from
engine.physics.springs) and `split` (per body the splitting's axis order, handedness
sign, and coefficients iso, c_lo, c_hi).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.math.small_kernels import qmul as _qmul
from engine.physics import free_rotation
from engine.physics import joint_kernels as jk

_half_turn = njit(cache=True)(free_rotation.half_turn)   # the splitting's own, compiled


@njit(cache=True)
def _store(p, out, k):
    """out[k] = the quaternion p (a 4-tuple) normalised."""
    size = np.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3])
    out[k, 0], out[k, 1], out[k, 2], out[k, 3] = p[0] / size, p[1] / size, p[2] / size, p[3] / size


@njit(cache=True)
def rotate_by(q, k, r0, r1, r2, out):
    """out[k] = q[k] turned by the world rotation vector (r0, r1, r2), renormalised."""
    angle = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    half = 0.5 * angle
    scale = np.sin(half) / angle if angle > 1e-300 else 0.5
    _store(_qmul((r0 * scale, r1 * scale, r2 * scale, np.cos(half)), (q[k, 0], q[k, 1], q[k, 2], q[k, 3])), out, k)


@njit(cache=True)
def rotate_all(q, rotvec):
    """Every q[k] turned by the world rotation vector rotvec[k], renormalised: the numpy
    paths' integrators.rotate_by in one compiled loop."""
    out = np.empty((q.shape[0], 4))
    for k in range(q.shape[0]):
        rotate_by(q, k, rotvec[k, 0], rotvec[k, 1], rotvec[k, 2], out)
    return out


@njit(cache=True)
def _rows(src, dst, index):
    """dst[k] = src[k] for k in index (2-D arrays)."""
    for k in index:
        for e in range(src.shape[1]):
            dst[k, e] = src[k, e]


@njit(cache=True)
def _worst(c):
    """max |c| (0 for none); NaN where any is NaN."""
    out = 0.0
    for i in range(len(c)):
        a = abs(c[i])
        if a > out or a != a:
            out = a
            if a != a:
                return a
    return out


@njit(cache=True)
def _same(kept, x, q, jointed):
    """Whether the kept system was built at the jointed bodies' configuration (x, q)."""
    sx, sq, flags = kept[0], kept[1], kept[5]
    if not flags[0]:
        return False
    for k in jointed:
        for e in range(3):
            if sx[k, e] != x[k, e]:
                return False
        for e in range(4):
            if sq[k, e] != q[k, e]:
                return False
    return True


@njit(cache=True)
def _rebuild(cons, pat, kept, x, q, r, inv, inv_mass):
    """The kept system built at (x, q); r: the rotations at q, inv: the inverse principal
    moments (jk.inverse_moments), both the caller's."""
    sx, sq, jb, wjb, chol, flags = kept
    jk.blocks(cons, x, r, jb)
    jk.weighted(pat[jk.BODY], jb, inv_mass, jk.world_inverse(r, inv, inv_mass), wjb)
    flags[1] = max(flags[1], jk.factor(pat, jb, wjb, chol))
    jk.copy(x, sx)
    jk.copy(q, sq)
    flags[0] = 1


@njit(cache=True)
def ensure(cons, pat, kept, body):
    """The kept system rebuilt unless it is at the jointed bodies' configuration now (the
    next step starts where the last velocity projection ended)."""
    x, q, inv_mass, inertia, jointed = body[0], body[1], body[4], body[6], body[7]
    if not _same(kept, x, q, jointed):
        _rebuild(cons, pat, kept, x, q, jk.rotations(q), jk.inverse_moments(inv_mass, inertia), inv_mass)


@njit(cache=True)
def _project(pat, kept, v, w):
    """v, w onto the tangent space of the kept system (J u = 0), the least change in the
    mass-weighted norm."""
    jb, wjb, chol = kept[2], kept[3], kept[4]
    n = len(v)
    u = np.empty((n, 6))
    for k in range(n):
        for e in range(3):
            u[k, e], u[k, 3 + e] = v[k, e], w[k, e]
    rows = jb.shape[0]
    ju, lam = np.empty(rows), np.empty(rows)
    jk.times(pat[jk.BODY], jb, u, ju)
    for i in range(rows):
        ju[i] = -ju[i]
    jk.solve(pat, chol, ju, lam)
    jk.spread(pat[jk.BODY], wjb, lam, 1.0, u)
    for k in range(n):
        for e in range(3):
            v[k, e], w[k, e] = u[k, e], u[k, 3 + e]


@njit(cache=True)
def project_velocities(cons, pat, kept, body):
    """Velocities v, w (in `body`) onto the joints' tangent space, J u = 0, the least
    change in the mass-weighted norm."""
    ensure(cons, pat, kept, body)
    _project(pat, kept, body[2], body[3])


@njit(cache=True)
def project_positions(cons, pat, kept, body, tol, iterations):
    """Positions x, q (in `body`) back onto the joints after something else moved them
    (the contacts' push-out) by Newton steps along W J^T, the matrix factored where the
    first step starts and again only where a step gains less than half (a chord method:
    the push-out's few millimetres turn the Jacobian too little to slow it). The kept
    system is that factorisation, taken as the configuration's the projection ends at
    (its steps, the violation's size, move J less than the push-out did): the next
    sub-step's SHAKE and a velocity projection start from it without factoring again.
    Returns the largest violation left and the worst factorisation outcome."""
    x, q, inv_mass, inertia, jointed = body[0], body[1], body[4], body[6], body[7]
    rows = len(pat[jk.WHERE])
    c, lam = np.empty(rows), np.empty(rows)
    d = np.empty((len(x), 6))
    inv = jk.inverse_moments(inv_mass, inertia)
    worst, built = np.inf, False
    for _ in range(iterations):
        r = jk.rotations(q)
        jk.violation(cons, x, r, c)
        now = _worst(c)
        if now < tol or now != now:
            worst = now
            break
        if not built or now > 0.5 * worst:
            _rebuild(cons, pat, kept, x, q, r, inv, inv_mass)
            built = True
        worst = now
        for i in range(rows):
            c[i] = -c[i]
        jk.solve(pat, kept[4], c, lam)
        jk.zero(d)
        jk.spread(pat[jk.BODY], kept[3], lam, 1.0, d)
        for k in jointed:
            for e in range(3):
                x[k, e] += d[k, e]
            rotate_by(q, k, d[k, 3], d[k, 4], d[k, 5], q)
    if built:
        jk.copy(x, kept[0])
        jk.copy(q, kept[1])
    return worst, _outcome(kept)


@njit(cache=True)
def _apply(body, x, q, v, w, d, h, x2, q2, v2, w2):
    """(x2, q2, v2, w2) = the state moved by the generalised displacement d (N, 6) on the
    jointed bodies, the velocities changed to match."""
    for k in body[7]:
        for e in range(3):
            x2[k, e] = x[k, e] + d[k, e]
            v2[k, e] = v[k, e] + d[k, e] / h
            w2[k, e] = w[k, e] + d[k, 3 + e] / h
        rotate_by(q, k, d[k, 3], d[k, 4], d[k, 5], q2)


@njit(cache=True)
def shake(cons, pat, kept, body, x, q, v, w, h, tol, iterations):
    """SHAKE on (x, q, v, w) in place: corrections along the kept (old) Jacobian, Newton's
    matrix first taken as J_old W J_old^T, the true J(now) W J_old^T once that converges
    slowly (where that is singular, redundant rows, the kept regularised one goes on while
    it gains a tenth a step); a correction that makes things worse is halved, one that
    gains less than half after the true matrix was tried ends it. Returns the iterations, the largest
    violation left and the rotation matrices at q as it leaves it."""
    wjb, chol = kept[3], kept[4]
    rows = wjb.shape[0]
    c, c2, dmu = np.empty(rows), np.empty(rows), np.empty(rows)
    x2, q2, v2, w2 = x.copy(), q.copy(), v.copy(), w.copy()
    d = np.empty((len(x), 6))
    jl, lu = np.empty((0, 2, 6)), np.empty(0)   # made once Newton needs them
    r = jk.rotations(q)
    r2 = np.empty_like(r)
    jk.violation(cons, x, r, c)
    worst = _worst(c)
    iters, newton, singular = 0, False, False
    while worst >= tol and iters < iterations and np.isfinite(worst):
        iters += 1
        for i in range(rows):
            c[i] = -c[i]
        if newton:
            jk.lu_solve(pat, lu, c, dmu)
        else:
            jk.solve(pat, chol, c, dmu)
        step = 1.0
        while True:
            jk.zero(d)
            jk.spread(pat[jk.BODY], wjb, dmu, step, d)
            _apply(body, x, q, v, w, d, h, x2, q2, v2, w2)
            jk.rotations_into(q2, r2)
            jk.violation(cons, x2, r2, c2)
            worst2 = _worst(c2)
            if worst2 < worst or step < 1e-3:
                break
            step *= 0.5
        done = False
        if worst2 > 0.05 * worst:
            if (newton and worst2 > 0.5 * worst) or (singular and worst2 > 0.9 * worst):   # stalled
                done = True
            elif not singular:
                if not len(lu):
                    jl, lu = np.empty((rows, 2, 6)), np.empty(2 * len(pat[jk.ROWIDX]))
                jk.blocks(cons, x2, r2, jl)
                newton = jk.lu_factor(pat, jl, wjb, lu)
                singular = not newton   # redundant rows: the kept matrix, regularised, goes on
        _rows(x2, x, body[7])
        _rows(q2, q, body[7])
        _rows(v2, v, body[7])
        _rows(w2, w, body[7])
        r, r2 = r2, r   # q's other rows are q2's already
        for i in range(rows):
            c[i] = c2[i]
        worst = worst2
        if done:
            break
    return iters, worst, r


@njit(cache=True)
def spring_forces(spr, x, r, v, w, f, tau):
    """Add the springs' forces and torques at (x, rotations r, v, w) into f, tau (N, 3):
    F = -k (|d| - L) - c (relative anchor speed along d), at each anchor."""
    a, b, ra, rb, length, stiffness, damping = spr
    m = len(a)
    pa, la, pb, lb = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
    jk.anchors(a, ra, x, r, pa, la)
    jk.anchors(b, rb, x, r, pb, lb)
    rel, u = np.empty(3), np.empty(3)
    for s in range(m):
        size = np.sqrt((pa[s, 0] - pb[s, 0]) ** 2 + (pa[s, 1] - pb[s, 1]) ** 2 + (pa[s, 2] - pb[s, 2]) ** 2)
        for e in range(3):
            u[e] = (pa[s, e] - pb[s, e]) / max(size, 1e-12)
            rel[e] = 0.0
        for side in range(2):
            k, lever, sign = (a[s], la, 1.0) if side == 0 else (b[s], lb, -1.0)
            if k >= 0:
                rel[0] += sign * (v[k, 0] + w[k, 1] * lever[s, 2] - w[k, 2] * lever[s, 1])
                rel[1] += sign * (v[k, 1] + w[k, 2] * lever[s, 0] - w[k, 0] * lever[s, 2])
                rel[2] += sign * (v[k, 2] + w[k, 0] * lever[s, 1] - w[k, 1] * lever[s, 0])
        mag = -stiffness[s] * (size - length[s]) - damping[s] * (rel[0] * u[0] + rel[1] * u[1] + rel[2] * u[2])
        f0, f1, f2 = u[0] * mag, u[1] * mag, u[2] * mag
        for side in range(2):
            k, lever, sign = (a[s], la, 1.0) if side == 0 else (b[s], lb, -1.0)
            if k >= 0:
                f[k, 0] += sign * f0
                f[k, 1] += sign * f1
                f[k, 2] += sign * f2
                tau[k, 0] += sign * (lever[s, 1] * f2 - lever[s, 2] * f1)
                tau[k, 1] += sign * (lever[s, 2] * f0 - lever[s, 0] * f2)
                tau[k, 2] += sign * (lever[s, 0] * f1 - lever[s, 1] * f0)


@njit(cache=True)
def _frame(r, k, a0, a1, a2, transpose):
    """R[k] a, or R[k]^T a, as a 3-tuple."""
    if transpose:
        return (r[k, 0, 0] * a0 + r[k, 1, 0] * a1 + r[k, 2, 0] * a2, r[k, 0, 1] * a0 + r[k, 1, 1] * a1
                + r[k, 2, 1] * a2, r[k, 0, 2] * a0 + r[k, 1, 2] * a1 + r[k, 2, 2] * a2)
    return (r[k, 0, 0] * a0 + r[k, 0, 1] * a1 + r[k, 0, 2] * a2, r[k, 1, 0] * a0 + r[k, 1, 1] * a1
            + r[k, 1, 2] * a2, r[k, 2, 0] * a0 + r[k, 2, 1] * a1 + r[k, 2, 2] * a2)


@njit(cache=True)
def _via(r, k, m0, m1, m2, a0, a1, a2):
    """R[k] diag(m) R[k]^T a as a 3-tuple: momentum from angular velocity (m the moments)
    or back (m their inverses)."""
    b0, b1, b2 = _frame(r, k, a0, a1, a2, True)
    return _frame(r, k, m0 * b0, m1 * b1, m2 * b2, False)


@njit(cache=True)
def _through(r, k, m0, m1, m2, a, out):
    """out[k] = R[k] diag(m) R[k]^T a[k] (_via)."""
    out[k, 0], out[k, 1], out[k, 2] = _via(r, k, m0, m1, m2, a[k, 0], a[k, 1], a[k, 2])


@njit(cache=True)
def _pick(e, o0, o1, s0, s1, s2):
    """Body axis e's component of a vector given on the split axes (s0, s1, s2), which
    are the body's axes o0, o1 and the third."""
    return s0 if e == o0 else (s1 if e == o1 else s2)


@njit(cache=True)
def turn(q, k, r, lm, split, h, out):
    """out[k]: q[k] after a step h of torque-free rotation with world angular momentum
    lm[k] (r: the rotation matrices at q), by engine.physics.free_rotation's splitting
    lo(h/2) hi(h) lo(h/2) iso(h)."""
    order, sign2, iso, c_lo, c_hi = split
    lb = _frame(r, k, lm[k, 0], lm[k, 1], lm[k, 2], True)
    o0, o1, o2 = order[k, 0], order[k, 1], order[k, 2]
    l0, l1, l2 = lb[o0], lb[o1], lb[o2] * sign2[k]
    a1, b1, s, c = _half_turn((0.5 * h) * c_lo[k] * l0)
    l1, l2 = c * l1 + s * l2, c * l2 - s * l1
    a2, b2, s, c = _half_turn(h * c_hi[k] * l2)
    t3 = (0.5 * h) * c_lo[k] * (c * l0 + s * l1)
    a3, b3 = np.sin(t3), np.cos(t3)
    x, y, z, w = a1 * b2, -a1 * a2, b1 * a2, b1 * b2
    s0, s1, s2 = x * b3 + w * a3, y * b3 + z * a3, (z * b3 - y * a3) * sign2[k]   # on split axes lo, mid, hi
    p = _qmul((q[k, 0], q[k, 1], q[k, 2], q[k, 3]), (_pick(0, o0, o1, s0, s1, s2), _pick(1, o0, o1, s0, s1, s2),
                                                     _pick(2, o0, o1, s0, s1, s2), w * b3 - x * a3))
    m0, m1, m2 = lm[k, 0], lm[k, 1], lm[k, 2]
    size = np.sqrt(m0 * m0 + m1 * m1 + m2 * m2)
    half = (0.5 * h) * iso[k] * size
    scale = np.sin(half) / (size if size > 0.0 else 1.0)
    _store(_qmul((m0 * scale, m1 * scale, m2 * scale, np.cos(half)), p), out, k)


@njit(cache=True)
def _loads(body, load, spr, x, r, v, w, lm, f, tau):
    """Gravity, damping (on v and the momenta lm), springs at (x, r, v, w) and the extra
    force and torque, into f and tau."""
    mass = body[5]
    g, damping, extra_f, extra_t = load
    c = damping[0]
    jk.zero(f)
    jk.zero(tau)
    spring_forces(spr, x, r, v, w, f, tau)
    for k in range(len(mass)):
        for e in range(3):
            f[k, e] += mass[k] * g[e] - c * mass[k] * v[k, e] + extra_f[k, e]
            tau[k, e] += extra_t[k, e] - c * lm[k, e]


@njit(cache=True)
def _kick(body, load, spr, x, r, v, w, lm, f, tau, inv, h, first_order):
    """A half kick of v and w at (x, r): with the splitting from the momenta lm (w then
    their angular velocities), else (`first_order`) by the torques, the gyroscopic
    -w x I w among them, on w itself (lm is then made I w)."""
    inv_mass, inertia = body[4], body[6]
    n = len(inv_mass)
    if first_order:
        for k in range(n):
            _through(r, k, inertia[k, 0], inertia[k, 1], inertia[k, 2], w, lm)
    _loads(body, load, spr, x, r, v, w, lm, f, tau)
    if first_order:
        for k in range(n):
            tau[k, 0] -= w[k, 1] * lm[k, 2] - w[k, 2] * lm[k, 1]
            tau[k, 1] -= w[k, 2] * lm[k, 0] - w[k, 0] * lm[k, 2]
            tau[k, 2] -= w[k, 0] * lm[k, 1] - w[k, 1] * lm[k, 0]
    for k in range(n):
        for e in range(3):
            v[k, e] += 0.5 * h * inv_mass[k] * f[k, e]
            if first_order:
                tau[k, e] *= 0.5 * h
            else:
                lm[k, e] += 0.5 * h * tau[k, e]
        if first_order:
            d0, d1, d2 = _via(r, k, inv[k, 0], inv[k, 1], inv[k, 2], tau[k, 0], tau[k, 1], tau[k, 2])
            w[k, 0], w[k, 1], w[k, 2] = w[k, 0] + d0, w[k, 1] + d1, w[k, 2] + d2
        else:
            _through(r, k, inv[k, 0], inv[k, 1], inv[k, 2], lm, w)


@njit(cache=True)
def _outcome(kept):
    """The worst factorisation outcome since the last call (the kept flags'), cleared."""
    flags = kept[5]
    out = flags[1]
    flags[1] = 0
    return out


@njit(cache=True)
def step(cons, pat, kept, body, load, spr, split, first_order, h, tol, iterations, accept, may_split, x, q, v, w):
    """One RATTLE sub-step of h from `body` into (x, q, v, w), turning bodies by the
    splitting or (`first_order`) by exp(h w / 2). Returns the SHAKE iterations, the
    violation left, whether the step was finished (where SHAKE ends above max(accept,
    tol) and `may_split`, nothing past SHAKE is done: the caller redoes the step as two
    halves) and the worst factorisation outcome the kept flags held (then cleared)."""
    x0, q0, v0, w0, inv_mass, mass, inertia, jointed = body
    n = len(x0)
    r0 = jk.rotations(q0)
    inv = jk.inverse_moments(inv_mass, inertia)
    lm, f, tau = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    for k in range(n):
        _through(r0, k, inertia[k, 0], inertia[k, 1], inertia[k, 2], w0, lm)
        for e in range(3):
            v[k, e], w[k, e] = v0[k, e], w0[k, e]
    _kick(body, load, spr, x0, r0, v, w, lm, f, tau, inv, h, first_order)
    for k in range(n):
        if inv_mass[k] > 0.0:
            for e in range(3):
                x[k, e] = x0[k, e] + h * v[k, e]
            if first_order:
                rotate_by(q0, k, h * w[k, 0], h * w[k, 1], h * w[k, 2], q)
            else:
                turn(q0, k, r0, lm, split, h, q)
        else:
            for e in range(4):
                q[k, e] = q0[k, e]
            for e in range(3):
                x[k, e] = x0[k, e]
        if not first_order:   # SHAKE adds only its corrections to w
            for e in range(3):
                w[k, e] = 0.0
    iters, worst = 0, 0.0
    if not len(cons[0]):
        r = jk.rotations(q)
    else:   # SHAKE leaves the rotations at q
        if not _same(kept, x0, q0, jointed):
            _rebuild(cons, pat, kept, x0, q0, r0, inv, inv_mass)
        iters, worst, r = shake(cons, pat, kept, body, x, q, v, w, h, tol, iterations)
        if may_split and not worst <= max(accept, tol):
            return iters, worst, False, _outcome(kept)
        if not first_order:   # w is W J^T mu / h here: its angular impulses go into L
            for k in jointed:
                d0, d1, d2 = _via(r0, k, inertia[k, 0], inertia[k, 1], inertia[k, 2], w[k, 0], w[k, 1], w[k, 2])
                lm[k, 0], lm[k, 1], lm[k, 2] = lm[k, 0] + d0, lm[k, 1] + d1, lm[k, 2] + d2
    if not first_order:
        for k in range(n):
            _through(r, k, inv[k, 0], inv[k, 1], inv[k, 2], lm, w)
    _kick(body, load, spr, x, r, v, w, lm, f, tau, inv, h, first_order)
    for k in range(n):
        if inv_mass[k] <= 0.0:
            for e in range(3):
                v[k, e], w[k, e] = 0.0, 0.0
    if len(cons[0]):   # the projection's system at the step's end, from the rotations just made
        if not _same(kept, x, q, jointed):
            _rebuild(cons, pat, kept, x, q, r, inv, inv_mass)
        _project(pat, kept, v, w)
    return iters, worst, True, _outcome(kept)
