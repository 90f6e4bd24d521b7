"""Islands kept from step to step (Box2D v3's persistent islands): each body's island id
survives the step; a link (a contact between two moving bodies) that begins merges its
two islands at once, and a link that ends only marks its island for a split.
The split is lazy: it runs when part of a marked island has been still long enough to
sleep (engine.physics.sleep), so the pieces that rest can sleep while the rest moves on;
with sleep off, every marked island is split at the end of each frame (`split_all`), so
bodies that parted stop sharing one solve's budget. Links between sleeping bodies are kept,
so a sleeping island stays whole and wakes whole.

An island's id is the smallest body index in it, so ids come out the same run to run
whatever the order links came and went in. `link` gives the contacts' per-island solve
its labels; `components` is the one-step grouping of this step's contacts alone (what
the kept islands are checked against)."""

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
    world) between moving bodies, as a label per body (the smallest index in its island):
    one step's islands alone, what `link` keeps from step to step."""
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    ok = (b >= 0) & (b < n)
    ok[ok] = moving[a[ok]] & moving[b[ok]]
    return _roots(a[ok], b[ok], n)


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


def joined(label: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The islands `label` (N,) (each body's id, the smallest index in its island) with
    the extra links (a[k], b[k]) (joints; b < 0 the world, not a link) joining them: each
    body's id in the joined islands, again the smallest index (sleep's islands: contacts
    and joints, as Box2D v3 links islands by both)."""
    n = len(label)
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    ok = (a >= 0) & (b >= 0) & (a < n) & (b < n)
    if not np.count_nonzero(ok):
        return label
    return _roots(np.concatenate([np.arange(n, dtype=np.int64), a[ok]]),
                  np.concatenate([np.asarray(label, dtype=np.int64), b[ok]]), n)


def make(n: int) -> Islands:
    """n bodies, each its own island, no links."""
    isl = Islands()
    isl.grow(n)
    return isl


@njit(cache=True)
def relink(a, b, moving, held, label, split, old):
    """`link` compiled (engine.physics.contact_front calls it too): this step's links
    keyed i * n + j (i < j) and sorted, walked beside last step's (old, sorted) once;
    returns the labels, the split marks and the links kept."""
    n = len(label)
    keys = np.empty(len(a), dtype=np.int64)
    m = 0
    for k in range(len(a)):
        i, j = a[k], b[k]
        if i < 0 or j < 0 or i == j or not (moving[i] and moving[j]):
            continue
        keys[m] = min(i, j) * n + max(i, j)
        m += 1
    keys = np.sort(keys[:m])
    out = np.empty((len(old) + m, 2), dtype=np.int64)
    parent = np.arange(n)
    count, p, q, merged = 0, 0, 0, False
    top = n * n
    while p < len(old) or q < m:
        ko = old[p, 0] * n + old[p, 1] if p < len(old) else top
        kn = keys[q] if q < m else top
        if q > 0 and q < m and kn == keys[q - 1]:   # the same link twice this step
            q += 1
            continue
        if kn <= ko:   # seen now: kept (kn == ko) or new
            i, j = kn // n, kn % n
            if kn < ko:
                r, t = label[i], label[j]
                while parent[r] != r:
                    r = parent[r]
                while parent[t] != t:
                    t = parent[t]
                if r != t:
                    parent[max(r, t)] = min(r, t)
                    merged = True
            else:
                p += 1
            q += 1
        else:          # last seen before: it stays between sleepers, else it is gone
            i, j = old[p, 0], old[p, 1]
            p += 1
            if not (held[i] and held[j]):
                split[label[i]] = True
                continue
        out[count, 0], out[count, 1] = i, j
        count += 1
    if merged:
        for k in range(n):   # parent[k] <= k: the parents before k are roots already
            parent[k] = parent[parent[k]]
        marks = np.zeros(n, dtype=np.bool_)
        for k in range(n):
            if split[k]:
                marks[parent[k]] = True
        for k in range(n):
            label[k] = parent[label[k]]
        split = marks
    return label, split, out[:count]


def link(isl: Islands, a: np.ndarray, b: np.ndarray, moving: np.ndarray) -> np.ndarray:
    """This step's contacts (a[k], b[k]; b < 0 the world) as links between bodies both
    `moving`: new links merge their islands now; a link last seen and gone now marks its
    island for splitting, unless neither body moves now (a sleeping island's links stay).
    Returns the islands' labels (N,), the smallest body index in each (shaped as
    `components`' answer), for the contacts' per-island solve. Calling it
    again with the same contacts changes nothing."""
    if not len(a) and not len(isl.links):   # nothing linked before or now: nothing changes
        return isl.label
    moving = np.asarray(moving, dtype=np.bool_)
    isl.label, isl.split, isl.links = relink(np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64), moving,
                                            ~moving, isl.label.copy(), isl.split.copy(), isl.links)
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
    root = _roots(np.ascontiguousarray(inside[:, 0]), np.ascontiguousarray(inside[:, 1]), n)   # one compiled form
    isl.label = np.where(mine, root, isl.label)
    isl.split[ids] = False
    isl.split[isl.label[mine]] = False


def split_marked(isl: Islands, where: np.ndarray) -> None:
    """Split the marked islands that hold a body of `where` (N,) bool: sleep's bodies
    ready to sleep, or the jointed bodies (an island with one is solved exactly, so it
    is kept to what touches them now)."""
    if len(isl.label) != len(where) or not np.count_nonzero(isl.split):
        return
    split(isl, np.unique(isl.label[where & isl.split[isl.label]]))


def split_all(isl: Islands) -> None:
    """Split every marked island: with sleep off nothing else splits one, and the split is
    one compiled union-find over the marked islands' links, so all of them go in a frame
    (Box2D v3 splits one a step, the largest sleepy one; here the cost is small enough)."""
    if np.count_nonzero(isl.split):
        split(isl, np.flatnonzero(isl.split))
