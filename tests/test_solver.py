"""The one solver's compiled solve (engine.physics.solver.bounded, solver_kernels.
direct_then_pgs): with no bound met it is the direct answer of K lambda = rhs (against
numpy's solve); with box bounds met it satisfies the bounded problem's optimality
conditions (each row inside [lo, hi]; K lambda - rhs zero where a row is inside, of
the sign that pushes against its bound where it sits on one), the motors' case."""

from __future__ import annotations

import numpy as np
import pytest

from engine.physics.solver import bounded


def _system(seed: int, n: int = 12):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n))
    return a @ a.T + 0.5 * np.eye(n), rng.normal(size=n)


@pytest.mark.parametrize("seed", range(4))
def test_inside_its_bounds_it_is_the_direct_answer(seed):
    k, rhs = _system(seed)
    n = len(rhs)
    lam = bounded(k, rhs, np.full(n, -np.inf), np.full(n, np.inf), np.full(n, -1), np.zeros(n))
    assert np.abs(lam - np.linalg.solve(k, rhs)).max() < 1e-9 * np.abs(lam).max()


@pytest.mark.parametrize("seed", range(4))
def test_with_box_bounds_met_it_is_the_bounded_optimum(seed):
    k, rhs = _system(seed)
    n = len(rhs)
    free = np.linalg.solve(k, rhs)
    hi = 0.4 * np.abs(free).max() * np.ones(n)   # tight enough that several rows meet a bound
    lam = bounded(k, rhs, -hi, hi, np.full(n, -1), np.zeros(n), iterations=5000, tol=1e-14)
    g = k @ lam - rhs
    at_hi, at_lo = lam >= hi - 1e-12, lam <= -hi + 1e-12
    assert np.all(np.abs(lam) <= hi + 1e-12)
    assert at_hi.any() or at_lo.any()
    inside = ~(at_hi | at_lo)
    assert np.abs(g[inside]).max(initial=0.0) < 1e-8
    assert np.all(g[at_hi] <= 1e-8) and np.all(g[at_lo] >= -1e-8)
