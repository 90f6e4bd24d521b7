"""The solver's compiled loops (numba, cached; imported only where they run): a dense
bounded system solved directly, then by projected Gauss-Seidel where the direct answer
leaves a bound (engine.physics.solver), each row kept in its bounds by the sparse
sweeps' own projection (engine.physics.row_sweep)."""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.island_direct import solve_spd
from engine.physics.row_sweep import bounded, disc, project


@njit(cache=True)
def direct_then_pgs(k, rhs, lo, hi, bound, mu, regularise, iterations, tol):
    """lambda with K lambda = rhs under the rows' bounds: the direct answer of (K + eps I)
    lambda = rhs (eps `regularise` of the mean diagonal: rows the joints block entirely
    stay solvable; Cholesky, engine.physics.island_direct.solve_spd) where it is inside
    them, else `box_pgs` from it clipped."""
    n = len(rhs)
    if n == 0:
        return np.zeros(0)
    trace = 0.0
    for i in range(n):
        trace += k[i, i]
    a = k.copy()
    eps = regularise * max(trace / n, 1e-30)
    for i in range(n):
        a[i, i] += eps
    lam = solve_spd(a, rhs)
    inside = project(lam, lo, hi, bound, mu)
    worst = 0.0
    for i in range(n):
        worst = max(worst, abs(inside[i] - lam[i]))
    if worst <= 1e-12:
        return lam
    box_pgs(k, rhs, inside, lo, hi, bound, mu, iterations, tol)
    return inside


@njit(cache=True)
def box_pgs(k, rhs, lam, lo, hi, bound, mu, iterations, tol):
    """Projected Gauss-Seidel on a dense K lambda = rhs: each row's impulse kept in
    [lo, hi], or, where bound[i] >= 0 (friction), within mu times row bound[i]'s impulse:
    two neighbouring rows bound to the same row (a contact's two tangents) are updated
    together and kept inside a disc of that radius, as the iterative contact solver does.
    Improves `lam` in place; returns the passes run (stops when no impulse changes by
    more than tol)."""
    n = len(rhs)
    for it in range(iterations):
        biggest = 0.0
        i = 0
        n0 = n1 = 0.0
        while i < n:
            pair = bound[i] >= 0 and i + 1 < n and bound[i + 1] == bound[i]
            width = 2 if pair else 1
            for s in range(width):   # the unconstrained updates, from the same impulses
                r = i + s
                d = k[r, r]
                new = lam[r]
                if d > 1e-300:
                    res = rhs[r]
                    for j in range(n):
                        res -= k[r, j] * lam[j]
                    new += res / d
                if s == 0:
                    n0 = new
                else:
                    n1 = new
            if pair:   # the one projection rule (engine.physics.row_sweep): the disc, or the box
                n0, n1 = disc(n0, n1, mu[i] * max(lam[bound[i]], 0.0))
            else:
                n0 = bounded(n0, lam, i, lo, hi, bound, mu)
            for s in range(width):
                new = n0 if s == 0 else n1
                change = abs(new - lam[i + s])
                if change > biggest:
                    biggest = change
                lam[i + s] = new
            i += width
        if biggest < tol:
            return it + 1
    return iterations
