"""The exact islands' compiled kernels (engine.physics.island_kernel) against
independent answers on random islands: K from the rows' sides against the dense
J W J^T, the active-set direct solve against numpy's dense solve on the same active
rows (and its complementarity), the velocity-form Gauss-Seidel against the dense
bounded Gauss-Seidel (solver_kernels.box_pgs) pass for pass, the push-out holding the
joints' rows at 0, and a singular or non-finite system answered, not raised."""

from __future__ import annotations

import numpy as np
import pytest

from engine.physics import constraints as cons
from engine.physics import island_kernel as ik
from engine.physics.bodies import Bodies, pad_zero
from engine.physics.island_direct import REGULARISE, solve_spd
from engine.physics.island_system import system
from engine.physics.pgs import prepare


def island(seed: int = 0, joints: bool = True):
    """Five bodies, six contacts between them and the world, and (`joints`) a ball and a
    hinge joining three of them: an IslandSystem and its dense J and W J^T."""
    rng = np.random.default_rng(seed)
    n = 5
    x = rng.normal(size=(n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    b = Bodies([str(i) for i in range(n)], x, q, np.zeros((n, 3)), np.zeros((n, 3)),
               rng.uniform(0.5, 2.0, size=n), rng.uniform(0.05, 0.2, size=(n, 3)))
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
    s = system(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m, inv_i, n, rows)
    jac = np.zeros((len(s.body), 6 * (n + 1)))
    wjt = np.zeros((6 * (n + 1), len(s.body)))
    for r in range(len(s.body)):
        for side in range(2):
            g = s.body[r, side]
            jac[r, 6 * g:6 * g + 6] += s.jac[r, side]
            wjt[6 * g:6 * g + 6, r] += s.wjt[r, side]
    return s, jac, wjt, rng


def test_k_from_the_sides_is_the_dense_delassus_matrix():
    s, jac, wjt, _ = island()
    assert len(s.body) == 3 * 6 + 3 + 5   # six contacts in threes, a ball's 3 rows and a hinge's 5
    np.testing.assert_allclose(s.k, jac @ wjt, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.k, s.k.T, rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_direct_solve_is_numpys_on_its_active_rows_and_complementary(seed):
    s, jac, wjt, rng = island(seed)
    rhs = rng.normal(size=len(s.body))
    lam = ik.direct(s.k, rhs, s.m, 3, len(s.body) - 3 * s.m)
    normal = lam[0:3 * s.m:3]
    active = np.repeat(normal != 0.0, 3)
    rows = np.flatnonzero(np.concatenate([active, np.ones(len(s.body) - 3 * s.m, dtype=bool)]))
    eps = REGULARISE * np.trace(s.k) / len(s.k)
    want = np.linalg.solve(s.k[np.ix_(rows, rows)] + eps * np.eye(len(rows)), rhs[rows])
    np.testing.assert_allclose(lam[rows], want, rtol=1e-9, atol=1e-9)
    assert np.all(normal >= 0.0) and np.all(lam[~np.concatenate([active, np.ones(len(s.body) - 3 * s.m, bool)])] == 0)


def test_velocity_form_gauss_seidel_is_the_dense_one():
    from engine.physics.solver import threes
    from engine.physics.solver_kernels import box_pgs

    s, _, _, rng = island(3)
    rhs = rng.normal(size=len(s.body))
    mu = np.full(s.m, 0.4)
    extra = len(s.body) - 3 * s.m
    for passes in (1, 7, 40):
        mine = ik.clip(np.zeros(len(rhs)), s.m, mu)
        ik.gauss_seidel(s.body, s.jac, s.wjt, s.k, rhs, mine, s.m, mu, passes, 0.0, s.bodies)
        dense = np.zeros(len(rhs))
        lo, hi, bound, mus = threes(s.m, extra, mu)
        box_pgs(s.k, rhs, dense, lo, hi, bound, mus, passes, 0.0)
        np.testing.assert_allclose(mine, dense, rtol=1e-9, atol=1e-9)
    tangent = np.hypot(mine[1:3 * s.m:3], mine[2:3 * s.m:3])
    assert np.all(tangent <= 0.4 * mine[0:3 * s.m:3] + 1e-12) and np.all(mine[0:3 * s.m:3] >= 0)


def test_push_moves_the_normal_rows_and_holds_the_joints():
    s, jac, _, _ = island(1)
    bias = np.linspace(0.01, 0.06, s.m)
    pu = s.push(bias)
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
    answer); a non-finite system gets no impulses."""
    twice = np.ones((2, 2))   # one row twice: singular, the pivot rounds to 0
    np.testing.assert_allclose(solve_spd(twice, np.array([2.0, 2.0])), [1.0, 1.0], rtol=1e-5)
    bad = np.eye(3)
    bad[1, 1] = np.nan
    assert solve_spd(bad, np.array([4.0, 1.0, 1.0])).tolist() == [0.0, 0.0, 0.0]
