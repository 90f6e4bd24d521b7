"""The solver's compiled loops (numba, cached; imported only where they run): projected
Gauss-Seidel on a dense bounded system (engine.physics.solver) and the collision passes
of the one restitution rule (engine.physics.restitution)."""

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


@njit(cache=True)
def collision_passes(bouncy, a, b, d, ang_a, ang_b, resp_a, resp_b, eff, inv_m, e, fast, v, w):
    """Guendelman-Bridson-Fedkiw collision passes over contacts `bouncy` (see
    engine.physics.restitution): each that approaches faster than fast[c] gets
    -(1 + e) times its normal speed, until none does (at most two passes per contact)."""
    passes = 0
    for _ in range(2 * len(bouncy)):
        passes += 1
        hit = False
        for t in range(len(bouncy)):
            c = bouncy[t]
            ia, ib = a[c], b[c]
            rel = 0.0
            for k in range(3):
                rel += (v[ia, k] - v[ib, k]) * d[c, k] + w[ia, k] * ang_a[c, k] - w[ib, k] * ang_b[c, k]
            if rel < fast[c]:
                delta = -(1.0 + e[c]) * rel * eff[c]
                for k in range(3):
                    v[ia, k] += inv_m[ia] * delta * d[c, k]
                    v[ib, k] -= inv_m[ib] * delta * d[c, k]
                    w[ia, k] += delta * resp_a[c, k]
                    w[ib, k] -= delta * resp_b[c, k]
                hit = True
        if not hit:
            break
    return passes
