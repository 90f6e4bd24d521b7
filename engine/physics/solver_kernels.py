"""The solver's compiled loop (numba, cached; imported only where it runs): projected
Gauss-Seidel on a dense bounded system (engine.physics.solver), keeping each row in
its bounds by the sparse sweeps' own projection (engine.physics.row_sweep)."""

from __future__ import annotations

from numba import njit

from engine.physics.row_sweep import bounded, disc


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
