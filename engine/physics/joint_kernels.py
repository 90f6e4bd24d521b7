"""The joints' compiled loops (numba, cached; imported only where a world has joints):
rotation matrices, the joints' violations and Jacobian blocks, W J^T, and J W J^T built
and solved on the pattern fixed at load (engine.physics.joint_pattern: sparse Cholesky
in least-fill order, O(n) on a tree of joints, and LU on the same entries for Newton's
unsymmetric matrix).

At a ragdoll's or a chain's size numpy's cost per call is the whole bill, so these are
plain loops over joints, rows and bodies. Joint arrays are `cons`: (kind, a, b, ra, rb,
rb2, length, first), `first[k]` joint k's first stacked row (engine.physics.constraints
documents the kinds). Factors are kept as their entries (engine.physics.elimination's
shape, row r at factor position pat[WHERE][r]); `pat` is the pattern in the kernels'
form, its arrays named below (engine.physics.joint_solver._kernel_pattern).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics import sparse_factor as sf

BALL, DISTANCE = 0, 1   # engine.physics.constraints' kind codes (2: align)
OK, REGULARISED, FAILED = 0, 1, 2   # a factorisation's outcome
# `pat`'s arrays (joint_solver._kernel_pattern): each row's factor position, every ordered
# pair of row sides on one body (row, side, row, side) and its factor entry, the rows'
# bodies (R, 2), the factor's shape (engine.physics.elimination.Shape's arrays)
WHERE, FI, FSI, FJ, FSJ, SLOT, BODY, COLPTR, ROWIDX, ROWPTR, ROWCOL, ROWPOS = range(12)


@njit(cache=True)
def zero(a):
    """a (2-D) = 0, as a plain loop (numba's whole-array assignments are slow to compile)."""
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            a[i, j] = 0.0


@njit(cache=True)
def copy(src, dst):
    """dst (2-D) = src."""
    for i in range(src.shape[0]):
        for j in range(src.shape[1]):
            dst[i, j] = src[i, j]


@njit(cache=True)
def rotations(q):
    """(N, 3, 3) rotation matrices of unit quaternions [x, y, z, w] (N, 4)."""
    r = np.empty((q.shape[0], 3, 3))
    rotations_into(q, r)
    return r


@njit(cache=True)
def rotations_into(q, r):
    """r (N, 3, 3) = the rotation matrices of q (rotations, into a kept buffer)."""
    for i in range(q.shape[0]):
        x, y, z, w = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        r[i, 0, 0] = 1.0 - 2.0 * (y * y + z * z)
        r[i, 0, 1] = 2.0 * (x * y - z * w)
        r[i, 0, 2] = 2.0 * (x * z + y * w)
        r[i, 1, 0] = 2.0 * (x * y + z * w)
        r[i, 1, 1] = 1.0 - 2.0 * (x * x + z * z)
        r[i, 1, 2] = 2.0 * (y * z - x * w)
        r[i, 2, 0] = 2.0 * (x * z - y * w)
        r[i, 2, 1] = 2.0 * (y * z + x * w)
        r[i, 2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(cache=True)
def anchors(body, local, x, r, point, lever):
    """World points and lever arms R r of local anchors (K, 3) on bodies (K,) into point
    and lever (a world side's point is its anchor, and so is its lever: nothing turns it)."""
    for k in range(len(body)):
        i = body[k]
        for e in range(3):
            if i >= 0:
                lever[k, e] = r[i, e, 0] * local[k, 0] + r[i, e, 1] * local[k, 1] + r[i, e, 2] * local[k, 2]
                point[k, e] = lever[k, e] + x[i, e]
            else:
                lever[k, e] = point[k, e] = local[k, e]


@njit(cache=True)
def geometry(cons, x, r):
    """(6, K, 3): per joint its world anchors and lever arms on a and b, and the second
    perpendicular across b (an align joint's: then lever a is its axis, lever b the first;
    the sixth is scratch)."""
    g = np.empty((6, len(cons[0]), 3))
    anchors(cons[1], cons[3], x, r, g[0], g[1])
    anchors(cons[2], cons[4], x, r, g[2], g[3])
    anchors(cons[2], cons[5], x, r, g[5], g[4])
    return g


@njit(cache=True)
def violation(cons, x, r, c):
    """The stacked constraint values into c (ball 3 numbers, distance 1, align 2)."""
    kind, length, first = cons[0], cons[6], cons[7]
    g = geometry(cons, x, r)
    pa, la, pb, lb, p2 = g[0], g[1], g[2], g[3], g[4]
    for k in range(len(kind)):
        i = first[k]
        if kind[k] == BALL:
            for e in range(3):
                c[i + e] = pa[k, e] - pb[k, e]
        elif kind[k] == DISTANCE:
            d0, d1, d2 = pa[k, 0] - pb[k, 0], pa[k, 1] - pb[k, 1], pa[k, 2] - pb[k, 2]
            c[i] = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - length[k]
        else:
            c[i] = la[k, 0] * lb[k, 0] + la[k, 1] * lb[k, 1] + la[k, 2] * lb[k, 2]
            c[i + 1] = la[k, 0] * p2[k, 0] + la[k, 1] * p2[k, 1] + la[k, 2] * p2[k, 2]


@njit(cache=True)
def blocks(cons, x, r, jb):
    """The Jacobian dC/d[v, w] into jb (R, 2, 6), one 6-vector per row side: row e of a
    joint along direction d gives [d, la x d] on side a, minus [d, lb x d] on side b; an
    align row is (w_a - w_b) . (a x p)."""
    kind, first = cons[0], cons[7]
    g = geometry(cons, x, r)
    pa, la, pb, lb, p2 = g[0], g[1], g[2], g[3], g[4]
    for k in range(len(kind)):
        a0, a1, a2 = la[k, 0], la[k, 1], la[k, 2]
        b0, b1, b2 = lb[k, 0], lb[k, 1], lb[k, 2]
        if kind[k] == BALL or kind[k] == DISTANCE:
            d0, d1, d2 = pa[k, 0] - pb[k, 0], pa[k, 1] - pb[k, 1], pa[k, 2] - pb[k, 2]
            size = max(np.sqrt(d0 * d0 + d1 * d1 + d2 * d2), 1e-12)
            for e in range(3 if kind[k] == BALL else 1):
                if kind[k] == BALL:
                    d0, d1, d2 = 1.0 if e == 0 else 0.0, 1.0 if e == 1 else 0.0, 1.0 if e == 2 else 0.0
                else:
                    d0, d1, d2 = d0 / size, d1 / size, d2 / size
                i = first[k] + e
                jb[i, 0, 0], jb[i, 0, 1], jb[i, 0, 2] = d0, d1, d2
                jb[i, 1, 0], jb[i, 1, 1], jb[i, 1, 2] = -d0, -d1, -d2
                jb[i, 0, 3], jb[i, 0, 4], jb[i, 0, 5] = a1 * d2 - a2 * d1, a2 * d0 - a0 * d2, a0 * d1 - a1 * d0
                jb[i, 1, 3], jb[i, 1, 4], jb[i, 1, 5] = b2 * d1 - b1 * d2, b0 * d2 - b2 * d0, b1 * d0 - b0 * d1
        else:
            for e in range(2):
                i = first[k] + e
                if e == 1:
                    b0, b1, b2 = p2[k, 0], p2[k, 1], p2[k, 2]
                c0, c1, c2 = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
                for m in range(3):
                    jb[i, 0, m] = jb[i, 1, m] = 0.0
                jb[i, 0, 3], jb[i, 0, 4], jb[i, 0, 5] = c0, c1, c2
                jb[i, 1, 3], jb[i, 1, 4], jb[i, 1, 5] = -c0, -c1, -c2


@njit(cache=True)
def inverse_moments(inv_mass, inertia):
    """(N, 3) inverse principal moments, zero for a fixed body (and a zero moment)."""
    inv = np.zeros(inertia.shape)
    for k in range(len(inv_mass)):
        for e in range(3):
            if inv_mass[k] > 0.0 and inertia[k, e] > 0.0:
                inv[k, e] = 1.0 / inertia[k, e]
    return inv


@njit(cache=True)
def world_inverse(r, inv, inv_mass):
    """(N, 3, 3) R diag(inv) R^T from the inverse moments (inverse_moments), zero for a
    fixed body."""
    n = len(inv_mass)
    out = np.zeros((n, 3, 3))
    for k in range(n):
        if inv_mass[k] <= 0.0:
            continue
        for m in range(3):
            for i in range(3):
                for j in range(3):
                    out[k, i, j] += r[k, i, m] * inv[k, m] * r[k, j, m]
    return out


@njit(cache=True)
def inverse_inertia(r, inv_mass, inertia):
    """(N, 3, 3) world-frame inverse inertia R I^-1 R^T from the rotations r (N, 3, 3) and
    principal moments, zero for a fixed body (world_inverse of inverse_moments)."""
    return world_inverse(r, inverse_moments(inv_mass, inertia), inv_mass)


@njit(cache=True)
def weighted(body, jb, inv_mass, iw, wjb):
    """W J^T as blocks into wjb: each row side through its body's inverse mass and
    world inverse inertia (zero on the world side)."""
    for row in range(jb.shape[0]):
        for s in range(2):
            k = body[row, s]
            if k < 0:
                for e in range(6):
                    wjb[row, s, e] = 0.0
                continue
            for e in range(3):
                wjb[row, s, e] = inv_mass[k] * jb[row, s, e]
                wjb[row, s, 3 + e] = (iw[k, e, 0] * jb[row, s, 3] + iw[k, e, 1] * jb[row, s, 4]
                                      + iw[k, e, 2] * jb[row, s, 5])


@njit(cache=True)
def times(body, jb, u, out):
    """J u into out (R,) for generalised velocities u (N, 6)."""
    for row in range(jb.shape[0]):
        t = 0.0
        for s in range(2):
            k = body[row, s]
            if k >= 0:
                for e in range(6):
                    t += jb[row, s, e] * u[k, e]
        out[row] = t


@njit(cache=True)
def spread(body, wjb, lam, scale, out):
    """out (N, 6) += scale sum_r wjb[r, s] lam[r] onto each row side's body: W J^T lam."""
    for row in range(wjb.shape[0]):
        for s in range(2):
            k = body[row, s]
            if k >= 0:
                f = scale * lam[row]
                for e in range(6):
                    out[k, e] += wjb[row, s, e] * f


@njit(cache=True)
def factor(pat, jb, wjb, chol):
    """J W J^T into chol (the factor's entries, engine.physics.elimination) and factorised
    there; returns OK, or REGULARISED where a pivot fell under 1e-10 of its diagonal (a
    singular or over-constrained system: 1e-9 of the largest diagonal added), FAILED where
    even that fails (non-finite input)."""
    args = pat[FI], pat[FSI], pat[FJ], pat[FSJ], pat[SLOT], pat[WHERE], jb, wjb, chol, chol, True
    shape = pat[COLPTR], pat[ROWIDX], pat[ROWPTR], pat[ROWCOL], pat[ROWPOS], chol, chol, True
    sf.assemble(*args)
    if sf.factor(*shape):
        return OK
    sf.assemble(*args)   # the rare regularised case assembles again
    colptr = pat[COLPTR]
    big = 1e-30
    for j in range(len(colptr) - 1):
        big = max(big, abs(chol[colptr[j]]))
    for j in range(len(colptr) - 1):
        chol[colptr[j]] += 1e-9 * big + 1e-300
    return REGULARISED if sf.factor(*shape) else FAILED


@njit(cache=True)
def solve(pat, chol, rhs, out):
    """(J W J^T)^-1 rhs into out, both in row order, from `factor`'s chol."""
    sf.solve(pat[WHERE], pat[COLPTR], pat[ROWIDX], chol, rhs, out)


@njit(cache=True)
def _columns(body, where, blocks, cols, y, gather):
    """Row by row over the blocks (R, 2, 6) and columns cols (N + 1, 6, C): y (R, C, band
    order) += J cols (`gather`), else cols -= (W J^T) y."""
    for r in range(blocks.shape[0]):
        i = where[r]
        for s in range(2):
            k = body[r, s]
            if k < 0:
                continue
            for e in range(6):
                f = blocks[r, s, e]
                for c in range(cols.shape[2]):
                    if gather:
                        y[i, c] += f * cols[k, e, c]
                    else:
                        cols[k, e, c] -= f * y[i, c]


@njit(cache=True)
def project_columns(pat, jb, wjb, chol, cols):
    """cols (N + 1, 6, C), velocity changes per impulse column, onto the joints' tangent
    space in place: each column minus W J^T (J W J^T)^-1 J of it (`factor`'s chol; row N,
    the world's, left as it is). All columns at once, each loop's innermost over them."""
    body, where = pat[BODY], pat[WHERE]
    y = np.zeros((jb.shape[0], cols.shape[2]))   # J cols, then the solve, in factor order
    _columns(body, where, jb, cols, y, True)
    sf.solve_columns(pat[COLPTR], pat[ROWIDX], chol, y)
    _columns(body, where, wjb, cols, y, False)


@njit(cache=True)
def lu_factor(pat, jl, wjr, lu):
    """J_l W J_r^T (two Jacobians on one pattern: Newton's matrix once the rows have moved)
    into lu (2 nnz: L's entries, then U's) and factorised there without pivoting
    (engine.physics.sparse_factor.factor); False where a pivot is too small."""
    nnz = len(pat[ROWIDX])
    lval, uval = lu[:nnz], lu[nnz:]
    sf.assemble(pat[FI], pat[FSI], pat[FJ], pat[FSJ], pat[SLOT], pat[WHERE], jl, wjr, lval, uval, False)
    return sf.factor(pat[COLPTR], pat[ROWIDX], pat[ROWPTR], pat[ROWCOL], pat[ROWPOS], lval, uval, False)


@njit(cache=True)
def lu_solve(pat, lu, rhs, out):
    """Newton's matrix's solve from `lu_factor`'s lu, rhs and out in row order."""
    nnz = len(pat[ROWIDX])
    sf.lu_solve(pat[WHERE], pat[COLPTR], pat[ROWIDX], lu[:nnz], lu[nnz:], rhs, out)
