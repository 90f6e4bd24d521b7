"""Newton's method on the contacts' passes' fixed point (engine.physics.island_newton)
against numpy: its LU solve against numpy's, and on random Schur-complement-like systems
(contacts in threes with friction discs, limits' lone rows) its answer from 20 passes on
is the fixed point that plain projected Gauss-Seidel reaches after thousands of passes,
with contacts sliding on their discs' edges among them."""

from __future__ import annotations

import numpy as np
import pytest

from engine.physics.island_newton import lu_factor, lu_solve, newton
from engine.physics.row_sweep import contact_bounds, dense_sweep


def test_lu_solve_is_numpys():
    rng = np.random.default_rng(1)
    for n in (1, 5, 11, 36):
        a = rng.normal(size=(n, n)) + 0.5 * np.eye(n)
        b = rng.normal(size=n)
        f, perm, y = a.copy(), np.empty(n, dtype=np.int64), np.empty(n)
        assert lu_factor(f, n, perm)
        lu_solve(f, n, perm, b, y)
        np.testing.assert_allclose(y, np.linalg.solve(a, b), rtol=1e-9, atol=1e-9)
    assert not lu_factor(np.zeros((3, 3)), 3, np.empty(3, dtype=np.int64))


def system(seed, cols=16, floor=0.01, contacts=6, limits=4):
    """S = A A^T + floor I, A with fewer columns than S has rows (a jointed island's
    contacts and limits are coupled and nearly redundant: S far from diagonal), rhs, and
    the rows' bounds in the passes' compact form (friction mu 0.6, a limit's row alone)."""
    rng = np.random.default_rng(seed)
    m = contacts + limits
    keep = [r for c in range(m) for r in ((3 * c, 3 * c + 1, 3 * c + 2) if c < contacts else (3 * c,))]
    a = rng.normal(size=(len(keep), cols))
    s = a @ a.T + floor * np.eye(len(keep))
    rhs = rng.normal(size=len(keep)) + 0.5
    lo, hi, bound, mu = contact_bounds(3 * m, m, np.r_[np.full(contacts, 0.6), np.zeros(limits)])
    at = {r: p for p, r in enumerate(keep)}
    c_bound = np.array([at[bound[r]] if bound[r] >= 0 else -1 for r in keep], dtype=np.int64)
    return s, rhs, lo[keep].copy(), hi[keep].copy(), c_bound, mu[keep].copy(), contacts


def natural_map(s, rhs, x, lo, hi, bound, mu):
    """x - P(x + D^-1 (rhs - S x)) written out: normals and limits in [lo, hi], each
    contact's two tangents scaled into the disc of mu times its normal."""
    z = x + (rhs - s @ x) / np.diag(s)
    p = np.clip(z, lo, hi)
    for i in range(0, len(x) - 1):
        if bound[i] >= 0 and bound[i + 1] == bound[i]:
            size, most = np.hypot(z[i], z[i + 1]), mu[i] * max(x[bound[i]], 0.0)
            p[i:i + 2] = z[i:i + 2] * (most / size if size > most else 1.0)
    return x - p


@pytest.mark.parametrize("seed", range(5))
def test_newton_reaches_the_passes_fixed_point(seed):
    s, rhs, lo, hi, bound, mu, contacts = system(seed)
    inv_d = 1.0 / np.diag(s)
    x = np.zeros(len(rhs))
    r = rhs - s @ x
    for _ in range(20):
        dense_sweep(s, r, x, inv_d, lo, hi, bound, mu, 1.3)
    assert np.abs(natural_map(s, rhs, x, lo, hi, bound, mu)).max() > 1e-8   # 20 passes are not there yet
    assert newton(s, r, x, inv_d, lo, hi, bound, mu, 1e-12, 12, 4)
    np.testing.assert_allclose(r, rhs - s @ x, atol=1e-10)   # its residual kept with it
    assert np.abs(natural_map(s, rhs, x, lo, hi, bound, mu)).max() < 1e-12
    np.testing.assert_allclose(x, passes(s, rhs, lo, hi, bound, mu), rtol=1e-8, atol=1e-8)
    normal = x[0:3 * contacts:3]
    tangent = np.hypot(x[1:3 * contacts:3], x[2:3 * contacts:3])
    assert np.all(tangent <= 0.6 * normal + 1e-9)
    assert ((normal > 0) & (tangent > 0.6 * normal * (1 - 1e-9))).sum() >= 3   # sliding on the disc's edge


def passes(s, rhs, lo, hi, bound, mu, x=None):
    """Plain projected Gauss-Seidel from x (zero) until no impulse moves by 1e-14."""
    x = np.zeros(len(rhs)) if x is None else x.copy()
    res = rhs - s @ x
    for _ in range(50000):
        if dense_sweep(s, res, x, 1.0 / np.diag(s), lo, hi, bound, mu, 1.0) < 1e-14:
            return x
    raise AssertionError("the passes did not converge")


def test_where_newton_does_not_get_there_it_leaves_its_best_point():
    """A system nearer redundant (A with 8 columns for 22 rows): 12 steps and 4 factors
    do not reach F's zero from 20 passes; x and its residual are left at the lowest
    sum F^2 found, no worse than where it started, for the passes to carry on from."""
    s, rhs, lo, hi, bound, mu, _ = system(2, cols=8, floor=0.02)
    inv_d = 1.0 / np.diag(s)
    x = np.zeros(len(rhs))
    r = rhs.copy()
    for _ in range(20):
        dense_sweep(s, r, x, inv_d, lo, hi, bound, mu, 1.3)
    start = np.sum(natural_map(s, rhs, x, lo, hi, bound, mu) ** 2)
    assert not newton(s, r, x, inv_d, lo, hi, bound, mu, 1e-12, 12, 4)
    np.testing.assert_allclose(r, rhs - s @ x, atol=1e-10)
    assert np.sum(natural_map(s, rhs, x, lo, hi, bound, mu) ** 2) <= start
    np.testing.assert_allclose(passes(s, rhs, lo, hi, bound, mu, x), passes(s, rhs, lo, hi, bound, mu), atol=1e-8)
