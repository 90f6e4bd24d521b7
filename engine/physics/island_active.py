"""The exact islands' active set, compiled (numba, cached; compiled into engine.physics.
island_kernel's cached kernels: after editing, delete `engine/physics/__pycache__/*.nb[ic]`):
K lambda = rhs with the contacts that would pull dropped, each round's Cholesky factor
kept above the first row it drops; `direct`, the whole island's answer with the joints'
rows eliminated first (engine.physics.island_direct)."""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.island_direct import eliminate, joints_back, regularisation, solve_spd


@njit(cache=True)
def active_set(k, rhs, m, per, extra, eps):
    """lambda with (k + eps I) lambda = rhs on the active rows of m contacts in groups of
    `per` (normal first), the `extra` rows after them always active: a contact whose
    normal impulse comes out negative is dropped and the rest solved again. A row K is
    zero on (a limit's tangent rows) stays out: its impulse is 0. Each round keeps the
    factor's rows above the first row it drops (a principal block's factor is the whole
    one's leading part) and factors only the rest again."""
    n = per * m + extra
    lam = np.zeros(n)
    rows, a, b = gathered(k, rhs, eps)
    if len(rows) == 0:
        return lam
    idx = np.arange(len(rows))   # the active rows, positions in `rows`
    low = np.zeros((len(rows), len(rows)))
    start = 0                    # the factor's first row to make again
    for _ in range(m + 1):
        x, valid = solve_kept(a, b, idx, low, start)
        lam[:] = 0.0
        for p in range(len(idx)):
            lam[rows[idx[p]]] = x[p]
        kept = 0
        start = len(idx)
        for p in range(len(idx)):
            i = rows[idx[p]]
            if i < per * m and lam[per * (i // per)] < 0.0:   # its contact pulls: dropped
                start = min(start, p)
                continue
            idx[kept] = idx[p]
            kept += 1
        if kept == len(idx):
            break
        start = min(start, valid)
        idx = idx[:kept]
        if kept == 0:   # every row dropped: no impulses
            lam[:] = 0.0
            break
    return lam


@njit(cache=True)
def gathered(k, rhs, eps):
    """The rows K is not zero on, K on them with eps on its diagonal, and rhs on them."""
    n = len(rhs)
    rows = np.empty(n, dtype=np.int64)
    cnt = 0
    for i in range(n):
        if k[i, i] != 0.0:
            rows[cnt] = i
            cnt += 1
    rows = rows[:cnt]
    a = np.empty((cnt, cnt))
    b = np.empty(cnt)
    for p in range(cnt):
        b[p] = rhs[rows[p]]
        for q in range(cnt):
            a[p, q] = k[rows[p], rows[q]]
        a[p, p] += eps
    return rows, a, b


@njit(cache=True)
def solve_kept(a, b, idx, low, start):
    """a x = b on the rows idx of a (positive definite), the factor `low`'s rows before
    `start` kept from the last round and the rest made again (dense: a Schur complement
    has few zeros); `solve_spd` on the gathered block where a pivot is not positive.
    Returns x and how many of the factor's rows hold (n, or the failed pivot's)."""
    n = len(idx)
    for i in range(start, n):
        ri = idx[i]
        for j in range(i + 1):
            acc = a[ri, idx[j]]
            for p in range(j):
                acc -= low[i, p] * low[j, p]
            if i == j:
                if not acc > 0.0:   # also NaN
                    sub = np.empty((n, n))
                    for r in range(n):
                        for q in range(n):
                            sub[r, q] = a[idx[r], idx[q]]
                    return solve_spd(sub, b[idx]), i
                low[i, i] = np.sqrt(acc)
            else:
                low[i, j] = acc / low[j, j]
    y = np.empty(n)
    for i in range(n):
        acc = b[idx[i]]
        for p in range(i):
            acc -= low[i, p] * y[p]
        y[i] = acc / low[i, i]
    for i in range(n - 1, -1, -1):   # L^T x = y, along L's rows
        y[i] /= low[i, i]
        for p in range(i):
            y[p] -= low[i, p] * y[i]
    return y, n


@njit(cache=True)
def direct(k, rhs, m, per, extra):
    """lambda with K lambda = rhs on the active rows, the m contacts in groups of `per`
    rows (3: normal and two tangents; 1: normal only) kept pushing: a contact whose
    normal impulse comes out negative is dropped and the rest solved again (an active
    set); the `extra` rows after them (joints) always active, eliminated first (their
    block's Cholesky factor, then the contacts' Schur complement). A tiny regularisation
    (REGULARISE of the mean diagonal) picks the least-norm share of redundant rows
    (solve_spd: what happens where even that is not enough)."""
    nc = per * m
    eps = regularisation(k)
    if extra == 0:
        return active_set(k, rhs, m, per, 0, eps)
    ok, elim, schur, rc = eliminate(k, rhs, nc, eps)
    if not ok:   # the joints' block alone not positive definite: the whole system's active set
        return active_set(k, rhs, m, per, extra, eps)
    lam = np.zeros(nc + extra)
    lam[:nc] = active_set(schur, rc, m, per, 0, eps)
    lam[nc:] = joints_back(elim, lam[:nc])
    return lam
