"""The joints' Cholesky factor's order and shape, fixed at load.

Rows are eliminated greedily by least fill, rows on the same bodies together (they couple
to the same rows, so they move as one), ties to fewer neighbours then to the earlier rows.
A tree of joints (a ragdoll, a chain) then eliminates from its leaves and fills nothing:
its factor holds J W J^T's own nonzeros and costs O(n) to make and to solve with, as in
Baraff's linear-time Lagrange multipliers, where a band or envelope over the same tree
grows with its widest level. A loop of joints fills only what eliminating it must.

The factor is kept by columns, each its diagonal first and then its rows ascending, with
each row's earlier columns beside it: the compiled left-looking factorisation and the
triangular solves (engine.physics.sparse_cholesky) read nothing else.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Shape:
    """Where each row sits in the factor and which entries of L can be nonzero."""

    where: np.ndarray    # (R,) row -> factor position
    colptr: np.ndarray   # (R + 1,) column j's entries are colptr[j]:colptr[j + 1], its diagonal first
    rowidx: np.ndarray   # (nnz,) each entry's factor row
    rowptr: np.ndarray   # (R + 1,) row i's earlier columns are rowptr[i]:rowptr[i + 1] of ...
    rowcol: np.ndarray   # ... their column k ...
    rowpos: np.ndarray   # ... and the index of L[i, k] in rowidx

    @property
    def nnz(self) -> int:
        return len(self.rowidx)


def _groups(body: np.ndarray) -> tuple[list[list[int]], list[set[int]]]:
    """Rows on the same bodies as one group each (in order of their first row), and each
    group's neighbours: the groups that share a body with it."""
    index: dict[tuple[int, ...], int] = {}
    rows: list[list[int]] = []
    on: dict[int, list[int]] = {}
    for r, sides in enumerate(body.tolist()):
        key = tuple(sorted({s for s in sides if s >= 0}))
        if key not in index:
            index[key] = len(rows)
            rows.append([])
            for k in key:
                on.setdefault(k, []).append(index[key])
        rows[index[key]].append(r)
    near = [set() for _ in rows]
    for groups in on.values():
        for g in groups:
            near[g].update(groups)
    for g, n in enumerate(near):
        n.discard(g)
    return rows, near


def _fill(g: int, near: list[set[int]], size: list[int]) -> tuple[int, int]:
    """Eliminating group g: the entries it would fill (pairs of its neighbours not yet
    coupled, weighted by their rows) and its neighbours' rows."""
    ns = sorted(near[g])
    fill = 0
    for a, u in enumerate(ns):
        for v in ns[a + 1:]:
            if v not in near[u]:
                fill += size[u] * size[v]
    return fill, sum(size[u] for u in ns)


def _eliminate(rows: list[list[int]], near: list[set[int]]) -> list[tuple[int, list[int]]]:
    """The groups in elimination order, each with its neighbours when it goes (the fill
    closed): a heap of (fill, degree, group) redone for the groups whose score can move."""
    size = [len(r) for r in rows]
    score = [_fill(g, near, size) for g in range(len(rows))]
    heap = [(*score[g], g) for g in range(len(rows))]
    heapq.heapify(heap)
    gone = [False] * len(rows)
    out = []
    while heap:
        fill, degree, g = heapq.heappop(heap)
        if gone[g] or (fill, degree) != score[g]:
            continue
        gone[g] = True
        ns = near[g]
        out.append((g, sorted(ns)))
        touched = set(ns)
        for u in ns:
            near[u].discard(g)
            near[u].update(v for v in ns if v != u)
        for u in ns:
            touched.update(near[u])
        for u in touched:
            if not gone[u]:
                score[u] = _fill(u, near, size)
                heapq.heappush(heap, (*score[u], u))
    return out


def shape(body: np.ndarray) -> Shape:
    """The factor's order and nonzeros for rows acting on `body` (R, 2)."""
    body = np.asarray(body, dtype=int).reshape(-1, 2)
    n = len(body)
    rows, near = _groups(body)
    order = _eliminate(rows, near)
    where = np.empty(n, dtype=np.int64)
    position = 0
    for g, _ in order:
        for r in rows[g]:
            where[r] = position
            position += 1
    columns: list[list[int]] = []
    for g, ns in order:
        later = sorted(int(where[r]) for u in ns for r in rows[u])
        own = [int(where[r]) for r in rows[g]]
        for a, j in enumerate(own):
            columns.append([j, *own[a + 1:], *later])
    colptr = np.zeros(n + 1, dtype=np.int64)
    colptr[1:] = np.cumsum([len(c) for c in columns])
    rowidx = np.array([i for c in columns for i in c], dtype=np.int64)
    earlier: list[list[tuple[int, int]]] = [[] for _ in range(n)]
    for k in range(n):
        for p in range(colptr[k] + 1, colptr[k + 1]):
            earlier[rowidx[p]].append((k, p))
    rowptr = np.zeros(n + 1, dtype=np.int64)
    rowptr[1:] = np.cumsum([len(e) for e in earlier])
    flat = [kp for e in earlier for kp in e]
    rowcol = np.array([k for k, _ in flat], dtype=np.int64)
    rowpos = np.array([p for _, p in flat], dtype=np.int64)
    return Shape(where, colptr, rowidx, rowptr, rowcol, rowpos)


def entries(f: Shape, ri: np.ndarray, rj: np.ndarray) -> np.ndarray:
    """The entry (an index into rowidx) of each pair of rows (ri[p], rj[p]), either way
    round: row max, column min of their factor positions."""
    i, j = f.where[np.asarray(ri, dtype=int)], f.where[np.asarray(rj, dtype=int)]
    hi, lo = np.maximum(i, j), np.minimum(i, j)
    n = len(f.where)
    column = np.repeat(np.arange(n), np.diff(f.colptr))
    keys = column * n + f.rowidx   # ascending: columns in turn, each one's rows ascending
    out = np.searchsorted(keys, lo * n + hi)
    if len(out) and not np.array_equal(keys[np.minimum(out, len(keys) - 1)], lo * n + hi):
        raise ValueError("elimination.entries: a pair of rows outside the factor's entries")
    return out.astype(np.int64)
