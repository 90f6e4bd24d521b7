"""Neighbour pairs through a uniform spatial grid on the floor (x, z): points are sorted
by cell, and each point looks only in its own and the eight cells around it, so the
cost grows with the number of points and close pairs, not with all pairs."""

from __future__ import annotations

import numpy as np


def close_pairs(x: np.ndarray, z: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (i, j), i < j, of points closer than `radius` (cells of that size)."""
    n = len(x)
    if n < 2:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    cx = np.floor(x / radius).astype(np.int64)
    cz = np.floor(z / radius).astype(np.int64)
    cx -= cx.min() - 1
    cz -= cz.min() - 1
    width = int(cz.max()) + 2
    key = cx * width + cz
    order = np.argsort(key, kind="stable")
    skey = key[order]
    cells = (int(cx.max()) + 2) * width
    dense = cells <= 8 * n + 4096   # a table of cell starts: gathers instead of searches
    if dense:
        counts_of = np.bincount(key, minlength=cells)
        starts_of = np.cumsum(counts_of) - counts_of
    # each point against the cells (+1, -1), (+1, 0), (+1, +1), (0, +1) and its own:
    # every neighbouring pair of cells is visited once
    firsts, seconds = [], []
    for dx, dz in ((0, 0), (0, 1), (1, -1), (1, 0), (1, 1)):
        want = key + dx * width + dz
        if dense:
            lo, counts = starts_of[want], counts_of[want]
        else:
            lo = np.searchsorted(skey, want, side="left")
            counts = np.searchsorted(skey, want, side="right") - lo
        total = int(counts.sum())
        if total == 0:
            continue
        i = np.repeat(np.arange(n), counts)
        offset = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
        j = order[np.repeat(lo, counts) + offset]
        keep = i < j if (dx, dz) == (0, 0) else np.ones(total, dtype=bool)
        firsts.append(i[keep])
        seconds.append(j[keep])
    if not firsts:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    i, j = np.concatenate(firsts), np.concatenate(seconds)
    d2 = (x[i] - x[j]) ** 2 + (z[i] - z[j]) ** 2
    near = d2 < radius * radius
    i, j = i[near], j[near]
    swap = i > j
    return np.where(swap, j, i), np.where(swap, i, j)
