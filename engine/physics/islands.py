"""Islands kept from step to step (Box2D v3's persistent islands): each body's island id
survives the step; a link (a contact between two moving bodies, a joint) that begins
merges its two islands at once, and a link that ends only marks its island for a split.
The split is lazy: it runs when part of a marked island has been still long enough to
sleep (engine.physics.sleep), so the pieces that rest can sleep while the rest moves on,
and an island that keeps moving is never split. Links between sleeping bodies are kept,
so a sleeping island stays whole and wakes whole.

An island's id is the smallest body index in it, so ids come out the same run to run
whatever the order links came and went in. `components` is the one-step grouping (this
step's contacts only: the label the contacts' per-island solve takes)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit


@njit(cache=True)
def _roots(a, b, n):
    """Union-find over the links (a[k], b[k]) of n nodes: each node's root, the smallest
    node of its component (a root is always joined under the smaller one)."""
    parent = np.arange(n)
    for k in range(len(a)):
        i = a[k]
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        j = b[k]
        while parent[j] != j:
            parent[j] = parent[parent[j]]
            j = parent[j]
        if i < j:
            parent[j] = i
        elif j < i:
            parent[i] = j
    for k in range(n):   # parent[k] <= k always, so the parents before k are roots already
        parent[k] = parent[parent[k]]
    return parent


def components(a: np.ndarray, b: np.ndarray, moving: np.ndarray, n: int) -> np.ndarray:
    """This step's islands: bodies joined by contacts (a[k], b[k]; b < 0 or b >= n the
    world) between moving bodies, as a label per body (the smallest index in its island).
    The same answer as engine.physics.pgs.islands, for the contacts' per-island solve."""
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    ok = (b >= 0) & (b < n)
    ok[ok] = moving[a[ok]] & moving[b[ok]]
    return _roots(a[ok], b[ok], n)


def _pairs(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """The distinct links (L, 2), i < j, of bodies a[k], b[k] (b < 0: the world, no link),
    sorted by (i, j)."""
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    ok = (b >= 0) & (a >= 0) & (a != b)
    lo, hi = np.minimum(a[ok], b[ok]), np.maximum(a[ok], b[ok])
    keys = np.unique(lo * n + hi)
    return np.stack([keys // n, keys % n], axis=1) if n else np.zeros((0, 2), dtype=np.int64)


@dataclass
class Islands:
    """N bodies' islands: `label` (N,) each body's island id (the smallest body index in
    it), `links` (L, 2) the links last seen (i < j, sorted), `split` (N,) bool per island
    id: a link of it went away since it last formed (a candidate for splitting)."""

    label: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    links: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    split: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    def __len__(self) -> int:
        return len(self.label)

    def grow(self, n: int) -> None:
        """Bodies appended up to n: each new one its own island."""
        k = len(self.label)
        self.label = np.concatenate([self.label, np.arange(k, n, dtype=np.int64)])
        self.split = np.concatenate([self.split, np.zeros(n - k, dtype=bool)])

    def keep(self, mask: np.ndarray) -> None:
        """Only the masked bodies stay (renumbered in order): their links stay, an island
        that lost a body or a link is marked for splitting, ids are made the smallest
        index again."""
        n = int(mask.sum())
        remap = np.full(len(mask), -1, dtype=np.int64)
        remap[mask] = np.arange(n)
        lost = ~(mask[self.links[:, 0]] & mask[self.links[:, 1]]) if len(self.links) else np.zeros(0, dtype=bool)
        marked = self.split.copy()
        marked[self.label[~mask]] = True
        marked[self.label[self.links[lost, 0]]] = True
        old = self.label[mask]
        first = np.full(len(mask), n, dtype=np.int64)   # each old island's smallest kept body, renumbered
        np.minimum.at(first, old, np.arange(n))
        self.label = first[old]
        self.split = np.zeros(n, dtype=bool)
        self.split[self.label[marked[old]]] = True
        self.links = remap[self.links[~lost]]


def make(n: int) -> Islands:
    """n bodies, each its own island, no links."""
    isl = Islands()
    isl.grow(n)
    return isl


def link(isl: Islands, a: np.ndarray, b: np.ndarray, moving: np.ndarray, held: np.ndarray) -> np.ndarray:
    """This step's links: pairs (a[k], b[k]) (contacts and joints; b < 0 the world) of bodies
    both `moving`. New links merge their islands now; a link last seen and gone now marks
    its island for splitting, unless both its bodies are `held` (asleep: a sleeping
    island's links stay). Returns the islands' labels (N,)."""
    n = len(isl.label)
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    ok = (a >= 0) & (b >= 0)
    ok[ok] = moving[a[ok]] & moving[b[ok]]
    new = _pairs(a[ok], b[ok], n)
    old = isl.links
    new_keys, old_keys = new[:, 0] * n + new[:, 1], old[:, 0] * n + old[:, 1]
    kept = old[np.isin(old_keys, new_keys) | (held[old[:, 0]] & held[old[:, 1]])]
    gone = old[~np.isin(old_keys, new_keys) & ~(held[old[:, 0]] & held[old[:, 1]])]
    if len(gone):
        isl.split[isl.label[gone[:, 0]]] = True
    added = new[~np.isin(new_keys, old_keys)]
    lab = isl.label
    if len(added):
        merge = lab[added[:, 0]] != lab[added[:, 1]]
        if merge.any():
            root = _roots(lab[added[merge, 0]], lab[added[merge, 1]], n)
            split = np.zeros(n, dtype=bool)
            np.logical_or.at(split, root, isl.split)
            isl.label, isl.split = root[lab], split
    both = np.concatenate([kept, new])
    isl.links = _pairs(both[:, 0], both[:, 1], n)
    return isl.label


def split(isl: Islands, ids: np.ndarray) -> None:
    """Split islands `ids` into the pieces their links still join (each piece's id its
    smallest body); the pieces are unmarked."""
    ids = np.asarray(ids, dtype=np.int64)
    if not len(ids):
        return
    n = len(isl.label)
    chosen = np.zeros(n, dtype=bool)
    chosen[ids] = True
    mine = chosen[isl.label]
    inside = isl.links[mine[isl.links[:, 0]]] if len(isl.links) else isl.links
    root = _roots(inside[:, 0], inside[:, 1], n)
    isl.label = np.where(mine, root, isl.label)
    isl.split[ids] = False
    isl.split[isl.label[mine]] = False
