"""The joints' compiled loops (numba, cached; imported only where a world has joints):
rotation matrices, the joints' violations and Jacobian blocks, W J^T, and J W J^T built
and solved on the band pattern fixed at load (engine.physics.band_system: banded
Cholesky, and banded LU with partial pivoting for Newton's unsymmetric matrix).

At a ragdoll's or a chain's size numpy's cost per call is the whole bill, so these are
plain loops over joints, rows and bodies. Joint arrays are `cons`: (kind, a, b, ra, rb,
rb2, length, first), `first[k]` joint k's first stacked row (engine.physics.constraints
documents the kinds). Band storage is LAPACK's lower form, ab[i - j, j] = A[i, j], in
band order (row r at position where[r]).
"""

from __future__ import annotations

import numpy as np
from numba import njit

BALL, DISTANCE = 0, 1   # engine.physics.constraints' kind codes (2: align)
OK, REGULARISED, FAILED = 0, 1, 2   # a factorisation's outcome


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
    n = q.shape[0]
    r = np.empty((n, 3, 3))
    for i in range(n):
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
    return r


@njit(cache=True, inline="always")
def _turn(r, body, v, k, out):
    """out = R[body] v[k] (v[k] itself for the world, body < 0); rows by index, not as
    views (a view costs a reference count)."""
    if body < 0:
        for i in range(3):
            out[i] = v[k, i]
        return
    for i in range(3):
        out[i] = r[body, i, 0] * v[k, 0] + r[body, i, 1] * v[k, 1] + r[body, i, 2] * v[k, 2]


@njit(cache=True, inline="always")
def _anchor(x, r, body, local, k, point, lever):
    """The world point and lever arm R r of local anchor local[k] (a world side's is its
    point)."""
    _turn(r, body, local, k, lever)
    for i in range(3):
        point[i] = lever[i] + (x[body, i] if body >= 0 else 0.0)


@njit(cache=True, inline="always")
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True, inline="always")
def _ends(cons, x, r, k, pa, la, pb, lb, p2):
    """Joint k's world anchors and lever arms on both sides; for an align joint, la is
    its axis on a and lb, p2 the two perpendiculars across b."""
    kind, a, b, ra, rb, rb2 = cons[0], cons[1], cons[2], cons[3], cons[4], cons[5]
    _anchor(x, r, a[k], ra, k, pa, la)
    _anchor(x, r, b[k], rb, k, pb, lb)
    if kind[k] != BALL and kind[k] != DISTANCE:
        _turn(r, b[k], rb2, k, p2)


@njit(cache=True)
def violation(cons, x, r, c):
    """The stacked constraint values into c (ball 3 numbers, distance 1, align 2)."""
    kind, length, first = cons[0], cons[6], cons[7]
    pa, la, pb, lb, p2 = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for k in range(len(kind)):
        i = first[k]
        _ends(cons, x, r, k, pa, la, pb, lb, p2)
        if kind[k] == BALL:
            for e in range(3):
                c[i + e] = pa[e] - pb[e]
        elif kind[k] == DISTANCE:
            d0, d1, d2 = pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]
            c[i] = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - length[k]
        else:
            c[i] = la[0] * lb[0] + la[1] * lb[1] + la[2] * lb[2]
            c[i + 1] = la[0] * p2[0] + la[1] * p2[1] + la[2] * p2[2]


@njit(cache=True, inline="always")
def _row(jb, i, d, la, lb, tmp):
    """Row i along direction d: [d, la x d] on side a, minus [d, lb x d] on side b."""
    _cross(la, d, tmp)
    for e in range(3):
        jb[i, 0, e] = d[e]
        jb[i, 1, e] = -d[e]
        jb[i, 0, 3 + e] = tmp[e]
    _cross(lb, d, tmp)
    for e in range(3):
        jb[i, 1, 3 + e] = -tmp[e]


@njit(cache=True)
def blocks(cons, x, r, jb):
    """The Jacobian dC/d[v, w] into jb (R, 2, 6), one 6-vector per row side; an align
    row is (w_a - w_b) . (a x p)."""
    kind, first = cons[0], cons[7]
    pa, la, pb, lb = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    d, tmp, p2 = np.empty(3), np.empty(3), np.empty(3)
    for k in range(len(kind)):
        i = first[k]
        _ends(cons, x, r, k, pa, la, pb, lb, p2)
        if kind[k] == BALL:
            for e in range(3):
                for m in range(3):
                    d[m] = 1.0 if m == e else 0.0
                _row(jb, i + e, d, la, lb, tmp)
        elif kind[k] == DISTANCE:
            for e in range(3):
                d[e] = pa[e] - pb[e]
            size = max(np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), 1e-12)
            for e in range(3):
                d[e] /= size
            _row(jb, i, d, la, lb, tmp)
        else:
            _align_row(jb, i, la, lb, tmp)
            _align_row(jb, i + 1, la, p2, tmp)


@njit(cache=True, inline="always")
def _align_row(jb, i, axis, p, tmp):
    """Row i of an align joint: (w_a - w_b) . (axis x p)."""
    _cross(axis, p, tmp)
    for e in range(3):
        jb[i, 0, e] = 0.0
        jb[i, 1, e] = 0.0
        jb[i, 0, 3 + e] = tmp[e]
        jb[i, 1, 3 + e] = -tmp[e]


@njit(cache=True)
def inv_inertia_world(r, inertia, inv_mass):
    """(N, 3, 3) R I^-1 R^T, zero for a fixed body (and along a zero moment)."""
    n = len(inv_mass)
    out = np.zeros((n, 3, 3))
    for k in range(n):
        if inv_mass[k] <= 0.0:
            continue
        for m in range(3):
            inv = 1.0 / inertia[k, m] if inertia[k, m] > 0.0 else 0.0
            for i in range(3):
                for j in range(3):
                    out[k, i, j] += r[k, i, m] * inv * r[k, j, m]
    return out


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
def _cholesky(ab, band):
    """In place banded Cholesky of the lower band ab; False where a pivot is not positive."""
    n = ab.shape[1]
    for j in range(n):
        s = ab[0, j]
        for k in range(max(0, j - band), j):
            s -= ab[j - k, k] * ab[j - k, k]
        if not s > 0.0:
            return False
        d = np.sqrt(s)
        ab[0, j] = d
        for i in range(j + 1, min(n, j + band + 1)):
            t = ab[i - j, j]
            for k in range(max(0, i - band), j):
                t -= ab[i - k, k] * ab[j - k, k]
            ab[i - j, j] = t / d
    return True


@njit(cache=True, inline="always")
def _assemble(ri, si, rj, sj, where, jl, wjr, out, band):
    """J_l W J_r^T's products, pair by pair (ri side si with rj side sj), into out: the
    lower band ab[i - j, j] with band < 0, else row i's columns from i - band."""
    zero(out)
    for p in range(len(ri)):
        t = 0.0
        for e in range(6):
            t += jl[ri[p], si[p], e] * wjr[rj[p], sj[p], e]
        i, j = where[ri[p]], where[rj[p]]
        if band < 0:
            out[i - j, j] += t
        else:
            out[i, j - i + band] += t


@njit(cache=True)
def factor(pat, jb, wjb, chol):
    """J W J^T into chol (band + 1, R) and factorised there; returns OK, or REGULARISED
    where a pivot fell under 1e-10 of its diagonal (a singular or over-constrained
    system: 1e-9 of the largest diagonal added), FAILED where even that fails (non-finite
    input)."""
    ri, si, rj, sj, where, band = pat[0], pat[1], pat[2], pat[3], pat[4], pat[5][0]
    _assemble(ri, si, rj, sj, where, jb, wjb, chol, -1)
    kept = np.empty_like(chol)
    copy(chol, kept)
    good = _cholesky(chol, band)
    if good:
        for j in range(chol.shape[1]):
            if not chol[0, j] * chol[0, j] > 1e-10 * max(kept[0, j], 1e-300):
                good = False
                break
    if good:
        return OK
    copy(kept, chol)
    big = 1e-30
    for j in range(chol.shape[1]):
        big = max(big, abs(kept[0, j]))
    for j in range(chol.shape[1]):
        chol[0, j] += 1e-9 * big + 1e-300
    return REGULARISED if _cholesky(chol, band) else FAILED


@njit(cache=True, inline="always")
def _to_band(where, rhs):
    """rhs (row order) in band order, a new array."""
    y = np.empty(len(rhs))
    for r in range(len(rhs)):
        y[where[r]] = rhs[r]
    return y


@njit(cache=True, inline="always")
def _from_band(where, y, out):
    """out (row order) = y (band order)."""
    for r in range(len(y)):
        out[r] = y[where[r]]


@njit(cache=True)
def solve(pat, chol, rhs, out):
    """(J W J^T)^-1 rhs into out, both in row order, from `factor`'s chol."""
    where, band = pat[4], pat[5][0]
    n = len(rhs)
    y = _to_band(where, rhs)
    for i in range(n):
        s = y[i]
        for k in range(max(0, i - band), i):
            s -= chol[i - k, k] * y[k]
        y[i] = s / chol[0, i]
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, min(n, i + band + 1)):
            s -= chol[k - i, i] * y[k]
        y[i] = s / chol[0, i]
    _from_band(where, y, out)


@njit(cache=True)
def lu_factor(pat, jl, wjr, lu, piv):
    """J_l W J_r^T (two Jacobians on one pattern: Newton's matrix once the rows have moved)
    into lu (R, 3 band + 1), row i holding columns i - band on, and factorised there with
    partial pivoting (piv: the row swapped in at each step); False where it is singular."""
    fi, fsi, fj, fsj, where, band = pat[6], pat[7], pat[8], pat[9], pat[4], pat[5][0]
    n = lu.shape[0]
    _assemble(fi, fsi, fj, fsj, where, jl, wjr, lu, band)
    for k in range(n):
        p, big = k, abs(lu[k, band])
        for i in range(k + 1, min(n, k + band + 1)):
            if abs(lu[i, k - i + band]) > big:
                p, big = i, abs(lu[i, k - i + band])
        piv[k] = p
        last = min(n, k + 2 * band + 1)
        if p != k:
            for c in range(k, last):
                t = lu[k, c - k + band]
                lu[k, c - k + band] = lu[p, c - p + band]
                lu[p, c - p + band] = t
        d = lu[k, band]
        if d == 0.0 or not np.isfinite(d):
            return False
        for i in range(k + 1, min(n, k + band + 1)):
            f = lu[i, k - i + band] / d
            lu[i, k - i + band] = f
            if f != 0.0:
                for c in range(k + 1, last):
                    lu[i, c - i + band] -= f * lu[k, c - k + band]
    return True


@njit(cache=True)
def lu_solve(pat, lu, piv, rhs, out):
    """Newton's matrix's solve from `lu_factor`, rhs and out in row order."""
    where, band = pat[4], pat[5][0]
    n = len(rhs)
    y = _to_band(where, rhs)
    for k in range(n):
        p = piv[k]
        if p != k:
            y[k], y[p] = y[p], y[k]
        for i in range(k + 1, min(n, k + band + 1)):
            y[i] -= lu[i, k - i + band] * y[k]
    for k in range(n - 1, -1, -1):
        s = y[k]
        for c in range(k + 1, min(n, k + 2 * band + 1)):
            s -= lu[k, c - k + band] * y[c]
        y[k] = s / lu[k, band]
    _from_band(where, y, out)
