"""The crowd's pair loops, compiled (numba): separation pushes and the keep-apart sweeps
over neighbour pairs. A few thousand pairs cost numpy a few dozen calls of a few
microseconds each (gathers, `bincount`s) per sweep; one loop over the pairs costs less
than one of those calls. Sums run in pair order, as `np.bincount` adds them; distances
are sqrt(dx^2 + dz^2) (metres: no overflow for hypot to guard against, at a third of
its cost)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def separation(x, z, i, j, radius: float, gain: float):
    """Push velocities (px, pz) from pairs (i, j) closer than `radius` (steering_batch)."""
    n = x.shape[0]
    plus_x, minus_x = np.zeros(n), np.zeros(n)
    plus_z, minus_z = np.zeros(n), np.zeros(n)
    for k in range(i.shape[0]):
        a, b = i[k], j[k]
        dx, dz = x[a] - x[b], z[a] - z[b]
        d = max(np.sqrt(dx * dx + dz * dz), 1e-9)
        w = gain * max(0.0, radius - d) / (radius * d)
        plus_x[a] += dx * w
        minus_x[b] += dx * w
        plus_z[a] += dz * w
        minus_z[b] += dz * w
    return plus_x - minus_x, plus_z - minus_z


@njit(cache=True, error_model="numpy")
def keep_apart(x, z, i, j, gap: float, iterations: int):
    """New (x, z) with pairs (i, j) closer than `gap` moved apart, half the overlap each,
    in Jacobi sweeps over the pairs within 0.1 m of it (steering_batch)."""
    n = x.shape[0]
    x, z = x.copy(), z.copy()
    near = np.zeros(i.shape[0], dtype=np.bool_)
    reach = (gap + 0.1) ** 2
    for k in range(i.shape[0]):
        dx, dz = x[i[k]] - x[j[k]], z[i[k]] - z[j[k]]
        near[k] = dx * dx + dz * dz < reach
    i, j = i[near], j[near]
    plus_x, minus_x = np.zeros(n), np.zeros(n)
    plus_z, minus_z = np.zeros(n), np.zeros(n)
    for _ in range(iterations):
        plus_x[:] = 0.0
        minus_x[:] = 0.0
        plus_z[:] = 0.0
        minus_z[:] = 0.0
        moved = False
        for k in range(i.shape[0]):
            a, b = i[k], j[k]
            dx, dz = x[a] - x[b], z[a] - z[b]
            d = np.sqrt(dx * dx + dz * dz)
            if d < gap:
                moved = True
                d = max(d, 1e-9)
                f = 0.5 * (gap - d) / d
                plus_x[a] += dx * f
                minus_x[b] += dx * f
                plus_z[a] += dz * f
                minus_z[b] += dz * f
        if not moved:
            break
        for p in range(n):
            x[p] += plus_x[p] - minus_x[p]
            z[p] += plus_z[p] - minus_z[p]
    return x, z


@njit(cache=True, error_model="numpy")
def min_distance(x, z, i, j, cap: float) -> float:
    """The smallest distance between the pairs (i, j), at most `cap`."""
    best = cap
    for k in range(i.shape[0]):
        dx, dz = x[i[k]] - x[j[k]], z[i[k]] - z[j[k]]
        best = min(best, np.sqrt(dx * dx + dz * dz))
    return best
