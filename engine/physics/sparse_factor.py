"""Compiled factorisations on the joints' fixed factor shape (engine.physics.elimination):
J_l W J_r^T summed into the shape's entries and factored there by one left-looking
elimination, Cholesky for J W J^T and LU without pivoting for an unsymmetric matrix of
that pattern (SHAKE's Newton matrix, J W J^T's near neighbour), each pivot tested against
its diagonal; then the solves, for one right-hand side or many columns at once. Every
loop runs over the shape's entries only, so a tree of joints costs O(n) in each."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def assemble(fi, fsi, fj, fsj, slot, where, jl, wjr, lval, uval, symmetric):
    """M = J_l W J_r^T on the factor's entries, pair by pair (row fi side fsi with fj side
    fsj): M[i, j] on or below the diagonal into lval, above it into uval at its
    transpose's entry; where `symmetric` (J W J^T) the pairs above are skipped, uval unused."""
    lval[:] = 0.0
    if not symmetric:
        uval[:] = 0.0
    for p in range(len(fi)):
        below = where[fi[p]] >= where[fj[p]]
        if symmetric and not below:
            continue
        t = 0.0
        for e in range(6):
            t += jl[fi[p], fsi[p], e] * wjr[fj[p], fsj[p], e]
        if below:
            lval[slot[p]] += t
        else:
            uval[slot[p]] += t


@njit(cache=True)
def factor(colptr, rowidx, rowptr, rowcol, rowpos, lval, uval, symmetric):
    """The assembled matrix into its factors in place, left-looking (each column from the
    columns its row already has): where `symmetric`, Cholesky's L in lval (uval unused);
    else LU, L's unit diagonal implied and its entries below in lval, U's diagonal on
    lval's and the rest in uval. False where a pivot falls under 1e-10 of its diagonal
    (for Cholesky, is not that positive) or is not finite."""
    n = len(colptr) - 1
    wl, wu = np.empty(n), np.empty(0 if symmetric else n)
    for j in range(n):
        for p in range(colptr[j], colptr[j + 1]):
            wl[rowidx[p]] = lval[p]
            if not symmetric:
                wu[rowidx[p]] = uval[p]
        diagonal = abs(wl[j])
        for t in range(rowptr[j], rowptr[j + 1]):
            k, pk = rowcol[t], rowpos[t]
            ljk = lval[pk]
            ukj = ljk if symmetric else uval[pk]   # Cholesky: U is L^T
            for q in range(pk, colptr[k + 1]):
                wl[rowidx[q]] -= lval[q] * ukj
                if not symmetric:
                    wu[rowidx[q]] -= ljk * uval[q]
        d = wl[j]
        if not ((d if symmetric else abs(d)) > 1e-10 * diagonal and abs(d) < np.inf):
            return False
        if symmetric:
            d = np.sqrt(d)
        lval[colptr[j]] = d
        for p in range(colptr[j] + 1, colptr[j + 1]):
            lval[p] = wl[rowidx[p]] / d
            if not symmetric:
                uval[p] = wu[rowidx[p]]
    return True


@njit(cache=True)
def _to_factor(where, rhs):
    """rhs (row order) in factor order, a new array."""
    y = np.empty(len(rhs))
    for r in range(len(rhs)):
        y[where[r]] = rhs[r]
    return y


@njit(cache=True)
def _from_factor(where, y, out):
    """out (row order) = y (factor order)."""
    for r in range(len(y)):
        out[r] = y[where[r]]


@njit(cache=True)
def _substitute(where, colptr, rowidx, low, up, unit, rhs, out):
    """out = (L U)^-1 rhs, both in row order (where: row -> factor position): L's entries
    below the diagonal in `low` (its diagonal low's own, or ones where `unit`), U's above
    it in `up` at their transposes' entries and its diagonal low's."""
    n = len(rhs)
    y = _to_factor(where, rhs)
    for j in range(n):
        if not unit:
            y[j] /= low[colptr[j]]
        f = y[j]
        for p in range(colptr[j] + 1, colptr[j + 1]):
            y[rowidx[p]] -= low[p] * f
    for j in range(n - 1, -1, -1):
        s = y[j]
        for p in range(colptr[j] + 1, colptr[j + 1]):
            s -= up[p] * y[rowidx[p]]
        y[j] = s / low[colptr[j]]
    _from_factor(where, y, out)


@njit(cache=True)
def solve(where, colptr, rowidx, val, rhs, out):
    """out = (L L^T)^-1 rhs, both in row order, from `factor`'s Cholesky L."""
    _substitute(where, colptr, rowidx, val, val, False, rhs, out)


@njit(cache=True)
def solve_columns(colptr, rowidx, val, y):
    """y (R, C), in factor order, = (L L^T)^-1 y in place, every column at once (each
    loop's innermost over the columns)."""
    n, count = y.shape
    for j in range(n):
        d = val[colptr[j]]
        for c in range(count):
            y[j, c] /= d
        for p in range(colptr[j] + 1, colptr[j + 1]):
            i, f = rowidx[p], val[p]
            for c in range(count):
                y[i, c] -= f * y[j, c]
    for j in range(n - 1, -1, -1):
        for p in range(colptr[j] + 1, colptr[j + 1]):
            i, f = rowidx[p], val[p]
            for c in range(count):
                y[j, c] -= f * y[i, c]
        d = val[colptr[j]]
        for c in range(count):
            y[j, c] /= d


@njit(cache=True)
def lu_solve(where, colptr, rowidx, lval, uval, rhs, out):
    """out = M^-1 rhs from `factor`'s L and U (not symmetric), both in row order."""
    _substitute(where, colptr, rowidx, lval, uval, True, rhs, out)
