"""The solver's compiled loop (numba, cached; imported only where it runs): projected
Gauss-Seidel on a dense bounded system (engine.physics.solver)."""

from __future__ import annotations

import numpy as np
from numba import njit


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
            if bound[i] >= 0:
                lim = mu[i] * max(lam[bound[i]], 0.0)
                if pair:
                    size = np.sqrt(n0 * n0 + n1 * n1)
                    if size > lim:
                        scale = lim / size if size > 0.0 else 0.0
                        n0, n1 = n0 * scale, n1 * scale
                else:
                    n0 = min(max(n0, -lim), lim)
            else:
                n0 = min(max(n0, lo[i]), hi[i])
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
