"""Compiled factorisations on the joints' fixed factor shape (engine.physics.elimination):
J_l W J_r^T summed into the shape's entries, Cholesky (left-looking) and its solves for one
right-hand side or many columns at once, and LU without pivoting on the same entries for
an unsymmetric matrix of that pattern (SHAKE's Newton matrix, J W J^T's near neighbour:
its pivots are tested against the diagonal as Cholesky's are). Every loop runs over the
shape's entries only, so a tree of joints costs O(n) in each."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def assemble(fi, fsi, fj, fsj, slot, where, jl, wjr, val):
    """val = J_l W J_r^T's lower entries (a symmetric matrix's: J W J^T), pair by pair (row
    fi side fsi with fj side fsj), those on or below the diagonal only."""
    val[:] = 0.0
    for p in range(len(fi)):
        if where[fi[p]] >= where[fj[p]]:
            t = 0.0
            for e in range(6):
                t += jl[fi[p], fsi[p], e] * wjr[fj[p], fsj[p], e]
            val[slot[p]] += t


@njit(cache=True)
def factor(colptr, rowidx, rowptr, rowcol, rowpos, val):
    """val (the assembled matrix's lower entries) into L in place, column by column from
    the columns each row already has; False where a pivot is not positive."""
    n = len(colptr) - 1
    work = np.empty(n)
    for j in range(n):
        for p in range(colptr[j], colptr[j + 1]):
            work[rowidx[p]] = val[p]
        for t in range(rowptr[j], rowptr[j + 1]):
            k, pk = rowcol[t], rowpos[t]
            f = val[pk]
            for q in range(pk, colptr[k + 1]):
                work[rowidx[q]] -= f * val[q]
        d = work[j]
        if not d > 0.0:
            return False
        d = np.sqrt(d)
        val[colptr[j]] = d
        for p in range(colptr[j] + 1, colptr[j + 1]):
            val[p] = work[rowidx[p]] / d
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
    """out = (L L^T)^-1 rhs, both in row order, from `factor`'s L."""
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
def assemble_lu(fi, fsi, fj, fsj, slot, where, jl, wjr, lval, uval):
    """M = J_l W J_r^T on the factor's entries, every ordered pair of row sides: M[i, j] on
    or below the diagonal into lval, above it into uval at its transpose's entry."""
    lval[:] = 0.0
    uval[:] = 0.0
    for p in range(len(fi)):
        t = 0.0
        for e in range(6):
            t += jl[fi[p], fsi[p], e] * wjr[fj[p], fsj[p], e]
        if where[fi[p]] >= where[fj[p]]:
            lval[slot[p]] += t
        else:
            uval[slot[p]] += t


@njit(cache=True)
def lu_factor(colptr, rowidx, rowptr, rowcol, rowpos, lval, uval):
    """M's lower entries (lval) and upper ones (uval, by transpose) into L (unit diagonal,
    lval below it) and U (its diagonal on lval's, the rest in uval) in place, left-looking
    as `factor`; False where a pivot falls under 1e-10 of its diagonal or is not finite."""
    n = len(colptr) - 1
    wl, wu = np.empty(n), np.empty(n)
    for j in range(n):
        for p in range(colptr[j], colptr[j + 1]):
            wl[rowidx[p]] = lval[p]
            wu[rowidx[p]] = uval[p]
        diagonal = abs(wl[j])
        for t in range(rowptr[j], rowptr[j + 1]):
            k, pk = rowcol[t], rowpos[t]
            ljk, ukj = lval[pk], uval[pk]
            for q in range(pk, colptr[k + 1]):
                i = rowidx[q]
                wl[i] -= lval[q] * ukj
                wu[i] -= ljk * uval[q]
        d = wl[j]
        if not (abs(d) > 1e-10 * diagonal and abs(d) < np.inf):
            return False
        lval[colptr[j]] = d
        for p in range(colptr[j] + 1, colptr[j + 1]):
            lval[p] = wl[rowidx[p]] / d
            uval[p] = wu[rowidx[p]]
    return True


@njit(cache=True)
def lu_solve(where, colptr, rowidx, lval, uval, rhs, out):
    """out = M^-1 rhs from `lu_factor`'s L and U, both in row order."""
    _substitute(where, colptr, rowidx, lval, uval, True, rhs, out)
