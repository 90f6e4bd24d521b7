"""The exact islands' compiled loops (numba, cached; imported only where they run): one
island's rows (contacts in threes: normal, two tangents; a limit's one row; the
joints' rows after them) held sparsely, as two sides of six numbers per row (the body,
J's part and W J^T's part), and everything the direct contact solve does with them:
the Delassus matrix K = J W J^T from the sides that share a body, the rows' speeds,
the active-set direct solve (engine.physics.island_active, island_direct), projected
Gauss-Seidel (the one row update, engine.physics.row_sweep: on the contacts' Schur complement where
the joints' rows are eliminated, else in velocity form, reading and moving the bodies'
velocity changes), the impulses' velocity change, and the split-impulse push-out.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.island_active import active_set, direct
from engine.physics.island_direct import eliminate, joints_back, regularisation
from engine.physics.island_newton import newton
from engine.physics.joint_kernels import spread, times, weighted
from engine.physics.row_sweep import contact_bounds, dense_sweep, inverse_diagonal, project, sweep

OMEGA = 1.3   # the coupled system's passes over-relaxed: on a falling ragdoll's systems 120 passes
              # come 3 to 30 times nearer the answer than 200 plain ones; from about 1.6 the
              # friction discs' projection makes them diverge
SCHUR_OMEGA = 1.3  # the passes on the contacts' Schur complement (joints eliminated): on a falling ragdoll's
                   # systems 120 leave the median impulse 3e-6 of the largest from the answer (3e-2 after
                   # 120 velocity-form passes over every row)
NEWTON_AFTER = 20    # passes on the Schur complement before Newton's method (island_newton) finishes them
                     # (by then the rows that push and the contacts that slide are mostly found), and as
                     # many again before its second try where the first does not get there ...
NEWTON_STEPS = 8     # ... each try's steps and factors at most (a falling ragdoll's 222 systems that leave the
NEWTON_FACTORS = 2   # direct answer, measured: 15 converge in the passes alone, 193 in the first try, 11 in the
                     # second, 3 in neither, their passes running on to the cap)


@njit(cache=True)
def sides(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m, jb, jside, inv_i):
    """The rows' two sides: body (R, 2), J (R, 2, 6) and W J^T (R, 2, 6), for the m
    contacts' and limits' row triples (lin, ang_a/b, resp_a/b: (m, 3, 3) as
    engine.physics.pgs.prepare gives them; side b enters with a minus) then the joints'
    rows (jb (r, 2, 6), jside (r, 2), the world padded as the last body)."""
    m, r = len(ia), len(jb)
    n = 3 * m + r
    body = np.empty((n, 2), dtype=np.int64)
    jac = np.zeros((n, 2, 6))
    wjt = np.zeros((n, 2, 6))
    for c in range(m):
        a, b = ia[c], ib[c]
        for k in range(3):
            i = 3 * c + k
            body[i, 0], body[i, 1] = a, b
            for d in range(3):
                jac[i, 0, d] = lin[c, k, d]
                jac[i, 0, 3 + d] = ang_a[c, k, d]
                jac[i, 1, d] = -lin[c, k, d]
                jac[i, 1, 3 + d] = -ang_b[c, k, d]
                wjt[i, 0, d] = inv_m[a] * lin[c, k, d]
                wjt[i, 0, 3 + d] = resp_a[c, k, d]
                wjt[i, 1, d] = -inv_m[b] * lin[c, k, d]
                wjt[i, 1, 3 + d] = -resp_b[c, k, d]
    for t in range(r):
        i = 3 * m + t
        for side in range(2):
            body[i, side] = jside[t, side]
            for d in range(6):
                jac[i, side, d] = jb[t, side, d]
    weighted(body[3 * m:], jb, inv_m, inv_i, wjt[3 * m:])   # the joints' W J^T, as the joint solver's
    return body, jac, wjt


@njit(cache=True)
def delassus(body, jac, wjt):
    """K = J W J^T (R, R): row i's J against row j's W J^T on every body they share,
    gathered body by body (each body's rows that it moves, W J^T not zero there: the
    world and fixed bodies move none), so the cost is the sum of each body's rows
    squared, not every pair of rows; each pair once, K symmetric to the bit (J_i W J_j^T
    = J_j W J_i^T, W symmetric)."""
    n = len(body)
    nb = 0
    for i in range(n):
        nb = max(nb, body[i, 0] + 1, body[i, 1] + 1)
    count = np.zeros(nb + 1, dtype=np.int64)
    moves = np.zeros((n, 2), dtype=np.bool_)
    for i in range(n):
        for s in range(2):
            for d in range(6):
                if wjt[i, s, d] != 0.0:
                    moves[i, s] = True
                    break
            if moves[i, s]:
                count[body[i, s] + 1] += 1
    for b in range(nb):
        count[b + 1] += count[b]
    row = np.empty(count[nb], dtype=np.int64)
    side = np.empty(count[nb], dtype=np.int64)
    fill = count[:nb].copy()
    for i in range(n):
        for s in range(2):
            if moves[i, s]:
                b = body[i, s]
                row[fill[b]], side[fill[b]] = i, s
                fill[b] += 1
    k = np.zeros((n, n))
    for b in range(nb):
        for p in range(count[b], count[b + 1]):
            i, s = row[p], side[p]
            for q in range(p, count[b + 1]):
                j, t = row[q], side[q]
                acc = 0.0
                for d in range(6):
                    acc += jac[i, s, d] * wjt[j, t, d]
                k[i, j] += acc
                if j != i:
                    k[j, i] += acc
    return k


@njit(cache=True)
def speeds(body, jac, u):
    """J u (R,): each row's velocity from the bodies' (N + 1, 6) velocities (the world's
    row zero; joint_kernels.times, whose -1 world never occurs here)."""
    out = np.empty(len(body))
    times(body, jac, u, out)
    return out


@njit(cache=True)
def change(body, wjt, lam, nb):
    """W J^T lambda as the bodies' (nb, 6) velocity changes (joint_kernels.spread)."""
    du = np.zeros((nb, 6))
    spread(body, wjt, lam, 1.0, du)
    return du


@njit(cache=True)
def clip(lam, m, mu):
    """lambda inside its bounds: each contact's normal impulse >= 0, its two friction
    impulses inside the disc of radius mu times it; the rows after the contacts free
    (row_sweep.project on the contacts' bounds: the one projection rule)."""
    lo, hi, bound, mus = contact_bounds(len(lam), m, mu)
    return project(lam, lo, hi, bound, mus)


@njit(cache=True)
def gauss_seidel(body, jac, wjt, k, rhs, lam, m, mu, iterations, tol, nb, omega=1.0):
    """Projected Gauss-Seidel on K lambda = rhs in velocity form, improving `lam` in
    place with the one row update (engine.physics.row_sweep, which the iterative islands
    sweep with too): contact normals >= 0, each contact's two friction rows updated
    together from the same velocities and scaled into the disc of radius mu times its
    normal impulse, the rows after the contacts free. Returns the passes run (stops when
    no impulse changes by more than tol). `omega`: each row's step times this
    (successive over-relaxation; 1 is plain Gauss-Seidel)."""
    du = change(body, wjt, lam, nb)
    inv_d = inverse_diagonal(k)
    lo, hi, bound, mus = contact_bounds(len(rhs), m, mu)
    order = np.arange(m)
    for it in range(iterations):
        if sweep(body, jac, wjt, inv_d, rhs, lam, lo, hi, bound, mus, du, order, 0, m, 3 * m, True, omega) < tol:
            return it + 1
    return iterations


@njit(cache=True)
def in_cones(lam, m, mu):
    """Every contact's friction inside its disc, |lambda_t| <= mu lambda_n (with a hair
    of tolerance)."""
    for c in range(m):
        i = 3 * c
        if not np.sqrt(lam[i + 1] ** 2 + lam[i + 2] ** 2) <= mu[c] * lam[i] + 1e-12:   # NaN: outside
            return False
    return True


@njit(cache=True)
def live(k, m):
    """The rows of m contacts' (and limits') triples that anything moves (K_rr > 0): each
    normal row, and its tangents with it (a limit has none; a normal row nothing moves
    takes its tangents out with it: their disc is 0)."""
    rows = np.empty(3 * m, dtype=np.int64)
    cnt = 0
    for c in range(m):
        i = 3 * c
        if not k[i, i] > 0.0:
            continue
        rows[cnt] = i
        cnt += 1
        for t in (1, 2):
            if k[i + t, i + t] > 0.0:
                rows[cnt] = i + t
                cnt += 1
    return rows[:cnt]


@njit(cache=True)
def schur_gauss_seidel(schur, rc, lam, m, mu, iterations, tol, omega=1.0):
    """Projected Gauss-Seidel on the contacts' Schur complement (the joints' rows
    eliminated exactly: engine.physics.island_direct.eliminate), improving the m
    contacts' and limits' `lam` (3 m,) in place with the dense form of the one row update
    (row_sweep.dense_sweep) over the rows anything moves (`live`; the others' impulses
    0); after NEWTON_AFTER passes (and again after twice as many) Newton's method takes
    their answer the rest of the way (engine.physics.island_newton: the passes' own fixed
    point, to max |F| < tol), the passes going on from its best point where it does not. Returns the passes
    run (stops when no impulse changes by more than tol)."""
    rows = live(schur, m)
    n = len(rows)
    lo, hi, bound, mus = contact_bounds(3 * m, m, mu)
    at = np.full(3 * m, -1, dtype=np.int64)
    for p in range(n):
        at[rows[p]] = p
    s = np.empty((n, n))
    r, x, inv_d = np.empty(n), np.empty(n), np.empty(n)
    c_lo, c_hi, c_mu = np.empty(n), np.empty(n), np.empty(n)
    c_bound = np.full(n, -1, dtype=np.int64)
    for p in range(n):
        i = rows[p]
        for q in range(n):
            s[p, q] = schur[i, rows[q]]
        r[p], x[p], inv_d[p] = rc[i], lam[i], 1.0 / schur[i, i]
        c_lo[p], c_hi[p], c_mu[p] = lo[i], hi[i], mus[i]
        if bound[i] >= 0:
            c_bound[p] = at[bound[i]]
    for p in range(n):   # the residual r - S x, kept up to date by the sweeps
        acc = r[p]
        for q in range(n):
            acc -= s[p, q] * x[q]
        r[p] = acc
    passes = iterations
    for it in range(iterations):
        if it % NEWTON_AFTER == 0 and 0 < it <= 2 * NEWTON_AFTER and newton(
                s, r, x, inv_d, c_lo, c_hi, c_bound, c_mu, tol, NEWTON_STEPS, NEWTON_FACTORS):
            x = project(x, c_lo, c_hi, c_bound, c_mu)
            passes = it
            break
        if dense_sweep(s, r, x, inv_d, c_lo, c_hi, c_bound, c_mu, omega) < tol:
            passes = it + 1
            break
    lam[:] = 0.0
    for p in range(n):
        lam[rows[p]] = x[p]
    return passes


@njit(cache=True)
def with_joints(lam_c, n, elim):
    """The whole system's impulses (n,) from the contacts' and limits' lam_c (3 m,): the
    joints' after them recovered from the elimination (island_direct.joints_back)."""
    lam = np.zeros(n)
    lam[:len(lam_c)] = lam_c
    lam[len(lam_c):] = joints_back(elim, lam_c)
    return lam


@njit(cache=True)
def impulses(body, jac, wjt, k, target, u, m, mu, warm, iterations, warm_iterations, tol):
    """The coupled system's impulses (3 m contact and limit rows, then the joints') that
    bring the rows to `target` from velocities u (N + 1, 6). Returns lambda, the velocity
    change (N + 1, 6) and the elimination (ok, the joints' (island_direct.eliminate),
    S, eps) for the push-out (`push_eliminated`; ok False: none made).

    - Given `warm` of this system's length (last step's impulses, where the caller found
      the system the same one and the bodies still: a ragdoll lying down), the passes
      carry on from it clipped (`warm_iterations`) over every row in velocity form, with
      no direct solve (lying down it never holds: friction shared by joined bodies) and
      no elimination. The joints' impulses carried from step to step damp the rocking
      that exact joints let a limb keep up for seconds (measured: asleep by 4 s, not 6.5).
    - Else the joints' rows (after the contacts') are eliminated (island_direct.
      eliminate) and the direct answer found on the contacts' Schur complement; where it
      leaves a friction disc or a dropped contact approaching faster than its target,
      `iterations` passes on that Schur complement from it clipped, the joints exact.
    - Only where the joints' block cannot be factored do the passes sweep every row."""
    n = len(target)
    nc = 3 * m
    rhs = target - speeds(body, jac, u)
    if len(warm) == n:
        lam = clip(warm, m, mu)
        gauss_seidel(body, jac, wjt, k, rhs, lam, m, mu, warm_iterations, tol, len(u), OMEGA)
        return lam, change(body, wjt, lam, len(u)), no_elimination()
    eps = regularisation(k)
    behind = 1e-9 + 1e-9 * np.abs(rhs).max() if n else 1e-9
    if n > nc:
        ok, joints, schur, rc = eliminate(k, rhs, nc, eps)
        if ok:
            lam_c = active_set(schur, rc, m, 3, 0, eps)
            if not settled(schur, rc, lam_c, m, mu, behind):
                lam_c = clip(lam_c, m, mu)
                schur_gauss_seidel(schur, rc, lam_c, m, mu, iterations, tol, SCHUR_OMEGA)
            lam = with_joints(lam_c, n, joints)
            return lam, change(body, wjt, lam, len(u)), (ok, joints, schur, eps)
    lam = direct(k, rhs, m, 3, n - nc)
    if not settled(k, rhs, lam, m, mu, behind):
        lam = clip(lam, m, mu)
        gauss_seidel(body, jac, wjt, k, rhs, lam, m, mu, iterations, tol, len(u), OMEGA)
    return lam, change(body, wjt, lam, len(u)), no_elimination()


@njit(cache=True)
def settled(k, rhs, lam, m, mu, behind):
    """The direct answer lam (of k lam = rhs: the whole system, or the contacts' Schur
    complement with the joints' impulses in it) holds: every friction inside its disc,
    and no dropped contact approaching faster than its target (by more than `behind`)."""
    if not in_cones(lam, m, mu):
        return False
    for c in range(m):
        i = 3 * c
        if lam[i] <= 0.0:
            res = -rhs[i]
            for j in range(len(lam)):
                res += k[i, j] * lam[j]
            if res < -behind:
                return False
    return True


@njit(cache=True)
def no_elimination():
    """`impulses`' elimination where none was made (ok False; the push-out makes its own)."""
    none, at = np.zeros((0, 0)), np.zeros(0, dtype=np.int64)
    return False, (none, at, at, none, at, at, np.zeros(0)), none, 0.0


@njit(cache=True)
def push(body, wjt, k, bias, m, nb):
    """Split impulses: the pseudo-velocities (nb, 6) that move each contact's (and
    limit's) normal row by bias (m,), the rows after the contacts (joints) held at 0."""
    n = len(body)
    extra = n - 3 * m
    rows = np.empty(m + extra, dtype=np.int64)
    for c in range(m):
        rows[c] = 3 * c
    for t in range(extra):
        rows[m + t] = 3 * m + t
    sub = np.empty((len(rows), len(rows)))
    for p in range(len(rows)):
        for q in range(len(rows)):
            sub[p, q] = k[rows[p], rows[q]]
    rhs = np.zeros(len(rows))
    rhs[:m] = bias
    p = direct(sub, rhs, m, 1, extra)
    lam = np.zeros(n)
    for i in range(len(rows)):
        lam[rows[i]] = p[i]
    return change(body, wjt, lam, nb)


@njit(cache=True)
def push_eliminated(body, wjt, k, bias, m, nb, elim):
    """`push` from the impulses' elimination of the joints (their factor and the
    contacts' Schur complement, whose normal rows are the push-out's system with the
    joints held at 0): the same answer without factoring the joints' block again; `push`
    itself where there was no elimination."""
    ok, joints, schur, eps = elim
    if not ok:
        return push(body, wjt, k, bias, m, nb)
    nc = 3 * m
    sub = np.empty((m, m))
    for c in range(m):
        for d in range(m):
            sub[c, d] = schur[3 * c, 3 * d]
    p = active_set(sub, bias, m, 1, 0, eps)
    lam_c = np.zeros(nc)
    for c in range(m):
        lam_c[3 * c] = p[c]
    low, nz, order, y, cols, lead, _ = joints
    held = (low, nz, order, y, cols, lead, np.zeros(len(body) - nc))   # the joints' rows' target 0
    return change(body, wjt, with_joints(lam_c, len(body), held), nb)
