"""The solver's compiled loops (numba, cached; imported only by engine.physics.solver
when a system has bounded rows to iterate)."""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def box_pgs(k, rhs, lam, lo, hi, bound, mu, iterations, tol):
    """Projected Gauss-Seidel on a dense K lambda = rhs: each row's impulse kept in
    [lo, hi], or within mu times row bound[i]'s impulse where bound[i] >= 0 (friction).
    Improves `lam` in place; returns the passes run (stops when no impulse changes by
    more than tol)."""
    n = len(rhs)
    for it in range(iterations):
        biggest = 0.0
        for i in range(n):
            d = k[i, i]
            if d <= 1e-300:
                continue
            r = rhs[i]
            for j in range(n):
                r -= k[i, j] * lam[j]
            new = lam[i] + r / d
            if bound[i] >= 0:
                lim = mu[i] * lam[bound[i]]
                new = min(max(new, -lim), lim)
            else:
                new = min(max(new, lo[i]), hi[i])
            change = abs(new - lam[i])
            if change > biggest:
                biggest = change
            lam[i] = new
        if biggest < tol:
            return it + 1
    return iterations
