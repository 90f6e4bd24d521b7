"""The exact islands' compiled kernels (engine.physics.island_kernel) against
independent answers on random islands: K from the rows' sides against the dense
J W J^T, the active-set direct solve against numpy's dense solve on the same active
rows (and its complementarity), the velocity-form Gauss-Seidel against the dense
bounded Gauss-Seidel (solver_kernels.box_pgs, and both against plain numpy's) pass for
pass, the push-out holding the
joints' rows at 0, and a singular or non-finite system answered, not raised."""

from __future__ import annotations

import numpy as np
import pytest

from engine.physics import constraints as cons
from engine.physics import island_kernel as ik
from engine.physics.bodies import pad_zero
from engine.physics.island_direct import REGULARISE, solve_spd
from engine.physics.pgs import prepare
from tests.helpers import dense_gauss_seidel, island_rows, random_bodies


def island(seed: int = 0, joints: bool = True):
    """Five bodies, six contacts between them and the world, and (`joints`) a ball and a
    hinge joining three of them: their rows (tests.helpers.Island) and the dense J and W J^T."""
    rng = np.random.default_rng(seed)
    n = 5
    b = random_bodies(n, rng)
    x, q = b.x, b.q
    ia = np.array([0, 1, 2, 3, 4, 0])
    ib = np.array([n, 0, 1, n, 2, 3])
    normal = rng.normal(size=(6, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    point = x[ia] + rng.normal(scale=0.2, size=(6, 3))
    inv_m, inv_i = pad_zero(b.inv_mass), pad_zero(b.inv_inertia_world())
    lin, ang_a, ang_b, resp_a, resp_b, _ = prepare(ia, ib, point, normal, pad_zero(x), inv_m, inv_i)
    rows = None
    if joints:
        spec = cons.joint_rows("ball", 1, 0, [0.0, 0.1, 0.0], [0.3, 0.0, -0.1])
        spec += cons.joint_rows("hinge", 2, 1, [0.0, 0.1, 0.1], [0.1, 0.0, 0.0], [1, 0, 0], [0, 1, 0])
        j = cons.from_rows(spec, x, q)
        rows = (cons.blocks(j, x, q), cons.row_bodies(j))
    s = island_rows(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m, inv_i, n, rows)
    jac, wjt = _dense(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m, inv_i, rows, n)
    return s, jac, wjt, rng


def _dense(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m, inv_i, joint_rows, n):
    """J (R, 6 (n + 1)) and W J^T from the builder's rows by hand (side b with a minus)
    and the joints' blocks, as the dense exact path once laid them out."""
    cols = 6 * (n + 1)
    jrows, wrows = [], []
    for c in range(len(ia)):
        for k in range(3):
            j, w = np.zeros(cols), np.zeros(cols)
            a, b = 6 * ia[c], 6 * ib[c]
            j[a:a + 3], j[a + 3:a + 6] = lin[c, k], ang_a[c, k]
            j[b:b + 3], j[b + 3:b + 6] = -lin[c, k], -ang_b[c, k]
            w[a:a + 3], w[a + 3:a + 6] = inv_m[ia[c]] * lin[c, k], resp_a[c, k]
            w[b:b + 3], w[b + 3:b + 6] = -inv_m[ib[c]] * lin[c, k], -resp_b[c, k]
            jrows.append(j)
            wrows.append(w)
    if joint_rows is not None:
        for block, body in zip(*joint_rows, strict=True):
            j, w = np.zeros(cols), np.zeros(cols)
            for side in range(2):
                g = n if body[side] < 0 else body[side]
                j[6 * g:6 * g + 6] += block[side]
                w[6 * g:6 * g + 3] += inv_m[g] * block[side, :3]
                w[6 * g + 3:6 * g + 6] += inv_i[g] @ block[side, 3:]
            jrows.append(j)
            wrows.append(w)
    return np.array(jrows), np.array(wrows).T


def _reference_direct(k, rhs, m, per, extra):
    """The numpy active set: solve (K + eps I) on the active rows, drop contacts whose
    normal impulse comes out negative, again."""
    active = np.ones(m, dtype=bool)
    eps = REGULARISE * np.trace(k) / len(k)
    while True:
        rows = np.flatnonzero(np.concatenate([np.repeat(active, per), np.ones(extra, dtype=bool)]))
        lam = np.zeros(len(rhs))
        lam[rows] = np.linalg.solve(k[np.ix_(rows, rows)] + eps * np.eye(len(rows)), rhs[rows])
        pulling = active & (lam[0:per * m:per] < 0)
        if not pulling.any():
            return lam
        active &= ~pulling


def _bounds(m, extra, mu):
    """box_pgs's bounds for rows in threes (normal >= 0, both tangents bound to it) and
    `extra` free rows."""
    n = 3 * m + extra
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    lo[0:3 * m:3] = 0.0
    bound = np.full(n, -1, dtype=np.int64)
    mus = np.zeros(n)
    for c in range(m):
        bound[3 * c + 1:3 * c + 3] = 3 * c
        mus[3 * c + 1:3 * c + 3] = mu[c]
    return lo, hi, bound, mus


def test_k_from_the_sides_is_the_dense_delassus_matrix():
    s, jac, wjt, _ = island()
    assert len(s.body) == 3 * 6 + 3 + 5   # six contacts in threes, a ball's 3 rows and a hinge's 5
    np.testing.assert_allclose(s.k, jac @ wjt, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.k, s.k.T, rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", range(4))   # 1 to 3 of the 6 contacts stay pushing in each
def test_direct_solve_is_numpys_active_set(seed):
    s, _, _, rng = island(seed)
    rhs = rng.normal(size=len(s.body))
    extra = len(s.body) - 3 * s.m
    lam = ik.direct(s.k, rhs, s.m, 3, extra)
    want = _reference_direct(s.k, rhs, s.m, 3, extra)
    np.testing.assert_allclose(lam, want, rtol=1e-8, atol=1e-8)
    normal = want[0:3 * s.m:3]
    assert np.all(normal >= 0.0) and 0 < np.count_nonzero(normal) < s.m   # some contacts dropped, not all


def test_velocity_form_gauss_seidel_is_the_dense_one():
    from engine.physics.solver_kernels import box_pgs

    s, _, _, rng = island(3)
    rhs = rng.normal(size=len(s.body))
    mu = np.full(s.m, 0.4)
    extra = len(s.body) - 3 * s.m
    start = ik.clip(rng.normal(size=len(rhs)), s.m, mu)   # from impulses already on the bodies
    for passes in (1, 7, 40):
        mine = start.copy()
        ik.gauss_seidel(s.body, s.jac, s.wjt, s.k, rhs, mine, s.m, mu, passes, 0.0, s.bodies)
        dense = start.copy()
        box_pgs(s.k, rhs, dense, *_bounds(s.m, extra, mu), passes, 0.0)
        np.testing.assert_allclose(mine, dense, rtol=1e-9, atol=1e-9)
        ref = start.copy()   # both against plain numpy (they share engine.physics.row_sweep's projection)
        dense_gauss_seidel(s.k, rhs, ref, s.m, mu, passes)
        np.testing.assert_allclose(dense, ref, rtol=1e-9, atol=1e-9)
    tangent = np.hypot(mine[1:3 * s.m:3], mine[2:3 * s.m:3])
    assert np.all(tangent <= 0.4 * mine[0:3 * s.m:3] + 1e-12) and np.all(mine[0:3 * s.m:3] >= 0)


def _reference_pgs(k, rhs, lam, m, mu, passes, tol, omega):
    """Projected Gauss-Seidel over-relaxed by omega on the dense K, written out row by
    row: each contact's normal (>= 0), then its two tangents from the same impulses
    scaled into the disc of radius mu times the normal, then the free rows."""
    lam = lam.copy()
    n = len(rhs)
    for _ in range(passes):
        biggest = 0.0
        for c in range(m):
            i = 3 * c
            new = max(lam[i] + omega * (rhs[i] - k[i] @ lam) / k[i, i], 0.0)
            biggest = max(biggest, abs(new - lam[i]))
            lam[i] = new
            t = lam[i + 1:i + 3] + omega * (rhs[i + 1:i + 3] - k[i + 1:i + 3] @ lam) / np.diag(k)[i + 1:i + 3]
            size, most = np.hypot(*t), mu[c] * lam[i]
            if size > most:
                t = t * (most / size if size > 0 else 0.0)
            biggest = max(biggest, np.abs(t - lam[i + 1:i + 3]).max())
            lam[i + 1:i + 3] = t
        for r in range(3 * m, n):
            delta = omega * (rhs[r] - k[r] @ lam) / k[r, r]
            biggest = max(biggest, abs(delta))
            lam[r] += delta
        if biggest < tol:
            break
    return lam


@pytest.mark.parametrize("seed", range(4))
def test_coupled_impulses_are_the_dense_reference(seed):
    """ik.impulses against numpy: the direct answer where it holds, else the fixed point
    of Gauss-Seidel over-relaxed by ik.SCHUR_OMEGA on the contacts' Schur complement (the
    joints' rows eliminated: S = K_cc - K_cj K_jj^-1 K_jc) from the direct answer clipped,
    written out densely and run to 1e-13 (the kernel's passes finished by Newton's
    method, engine.physics.island_newton, get there); the joints' impulses then
    K_jj^-1 (r_j - K_jc lambda_c), so the joints' rows hold exactly. From a warm start
    given: 50 passes over every row in velocity form (over-relaxed by ik.OMEGA)."""
    s, jac, wjt, rng = island(seed)
    nc = 3 * s.m
    extra = len(s.body) - nc
    u = rng.normal(size=(s.bodies, 6))
    u[-1] = 0.0
    target = np.zeros(len(s.body))
    mu = np.full(s.m, 0.3)
    rhs = target - jac @ u.reshape(-1)
    eps = 1e-9 * np.trace(s.k) / len(s.k)
    kjj = s.k[nc:, nc:] + eps * np.eye(extra)
    schur = s.k[:nc, :nc] - s.k[:nc, nc:] @ np.linalg.solve(kjj, s.k[nc:, :nc])
    rc = rhs[:nc] - s.k[:nc, nc:] @ np.linalg.solve(kjj, rhs[nc:])
    direct = _reference_direct(s.k, rhs, s.m, 3, extra)
    for warm in (np.zeros(0), direct + rng.normal(scale=0.01, size=len(direct))):
        lam, du, _ = ik.impulses(s.body, s.jac, s.wjt, s.k, target, u, s.m, mu, warm, 200, 50, 1e-10)
        if len(warm):   # carried on from last step's impulses: every row, in velocity form
            want = _reference_pgs(s.k, rhs, ik.clip(warm, s.m, mu), s.m, mu, 50, 1e-10, ik.OMEGA)
            np.testing.assert_allclose(lam, want, rtol=1e-7, atol=1e-7)
            continue
        want_c = _reference_pgs(schur, rc, ik.clip(direct, s.m, mu)[:nc], s.m, mu, 20000, 1e-13, ik.SCHUR_OMEGA)
        want = np.r_[want_c, np.linalg.solve(kjj, rhs[nc:] - s.k[nc:, :nc] @ want_c)]
        np.testing.assert_allclose(lam, want, rtol=1e-7, atol=1e-7)
        np.testing.assert_allclose(du.reshape(-1), wjt @ lam, atol=1e-9)
        np.testing.assert_allclose((s.k @ lam)[nc:], rhs[nc:], atol=1e-7)   # joints held, to the regularisation


def test_push_moves_the_normal_rows_and_holds_the_joints():
    s, jac, _, _ = island(1)
    bias = np.linspace(0.01, 0.06, s.m)
    pu = ik.push(s.body, s.wjt, s.k, bias, s.m, s.bodies)
    speed = jac @ pu.reshape(-1)
    np.testing.assert_allclose(speed[3 * s.m:], 0.0, atol=1e-7)
    rows = np.r_[0:3 * s.m:3, 3 * s.m:len(s.k)]
    extra = len(s.k) - 3 * s.m
    pushing = np.flatnonzero(ik.direct(s.k[np.ix_(rows, rows)], np.r_[bias, np.zeros(extra)], s.m, 1, extra)[:s.m] > 0)
    assert len(pushing) >= 1
    np.testing.assert_allclose(speed[0:3 * s.m:3][pushing], bias[pushing], rtol=1e-6, atol=1e-7)
    assert np.all(speed[0:3 * s.m:3] >= bias - 1e-7)   # a dropped contact separates on its own


def test_a_singular_or_non_finite_system_is_answered_not_raised():
    """A pivot rounding left at zero is solved with a raised diagonal (near the least-norm
    answer), in the active set's rounds too; a non-finite system gets no impulses."""
    twice = np.ones((2, 2))   # one row twice: singular, the pivot rounds to 0
    np.testing.assert_allclose(solve_spd(twice, np.array([2.0, 2.0])), [1.0, 1.0], rtol=1e-5)
    bad = np.eye(3)
    bad[1, 1] = np.nan
    assert solve_spd(bad, np.array([4.0, 1.0, 1.0])).tolist() == [0.0, 0.0, 0.0]
    from engine.physics.island_active import active_set

    same = np.ones((3, 3))   # three contacts' normals on one row: the active set's own factor fails too
    np.testing.assert_allclose(active_set(same, np.full(3, 3.0), 3, 1, 0, 0.0), [1.0, 1.0, 1.0], rtol=1e-5)


def test_the_envelope_factor_is_numpys_on_a_banded_tree():
    """Cholesky and the triangular solves that skip the envelope's zeros (a ragdoll's
    joints in chain order leave most of K_jj zero) against numpy's dense factor and
    solve; the right-hand side's leading zeros skipped too."""
    from engine.physics.island_direct import backward, cholesky, envelope, forward

    rng = np.random.default_rng(3)
    n = 12
    a = np.zeros((n, n))
    for i in range(n):          # a chain of 3-row blocks, each coupled to the block before it
        for j in range(max(0, i - 4), i + 1):
            a[i, j] = a[j, i] = rng.normal()
    a = a @ a.T + n * np.eye(n)
    a[np.abs(a) < 1e-12] = 0.0
    low, ok = cholesky(a)
    assert ok
    np.testing.assert_allclose(low, np.linalg.cholesky(a), atol=1e-12)
    first = envelope(a)
    assert first[-1] > 0   # the envelope does skip columns
    b = np.r_[np.zeros(5), rng.normal(size=n - 5)]
    np.testing.assert_allclose(backward(low, forward(low, first, b)), np.linalg.solve(a, b), rtol=1e-10)


def test_drift_and_bounded_follow_their_formulas():
    """contact_tuning.drift (h / 2 of the velocity change, capped at |g| h, fixed bodies
    left) and bounded (no body's push faster than PUSH_SPEED), compiled, against the
    formulas written out in numpy."""
    from engine.physics.contact_tuning import PUSH_SPEED, bounded, drift

    rng = np.random.default_rng(4)
    x = rng.normal(size=(6, 3))
    dv = rng.normal(scale=0.05, size=(6, 3))
    dv[2] = 0.0
    inv_mass = np.array([1.0, 1.0, 1.0, 0.0, 2.0, 0.5])
    g, h = np.array([0.0, -9.81, 0.0]), 1 / 240
    cap = 9.81 * h
    size = np.linalg.norm(dv, axis=1)
    want = x + 0.5 * h * dv * np.minimum(1.0, cap / np.maximum(size, 1e-300))[:, None] * (inv_mass > 0)[:, None]
    got = x.copy()
    moved = drift(got, inv_mass, dv, g, h)
    np.testing.assert_allclose(got, want, atol=1e-15)
    assert moved.tolist() == [0, 1, 4, 5]
    pv = rng.normal(scale=2.0, size=(5, 3))
    out = bounded(pv)
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), np.minimum(np.linalg.norm(pv, axis=1), PUSH_SPEED))
    np.testing.assert_allclose(np.cross(out, pv), 0.0, atol=1e-12)


def test_a_ragdolls_island_in_one_call_is_its_stages_composed():
    """coupled_kernel.island (gather the island's bodies from the scene's arrays, the
    joints that reach them, rows, solve, drift, push-out, write back) against the same
    stages composed from numpy and the separate kernels: an island of five of six
    bodies (one left out), four contacts, one near limit, two joints on it and one not."""
    from engine.physics import coupled_kernel as cc
    from engine.physics.contact_tuning import PUSH_SPEED, bounded, push_speed
    from engine.physics.integrators import rotate_by
    from engine.physics.motor_step import NO_ROWS
    from engine.physics.restitution import thresholds

    rng = np.random.default_rng(7)
    b = random_bodies(6, rng)
    b.v[:], b.w[:] = rng.normal(scale=0.3, size=(6, 3)), rng.normal(scale=0.5, size=(6, 3))
    ids = np.array([0, 1, 2, 4, 5])
    where = np.full(7, -1)
    where[ids] = np.arange(5)
    ca, cb = np.array([0, 1, 4, 5]), np.array([-1, 0, 2, -1])
    normal = rng.normal(size=(4, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    point = b.x[ca] + rng.normal(scale=0.2, size=(4, 3))
    la, lb, laxis = np.array([4]), np.array([-1]), np.array([[0.0, 0.6, 0.8]])
    depth = np.array([0.003, -0.001, 0.0004, 0.002, 0.01])   # the limit's minus its gap last
    spec = cons.joint_rows("ball", 1, 0, [0.0, 0.1, 0.0], [0.3, 0.0, -0.1])
    spec += cons.joint_rows("ball", 3, -1, [0.0, 0.2, 0.0], [0.0, 1.0, 0.0])
    spec += cons.joint_rows("hinge", 2, 1, [0.0, 0.1, 0.1], [0.1, 0.0, 0.0], [1, 0, 0], [0, 1, 0])
    j = cons.from_rows(spec, b.x, b.q)
    on = np.array([True, False, True, True])   # the hinge is a ball and an align joint
    mu_c, h, cap = np.full(4, 0.6), 1 / 240, 9.81 / 240
    fast, bias = thresholds(depth, h), np.r_[push_speed(depth[:4], h), push_speed(depth[4:], h, np.inf)]

    # the stages one by one, on the island's own bodies
    inv_m, inv_i = pad_zero(b.inv_mass[ids]), pad_zero(b.inv_inertia_world()[ids])
    ia, ib = where[np.r_[ca, la]], where[np.r_[cb, lb]]
    ib[ib < 0] = 5
    lin, ang_a, ang_b, resp_a, resp_b, _ = prepare(ia[:4], ib[:4], point, normal, pad_zero(b.x[ids]), inv_m, inv_i)
    pad3 = np.zeros((1, 3, 3))
    lin, ang_a, ang_b, resp_a, resp_b = (np.concatenate([p, pad3]) for p in (lin, ang_a, ang_b, resp_a, resp_b))
    ang_a[4, 0] = ang_b[4, 0] = laxis[0]
    resp_a[4, 0], resp_b[4, 0] = inv_i[ia[4]] @ laxis[0], inv_i[ib[4]] @ laxis[0]
    mine = np.repeat(on, j.rows)
    jrows = (cons.blocks(j, b.x, b.q)[mine], where[cons.row_bodies(j)[mine]])
    s = island_rows(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m, inv_i, 5, jrows)
    u = pad_zero(np.concatenate([b.v[ids], b.w[ids]], axis=1))
    target = np.zeros(len(s.body))
    target[0:15:3] = np.where(depth < 0, depth / h, 0.0)
    _, du, _ = ik.impulses(s.body, s.jac, s.wjt, s.k, target, u, 5, np.r_[mu_c, 0.0], np.zeros(0), cc.ITERATIONS,
                        cc.WARM_ITERATIONS, cc.TOLERANCE)
    after = u + du
    want_x = b.x[ids].copy()
    dv = after[:5, :3] - u[:5, :3]
    size = np.linalg.norm(dv, axis=1)
    want_x += 0.5 * h * dv * np.minimum(1.0, cap / np.maximum(size, 1e-300))[:, None]
    pu = ik.push(s.body, s.wjt, s.k, bias, 5, 6)[:5]
    want_x += h * bounded(pu[:, :3])
    want_q = rotate_by(b.q[ids], h * pu[:, 3:])

    x, q, v, w = b.x.copy(), b.q.copy(), b.v.copy(), b.w.copy()
    lam, moved, touched, key, took, _ = cc.island(
        ids, where, ca, cb, point, normal, la, lb, laxis, depth, fast, bias, mu_c, np.zeros(6), cons.arrays(j), on,
        int(j.rows.sum()), x, q, v, w, b.inv_mass.copy(), b.inertia.copy(), h, cap, PUSH_SPEED,
        np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0), 0.02, 0.05, 0.5, cc.ITERATIONS,
        cc.WARM_ITERATIONS, cc.TOLERANCE, NO_ROWS)
    np.testing.assert_allclose(v[ids], after[:5, :3], atol=1e-12)
    np.testing.assert_allclose(w[ids], after[:5, 3:], atol=1e-12)
    np.testing.assert_allclose(x[ids], want_x, atol=1e-12)
    np.testing.assert_allclose(q[ids], want_q, atol=1e-12)
    for k in (3,):   # the body outside the island is left alone
        assert np.array_equal(x[k], b.x[k]) and np.array_equal(v[k], b.v[k]) and np.array_equal(q[k], b.q[k])
    assert touched.tolist() == [True, True, True, True, True] and moved.all()
    assert key.tolist() == [0, 1, 4, 5, -1, 0, 2, -1, 4, -1, 0, 1, 2, 6, 7, 8, 9, 10]   # bodies, then joint rows
    assert len(took) == 0   # no motors
