"""The one Gauss-Seidel row update (engine.physics.row_sweep) as the iterative islands
run it (engine.physics.pgs: rows in the sides layout, island by island, warm start,
split-impulse push-out) against independent dense answers built with numpy from the
builder's rows: the same passes as the dense bounded Gauss-Seidel (solver_kernels.
box_pgs) on K = J W J^T, the push-out as that on the normal rows alone, the warm start
as W J^T lambda, and two islands solved apart (one converged, one stopped by its
budget)."""

from __future__ import annotations

import numpy as np

from engine.physics import pgs
from engine.physics.bodies import pad_zero
from engine.physics.solver_kernels import box_pgs
from tests.helpers import random_bodies


def pile(seed: int = 0):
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
    rows = pgs.rows(ia, ib, point, normal, pad_zero(x), inv_m, inv_i)
    return rows, jac, wjt.T, rng


def _bounds(m, mu):
    """box_pgs's bounds for m contacts in threes: normal >= 0, both tangents bound to it."""
    lo, hi = np.full(3 * m, -np.inf), np.full(3 * m, np.inf)
    lo[0::3] = 0.0
    bound = np.full(3 * m, -1, dtype=np.int64)
    mus = np.zeros(3 * m)
    for c in range(m):
        bound[3 * c + 1:3 * c + 3] = 3 * c
        mus[3 * c + 1:3 * c + 3] = mu[c]
    return lo, hi, bound, mus


def test_the_iterative_solve_is_the_dense_gauss_seidel_pass_for_pass():
    (body, jac, wjt, eff), j, w, rng = pile()
    k = j @ w
    np.testing.assert_allclose(eff, 1.0 / np.diag(k), rtol=1e-12)
    u0 = rng.normal(size=(7, 6))
    u0[-1] = 0.0
    target = np.zeros(24)
    target[0::3] = rng.uniform(-0.5, 0.5, size=8)
    mu = np.full(8, 0.5)
    order, starts = np.arange(8, dtype=np.int64), np.array([0, 8], dtype=np.int64)
    for passes in (8, 13, 100):   # 8: the fewest passes an island gets (pgs._cap)
        u, lam = u0.copy(), np.zeros(24)
        used, done = pgs.solve(body, jac, wjt, eff, order, starts, lam, target, mu, u, 0.0, 8 * passes, passes)
        want = np.zeros(24)
        box_pgs(k, target - j @ u0.reshape(-1), want, *_bounds(8, mu), used, 0.0)
        assert used == passes or done[0]   # all its passes, or converged to 1e-12 before
        np.testing.assert_allclose(lam, want, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(u.reshape(-1), u0.reshape(-1) + w @ lam, atol=1e-9)   # velocities moved with it
    assert np.all(lam[0::3] >= 0.0) and np.any(lam[0::3] == 0.0)   # some contacts separate
    assert np.all(np.hypot(lam[1::3], lam[2::3]) <= 0.5 * lam[0::3] + 1e-12)


def test_islands_are_solved_apart_each_to_its_own_tolerance_or_budget():
    (body, jac, wjt, eff), j, w, rng = pile(1)
    u0 = rng.normal(size=(7, 6))
    u0[-1] = 0.0
    target = np.zeros(24)
    mu = np.full(8, 0.4)
    order = np.array([0, 1, 2, 3, 4, 5, 6, 7], dtype=np.int64)
    starts = np.array([0, 4, 8], dtype=np.int64)   # contacts 0-3 (bodies 0-3), 4-7 (bodies 2-5)
    lam, u = np.zeros(24), u0.copy()
    used, done = pgs.solve(body, jac, wjt, eff, order, starts, lam, target, mu, u, 1e-9, 4 * 500, 500)
    assert done.all() and used < 1000
    lam2, u2 = np.zeros(24), u0.copy()
    _, done2 = pgs.solve(body, jac, wjt, eff, order, starts, lam2, target, mu, u2, 1e-9, 4 * 2, 500)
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
    box_pgs(jj @ ww, -jj @ u0.reshape(-1), out, *_bounds(m, mu[:m]), passes, 0.0)
    return out


def test_the_push_out_is_gauss_seidel_on_the_normal_rows_alone():
    (body, jac, wjt, eff), j, w, rng = pile(2)
    bias = rng.uniform(0.0, 0.05, size=8)
    order, starts = np.arange(8, dtype=np.int64), np.array([0, 8], dtype=np.int64)
    pu = pgs.relax(body, jac, wjt, eff, order, starts, bias, 7, 0.0, 8 * 40, 40)
    jn, wn = j[0::3], w[:, 0::3]
    want = np.zeros(8)
    box_pgs(jn @ wn, bias, want, np.zeros(8), np.full(8, np.inf), np.full(8, -1, dtype=np.int64), np.zeros(8),
            40, 0.0)
    np.testing.assert_allclose(pu.reshape(-1), wn @ want, atol=1e-9)
    assert np.all(jn @ pu.reshape(-1) >= bias - 1e-6)   # every normal row pushed apart by its bias at least


def test_warm_start_applies_w_jt_lambda():
    (body, jac, wjt, eff), j, w, rng = pile(3)
    lam = rng.normal(size=24)
    u = rng.normal(size=(7, 6))
    want = u.reshape(-1) + w @ lam
    pgs.warm_start(body, wjt, lam, u)
    np.testing.assert_allclose(u.reshape(-1)[:-6], want[:-6], atol=1e-12)
