"""Broadphase: which bodies may touch, from each shape's own axis-aligned bounds.

Sweep and prune: the bounds' lower ends along one axis (the one the centres spread most
along) are kept sorted between steps, re-sorted each step by insertion sort (nearly
sorted already: O(N) plus the swaps of bodies that passed each other), then one sweep
tests only the bounds that overlap on that axis against the other two. Spread-out
bodies cost about O(N); a pile costs O(N k) for its k neighbours per body. Pairs come out
in (i, j) order, i < j, whatever the sweep's order, so runs stay deterministic.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.shapes import BOX, CAPSULE, SPHERE


def bounds(kind: np.ndarray, half: np.ndarray, radius: np.ndarray, height: np.ndarray, x: np.ndarray,
           rot: np.ndarray, margin) -> tuple[np.ndarray, np.ndarray]:
    """Each body's world bounds (lo, hi), (N, 3) each, grown by `margin` (metres, one for
    all or one per body): a box's from its turned half extents, a capsule's from its
    segment plus radius, a sphere's radius (compiled: a handful of bodies costs no numpy
    calls per shape kind)."""
    lo, hi = np.empty_like(x), np.empty_like(x)
    bounds_into(kind, half, radius, height, x, rot, _grow(margin), lo, hi)
    return lo, hi


def _grow(margin) -> np.ndarray:
    """`margin` as the compiled loops take it: one value (1,) for all, or one per body."""
    if isinstance(margin, float | int):   # the usual case, checked first: np.ndim costs a microsecond
        return np.array([float(margin)])
    return np.full(1, float(margin)) if np.ndim(margin) == 0 else np.ascontiguousarray(margin, dtype=float)


@njit(cache=True)
def bounds_into(kind, half, radius, height, x, rot, grow, lo, hi) -> None:
    for i in range(len(kind)):
        g = grow[0] if len(grow) == 1 else grow[i]
        for k in range(3):
            if kind[i] == BOX:
                e = abs(rot[i, k, 0]) * half[i, 0] + abs(rot[i, k, 1]) * half[i, 1] + abs(rot[i, k, 2]) * half[i, 2]
            elif kind[i] == CAPSULE:
                e = abs(rot[i, k, 1]) * (0.5 * height[i]) + radius[i]
            elif kind[i] == SPHERE:
                e = radius[i]
            else:
                e = 0.0
            e += g
            lo[i, k] = x[i, k] - e
            hi[i, k] = x[i, k] + e


@njit(cache=True)
def _spread_axis(lo, hi) -> int:
    """The axis the bounds' centres spread most along (largest variance; the first on a tie)."""
    n = len(lo)
    best, axis = -1.0, 0
    for k in range(3):
        mean = 0.0
        for i in range(n):
            mean += lo[i, k] + hi[i, k]
        mean /= n
        var = 0.0
        for i in range(n):
            d = lo[i, k] + hi[i, k] - mean
            var += d * d
        if var > best:
            best, axis = var, k
    return axis


@njit(cache=True)
def _insertion_sort(order: np.ndarray, key: np.ndarray) -> None:
    """Sort `order` by key[order] in place; cheap when it is nearly sorted already."""
    for i in range(1, len(order)):
        item = order[i]
        k = key[item]
        j = i - 1
        while j >= 0 and key[order[j]] > k:
            order[j + 1] = order[j]
            j -= 1
        order[j + 1] = item


@njit(cache=True)
def _skipped(skip_keys, key) -> bool:
    """Whether `key` is in the sorted `skip_keys` (a binary search)."""
    lo, hi = 0, len(skip_keys)
    while lo < hi:
        mid = (lo + hi) // 2
        if skip_keys[mid] < key:
            lo = mid + 1
        else:
            hi = mid
    return lo < len(skip_keys) and skip_keys[lo] == key


@njit(cache=True)
def _sweep(order, lo, hi, axis, kind, moving, group, skip_keys):
    """Overlapping bounds along `axis` tested on the two others, less the pairs keyed
    (i * n + j) in sorted `skip_keys`; returns their keys (P,), in sweep order."""
    n = len(order)
    cap = 4 * n + 16
    keys = np.empty(cap, dtype=np.int64)
    count = 0
    a1, a2 = (axis + 1) % 3, (axis + 2) % 3
    for s in range(n):
        i = order[s]
        if kind[i] < 0:
            continue
        top = hi[i, axis]
        for t in range(s + 1, n):
            j = order[t]
            if lo[j, axis] > top:
                break
            if kind[j] < 0 or not (moving[i] or moving[j]):
                continue
            if group[i] >= 0 and group[i] == group[j]:
                continue
            if lo[j, a1] > hi[i, a1] or lo[i, a1] > hi[j, a1] or lo[j, a2] > hi[i, a2] or lo[i, a2] > hi[j, a2]:
                continue
            key = min(i, j) * n + max(i, j)
            if _skipped(skip_keys, key):
                continue
            if count == cap:
                bigger = np.empty(2 * cap, dtype=np.int64)
                for r in range(cap):   # element by element: an array slice assignment costs seconds to compile
                    bigger[r] = keys[r]
                keys = bigger
                cap *= 2
            keys[count] = key
            count += 1
    return keys[:count]


@njit(cache=True)
def kept_pairs(orders, lo, hi, kind, moving, group, skip_keys):
    """The sweep along the axis the bounds spread most on, its order (orders[axis], kept
    step to step) brought up to date first; the pairs (P, 2) in key order (i * n + j,
    sorted: deterministic whatever the sweep's order)."""
    axis = _spread_axis(lo, hi)
    key = np.empty(len(lo))
    for i in range(len(lo)):   # a plain loop: numba compiles array expressions slowly
        key[i] = lo[i, axis]
    _insertion_sort(orders[axis], key)
    keys = np.sort(_sweep(orders[axis], lo, hi, axis, kind, moving, group, skip_keys))
    n = len(lo)
    out = np.empty((len(keys), 2), dtype=np.int64)
    for r in range(len(keys)):
        out[r, 0], out[r, 1] = keys[r] // n, keys[r] % n
    return out


class SweepAndPrune:
    """The sorted orders kept between steps (`orders` (3, n), one per axis; None until
    the first step after a resize), and the pairs that never collide."""

    def __init__(self, n: int, skip: frozenset = frozenset()) -> None:
        self.n = n
        self.orders: np.ndarray | None = None
        self.set_skip(skip)

    def _ready(self, n: int, start: np.ndarray) -> bool:
        """Whether n bodies can pair at all; the orders started afresh where they do not
        fit n, each axis's by one stable sort of `start` (N, 3) (the centres or the lower
        bounds: the step's insertion sort finishes either)."""
        if self.orders is None or self.orders.shape[1] != n:
            self.orders = np.ascontiguousarray(np.argsort(start, axis=0, kind="stable").T, dtype=np.int64)
        return n >= 2

    def set_skip(self, skip: frozenset) -> None:
        """Pairs (i, j), i < j, that never collide (bodies in one joint), as sorted keys."""
        self.skip_keys = np.sort(np.array([i * self.n + j for i, j in skip], dtype=np.int64))

    def resize(self, n: int, skip: frozenset | None) -> None:
        """Bodies were added or removed: start the order afresh (one full sort), and key
        `skip` for n bodies (None: the caller has keyed them already)."""
        self.n = n
        self.orders = None
        if skip is not None:
            self.set_skip(skip)

    def pairs(self, lo: np.ndarray, hi: np.ndarray, kind: np.ndarray, moving: np.ndarray,
              group: np.ndarray) -> np.ndarray:
        """The pairs (P, 2), i < j, in key order, whose bounds overlap and that may collide
        (one compiled call: the order kept, the sweep, the skipped pairs left out); a body
        moves where `moving` (a mask, or the inverse masses) is above 0."""
        n = len(kind)
        if not self._ready(n, lo):
            return np.zeros((0, 2), dtype=np.int64)
        return kept_pairs(self.orders, lo, hi, kind, moving, group, self.skip_keys)

    def candidates(self, kind: np.ndarray, half: np.ndarray, radius: np.ndarray, height: np.ndarray,
                   x: np.ndarray, rot: np.ndarray, margin, inv_mass: np.ndarray, group: np.ndarray) -> np.ndarray:
        """`pairs` of the shapes' `bounds` grown by `margin`, the moving bodies those with
        inv_mass > 0 (never below 0): two compiled calls, as every step asks (one fused
        call would save a microsecond and cost a second more to compile cold)."""
        return self.pairs(*bounds(kind, half, radius, height, x, rot, margin), kind, inv_mass, group)
