"""Which of a step's contacts and bodies the exact solve takes (engine.physics.contacts),
in one compiled call (numba, cached) instead of a dozen numpy calls a sub-step: the
islands that hold a jointed body or a near limit are marked, their contacts picked, and
the bodies those contacts and limits touch, with every body the joints reach from them
(a ragdoll's whole body: its joints' rows join the system), listed in index order.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def pick(label, held, la, lb, ca, cb, ja, jb):
    """From the islands' labels (N,), the jointed bodies `held` (N, or empty: none), the
    near limits' bodies (la, lb; -1 the world), the contacts' (ca, cb) and the joints'
    to follow (ja, jb; empty: none): the contacts in marked islands (M,) bool, the
    island's bodies ids (sorted), each body's index among them `where` (N + 1,: -1 for
    none and for the world, padded last) and the joints that reach them `on` (K,) bool."""
    n = len(label)
    marked = np.zeros(n, dtype=np.bool_)
    for k in range(len(held)):
        if held[k]:
            marked[label[k]] = True
    for k in range(len(la)):
        marked[label[la[k]]] = True
        if lb[k] >= 0:
            marked[label[lb[k]]] = True
    exact = np.zeros(len(ca), dtype=np.bool_)
    mark = np.zeros(n + 1, dtype=np.bool_)   # the world (padded last) is never marked
    for c in range(len(ca)):
        if marked[label[ca[c]]] or (cb[c] >= 0 and marked[label[cb[c]]]):
            exact[c] = True
            mark[ca[c]] = True
            if cb[c] >= 0:
                mark[cb[c]] = True
    for k in range(len(la)):
        mark[la[k]] = True
        if lb[k] >= 0:
            mark[lb[k]] = True
    on = np.zeros(len(ja), dtype=np.bool_)
    grown = True
    while grown:   # every body the joints reach from these (not through the world)
        grown = False
        for k in range(len(ja)):
            a, b = ja[k], jb[k] if jb[k] >= 0 else n
            if mark[a] or mark[b]:
                on[k] = True
                if not mark[a]:
                    mark[a] = grown = True
                if b < n and not mark[b]:
                    mark[b] = grown = True
    ids = np.flatnonzero(mark[:n])
    where = np.full(n + 1, -1, dtype=np.int64)
    for i in range(len(ids)):
        where[ids[i]] = i
    return exact, ids, where, on
