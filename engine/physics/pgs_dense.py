"""Projected Gauss-Seidel on a dense Delassus matrix K = J W J^T (compiled with numba):
rows in threes per contact or limit (normal >= 0, two friction rows within mu times
that normal), then free rows (joints). Used by engine.physics.contacts_coupled."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def pgs(k: np.ndarray, rhs: np.ndarray, lam: np.ndarray, m: int, mu: np.ndarray, iterations: int, tol: float) -> int:
    """Improve `lam` in place towards K lam = rhs under the bounds; returns the passes run
    (stops when no impulse changes by more than tol)."""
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
            if i < 3 * m:
                if i % 3 == 0:
                    new = max(new, 0.0)
                else:
                    bound = mu[i // 3] * lam[i - i % 3]
                    new = min(max(new, -bound), bound)
            change = abs(new - lam[i])
            if change > biggest:
                biggest = change
            lam[i] = new
        if biggest < tol:
            return it + 1
    return iterations
