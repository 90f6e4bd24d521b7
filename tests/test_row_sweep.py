"""The one Gauss-Seidel row update (engine.physics.row_sweep) as the iterative islands
run it (engine.physics.pgs: rows in the sides layout, island by island, warm start,
split-impulse push-out) against independent dense answers built with numpy from the
builder's rows: the same passes as plain numpy's projected Gauss-Seidel on
K = J W J^T, the push-out as that on the normal rows alone, the warm start as
W J^T lambda, two islands solved apart (one converged, one stopped by its budget);
and the one projection rule (row_sweep.project, solver.clip's) against numpy's."""

from __future__ import annotations

import numpy as np

from engine.physics import pgs
from engine.physics import rows as rw
from engine.physics.bodies import pad_zero
from engine.physics.solver import clip
from tests.helpers import dense_gauss_seidel, random_bodies


def pile(seed: int = 0, mu: float = 0.5):
    """Six bodies and eight contacts between them and the world (body 6): the builder's
    rows and their dense J (3 M, 42) and W J^T (42, 3 M), by hand (side b with a minus)."""
    rng = np.random.default_rng(seed)
    n = 6
    b = random_bodies(n, rng)
    x = b.x
    ia = np.array([0, 1, 2, 1, 3, 4, 5, 4])
    ib = np.array([n, 0, 1, n, 2, n, 4, 3])
    normal = rng.normal(size=(8, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    point = x[ia] + rng.normal(scale=0.2, size=(8, 3))
    inv_m, inv_i = pad_zero(b.inv_mass), pad_zero(b.inv_inertia_world())
    built = pgs.prepare(ia, ib, point, normal, pad_zero(x), inv_m, inv_i)
    lin, ang_a, ang_b, resp_a, resp_b, _ = built
    cols = 6 * (n + 1)
    jac, wjt = np.zeros((24, cols)), np.zeros((24, cols))
    for c in range(8):
        for k in range(3):
            a, o = 6 * ia[c], 6 * ib[c]
            jac[3 * c + k, a:a + 3], jac[3 * c + k, a + 3:a + 6] = lin[c, k], ang_a[c, k]
            jac[3 * c + k, o:o + 3], jac[3 * c + k, o + 3:o + 6] = -lin[c, k], -ang_b[c, k]
            wjt[3 * c + k, a:a + 3], wjt[3 * c + k, a + 3:a + 6] = inv_m[ia[c]] * lin[c, k], resp_a[c, k]
            wjt[3 * c + k, o:o + 3], wjt[3 * c + k, o + 3:o + 6] = -inv_m[ib[c]] * lin[c, k], -resp_b[c, k]
    rows = pgs.rows(ia, ib, point, normal, pad_zero(x), inv_m, inv_i, np.full(8, mu))
    return rows, jac, wjt.T, rng


def test_the_iterative_solve_is_the_dense_gauss_seidel_pass_for_pass():
    (rows, eff), j, w, rng = pile()
    k = j @ w
    assert (rows.kind[0::3] == rw.NORMAL).all() and (rows.kind[1::3] == rw.FRICTION).all()
    assert np.array_equal(rows.bound[1::3], np.arange(0, 24, 3)) and (rows.lo[0::3] == 0.0).all()
    np.testing.assert_allclose(eff, 1.0 / np.diag(k), rtol=1e-12)
    u0 = rng.normal(size=(7, 6))
    u0[-1] = 0.0
    target = np.zeros(24)
    target[0::3] = rng.uniform(-0.5, 0.5, size=8)
    mu = np.full(8, 0.5)
    order, starts = np.arange(8, dtype=np.int64), np.array([0, 8], dtype=np.int64)
    rows.target[:] = target
    for passes in (8, 13, 100):   # 8: the fewest passes an island gets (pgs._cap)
        u, lam = u0.copy(), rows.lam
        lam[:] = 0.0
        used, done = pgs.solve(rows, eff, order, starts, u, 0.0, 8 * passes, passes)
        want = np.zeros(24)
        dense_gauss_seidel(k, target - j @ u0.reshape(-1), want, 8, mu, used)
        assert used == passes or done[0]   # all its passes, or converged to 1e-12 before
        np.testing.assert_allclose(lam, want, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(u.reshape(-1), u0.reshape(-1) + w @ lam, atol=1e-9)   # velocities moved with it
    assert np.all(lam[0::3] >= 0.0) and np.any(lam[0::3] == 0.0)   # some contacts separate
    assert np.all(np.hypot(lam[1::3], lam[2::3]) <= 0.5 * lam[0::3] + 1e-12)


def test_islands_are_solved_apart_each_to_its_own_tolerance_or_budget():
    (rows, eff), j, w, rng = pile(1, 0.4)
    u0 = rng.normal(size=(7, 6))
    u0[-1] = 0.0
    mu = np.full(8, 0.4)
    order = np.array([0, 1, 2, 3, 4, 5, 6, 7], dtype=np.int64)
    starts = np.array([0, 4, 8], dtype=np.int64)   # contacts 0-3 (bodies 0-3), 4-7 (bodies 2-5)
    u = u0.copy()
    used, done = pgs.solve(rows, eff, order, starts, u, 1e-9, 4 * 500, 500)
    assert done.all() and used < 1000
    lam = rows.lam.copy()
    rows.lam[:] = 0.0
    _, done2 = pgs.solve(rows, eff, order, starts, u0.copy(), 1e-9, 4 * 2, 500)
    lam2 = rows.lam
    assert not done2[1]   # a budget of two passes each (the cap's floor is 8): the second stopped early
    want = _alone(j, w, u0, mu, 4, 500)   # the first island alone, converged (it touches the second's bodies
    np.testing.assert_allclose(lam[:12], want, atol=1e-7)   # but is solved first)
    if done2[0]:
        np.testing.assert_allclose(lam2[:12], want, atol=1e-7)
    else:
        np.testing.assert_allclose(lam2[:12], _alone(j, w, u0, mu, 4, 8), atol=1e-9)


def _alone(j, w, u0, mu, m, passes):
    """Dense Gauss-Seidel on the first m contacts only (the rest left out)."""
    jj, ww = j[:3 * m], w[:, :3 * m]
    out = np.zeros(3 * m)
    dense_gauss_seidel(jj @ ww, -jj @ u0.reshape(-1), out, m, mu, passes)
    return out


def test_the_push_out_is_gauss_seidel_on_the_normal_rows_alone():
    (rows, eff), j, w, rng = pile(2)
    bias = rng.uniform(0.0, 0.05, size=8)
    order, starts = np.arange(8, dtype=np.int64), np.array([0, 8], dtype=np.int64)
    pu = pgs.relax(rows, eff, order, starts, bias, 7, 0.0, 8 * 40, 40)
    jn, wn = j[0::3], w[:, 0::3]
    want = np.zeros(8)
    kn = jn @ wn
    for _ in range(40):   # Gauss-Seidel on the normal rows, pushing only
        for c in range(8):
            want[c] = max(want[c] + (bias[c] - kn[c] @ want) / kn[c, c], 0.0)
    np.testing.assert_allclose(pu.reshape(-1), wn @ want, atol=1e-9)
    assert np.all(jn @ pu.reshape(-1) >= bias - 1e-6)   # every normal row pushed apart by its bias at least


def test_warm_start_applies_w_jt_lambda():
    (rows, eff), j, w, rng = pile(3)
    rows.lam[:] = rng.normal(size=24)
    u = rng.normal(size=(7, 6))
    want = u.reshape(-1) + w @ rows.lam
    pgs.warm_start(rows, u)
    np.testing.assert_allclose(u.reshape(-1)[:-6], want[:-6], atol=1e-12)


def test_the_projection_is_the_box_and_the_disc():
    rng = np.random.default_rng(4)
    lam = rng.normal(size=9)
    lo, hi = np.full(9, -np.inf), np.full(9, np.inf)
    lo[[0, 3]], hi[6], lo[7] = 0.0, 0.2, -0.3
    bound = np.array([-1, 0, 0, -1, 3, -1, -1, -1, 7])   # two contacts' pairs; row 8 alone bound to row 7
    mu = np.array([0, 0.5, 0.5, 0, 0.3, 0, 0, 0, 0.7])
    lam[0], lam[3], lam[7] = 1.0, 2.0, 0.4
    got = clip(lam, lo, hi, bound, mu)
    want = np.clip(lam, lo, hi)
    for rows, normal in (([1, 2], 0), ([4], 3), ([8], 7)):
        size, lim = np.linalg.norm(lam[rows]), mu[rows[0]] * want[normal]
        want[rows] = lam[rows] * min(1.0, lim / size)
    np.testing.assert_allclose(got, want, rtol=1e-14)
