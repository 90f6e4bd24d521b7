"""The exact islands' factors, compiled (numba, cached; engine.physics.island_kernel
compiles them into its own cached kernels, so after editing this file delete the
`engine/physics/__pycache__/*.nb[ic]` files, docs/design.md): Cholesky in plain loops
within a matrix's envelope (no BLAS threads, so the answer is the same on any machine
and thread count), and the elimination of the rows after the contacts (a ragdoll's
joints, always active): their block factored once, leaves first along the tree, and
the contacts' Schur complement made from it, so the active set (engine.physics.
island_active) iterates on a system the contacts' size instead of the whole island's,
and the joints' impulses are recovered from it (`joints_back`)."""

from __future__ import annotations

import numpy as np
from numba import njit

REGULARISE = 1e-9    # of the mean diagonal: picks the least-norm share of redundant rows


@njit(cache=True)
def envelope(a):
    """Each row's first nonzero column at or left of the diagonal: the Cholesky factor's
    rows start there too (no fill-in left of a row's envelope), so the loops below skip
    only exact zeros and give the dense loops' answer bit for bit, at a fraction of the
    cost where the rows are ordered along a chain or tree (a ragdoll's joints)."""
    return block_envelope(a, np.arange(len(a)))


@njit(cache=True)
def block_envelope(k, order):
    """`envelope` of k's block on the rows and columns `order`, read in place."""
    n = len(order)
    first = np.empty(n, dtype=np.int64)
    for i in range(n):
        j = 0
        while j < i and k[order[i], order[j]] == 0.0:
            j += 1
        first[i] = j
    return first


@njit(cache=True)
def cholesky(a):
    """The lower factor L of a = L L^T, and whether every pivot was positive (False:
    singular, indefinite or not finite), within a's envelope."""
    order = np.arange(len(a))
    low, ok, _ = factor(a, order, 0.0, block_envelope(a, order))
    return low, ok


@njit(cache=True)
def factor(k, order, eps, first):
    """`cholesky` of k's block on the rows and columns `order` (read in place) with eps
    on its diagonal, its envelope `first` given; also the factor's row pattern (`pattern`'s
    layout). Each entry's products run over its row's nonzeros found so far, so the
    envelope's zeros cost nothing (a tree's rows taken leaves first leave most of it
    zero): exact skips, the dense loops' answer bit for bit."""
    n = len(order)
    low = np.zeros((n, n))
    size = n + 1
    for i in range(n):
        size += i - first[i]
    nz = np.empty(size, dtype=np.int64)
    t = n + 1
    for i in range(n):
        nz[i] = t
        ki = order[i]
        for j in range(first[i], i + 1):
            acc = k[ki, order[j]] + (eps if i == j else 0.0)
            for q in range(nz[i], t):
                p = nz[q]
                acc -= low[i, p] * low[j, p]
            if i == j:
                if not acc > 0.0:   # also NaN
                    nz[i + 1:] = t
                    return low, False, nz[:t]
                low[i, i] = np.sqrt(acc)
            elif acc != 0.0:   # an entry the envelope holds but the tree does not: no division
                v = acc / low[j, j]
                low[i, j] = v
                if v != 0.0:
                    nz[t] = j
                    t += 1
    nz[n] = t
    return low, True, nz[:t]


@njit(cache=True)
def pattern(low):
    """A lower factor's row pattern: nz[i]:nz[i + 1] index the columns of row i's
    nonzeros left of the diagonal, stored in nz after its n + 1 starts."""
    n = len(low)
    size = n + 1
    for i in range(n):
        for j in range(i):
            if low[i, j] != 0.0:
                size += 1
    nz = np.empty(size, dtype=np.int64)
    t = n + 1
    for i in range(n):
        nz[i] = t
        for j in range(i):
            if low[i, j] != 0.0:
                nz[t] = j
                t += 1
    nz[n] = t
    return nz


@njit(cache=True)
def forward(low, first, b):
    """L^-1 b, L's rows starting at `first` (envelope) and b's leading zeros skipped:
    exact zeros, so the dense loop's answer bit for bit."""
    n = len(b)
    y = np.zeros(n)
    start = 0
    while start < n and b[start] == 0.0:
        start += 1
    for i in range(start, n):
        acc = b[i]
        for p in range(max(start, first[i]), i):
            acc -= low[i, p] * y[p]
        y[i] = acc / low[i, i]
    return y


@njit(cache=True)
def backward(low, y):
    """L^-T y."""
    return back(low, pattern(low), y)


@njit(cache=True)
def back(low, nz, y):
    """L^-T y, L's nonzeros in `pattern`'s layout: each unknown once found taken out of
    the rows its column reaches, read along L's rows."""
    n = len(y)
    x = y.copy()
    for i in range(n - 1, -1, -1):
        x[i] /= low[i, i]
        xi = x[i]
        if xi != 0.0:
            for q in range(nz[i], nz[i + 1]):
                p = nz[q]
                x[p] -= low[i, p] * xi
    return x


@njit(cache=True)
def solve_spd(a, b):
    """a x = b for a symmetric positive definite; where a pivot is not positive (rows
    so redundant that rounding beats the regularisation) the diagonal is raised by
    1e-6, then 1e-3 and 1 of its mean and the factor tried again (the last is a heavy
    damping, not the exact answer); a matrix or rhs that is not finite and cannot be
    factored gets no impulses (zeros; a finite matrix with a non-finite rhs gives
    non-finite impulses). Either way the step's finite check names a body gone bad."""
    n = len(b)
    low, ok = cholesky(a)
    if ok:
        return backward(low, forward(low, envelope(a), b))
    mean = 0.0
    for i in range(n):
        mean += abs(a[i, i]) / n
    finite = np.isfinite(mean)
    for i in range(n):
        finite = finite and np.isfinite(b[i])
    if finite and mean > 0.0:
        for shift in (1e-6, 1e-3, 1.0):
            raised = a.copy()
            for i in range(n):
                raised[i, i] += shift * mean
            low, ok = cholesky(raised)
            if ok:
                return backward(low, forward(low, envelope(raised), b))
    return np.zeros(n)


@njit(cache=True)
def regularisation(k):
    """REGULARISE of K's mean diagonal: the shift added to every pivot."""
    n = len(k)
    trace = 0.0
    for i in range(n):
        trace += k[i, i]
    return REGULARISE * max(trace / max(n, 1), 1e-30)


@njit(cache=True)
def eliminate(k, rhs, nc, eps):
    """The rows after the first nc (joints: always active) eliminated from K lambda = rhs.
    Returns ok (False where their block with eps on its diagonal is not positive
    definite), the elimination (L, its row `pattern`, the rows' `order`, Y = L^-1 K_jc on the
    live contact columns `cols` with each one's first row, y_j = L^-1 rhs_j: what
    `joints_back` recovers the joints' impulses from) and the first nc rows' Schur
    complement S = K_cc - Y^T Y with its right-hand side rhs_c - Y^T y_j: the contacts'
    system with the joints' impulses exactly in it.

    The joints' rows are factored in reverse (`order`): listed parents first (a ragdoll's
    tree), reversed they run leaves first, the order a tree's rows factor in without
    fill-in and in which a contact's column L^-1 K_jc fills only the rows from its body
    to the root. The contact rows K is zero on (a limit's tangents) stay out of the
    solves (zero in S); the others' columns are solved together, sorted by their first
    joint row so each row of L meets only the columns already started."""
    extra = len(rhs) - nc
    order = np.empty(extra, dtype=np.int64)
    for i in range(extra):
        order[i] = nc + extra - 1 - i
    first = block_envelope(k, order)
    low, ok, nz = factor(k, order, eps, first)
    if not ok:
        at = np.zeros(0, dtype=np.int64)
        return ok, (low, nz, order, np.zeros((extra, 0)), at, at, np.zeros(extra)), np.zeros((nc, nc)), np.zeros(nc)
    cols, lead, upto = live_columns(k, nc, order)
    y = columns(low, nz, k, cols, order, upto)
    bj = np.empty(extra)
    for i in range(extra):
        bj[i] = rhs[order[i]]
    yj = forward(low, first, bj)
    schur, rc = complement(k, rhs, nc, cols, y, yj, upto)
    return ok, (low, nz, order, y, cols, lead, yj), schur, rc


@njit(cache=True)
def live_columns(k, nc, order):
    """The contact rows K is not zero on, sorted by their column's first joint row (in
    `order`): the rows (nl,), each one's first (nl,), and per joint row how many of the
    sorted columns have started by it (extra,)."""
    extra = len(order)
    lead = np.empty(nc, dtype=np.int64)
    live = np.empty(nc, dtype=np.int64)
    nl = 0
    for c in range(nc):
        if k[c, c] != 0.0:
            p = 0
            while p < extra and k[c, order[p]] == 0.0:   # K symmetric to the bit (delassus): along row c
                p += 1
            live[nl], lead[nl] = c, p
            nl += 1
    by = np.argsort(lead[:nl], kind="mergesort")
    cols, first = live[:nl][by], lead[:nl][by]
    upto = np.empty(extra, dtype=np.int64)
    t = 0
    for i in range(extra):
        while t < nl and first[t] <= i:
            t += 1
        upto[i] = t
    return cols, first, upto


@njit(cache=True)
def columns(low, nz, k, cols, order, upto):
    """Y = L^-1 K_jc on the sorted live columns, row by row of L; a column is zero above
    its first row, so row i computes only the upto[i] columns started by it."""
    extra, nl = len(order), len(cols)
    y = np.empty((extra, nl))
    for i in range(extra):
        for t in range(upto[i]):
            y[i, t] = k[order[i], cols[t]]
        for q in range(nz[i], nz[i + 1]):
            p = nz[q]
            f = low[i, p]
            for t in range(upto[p]):
                y[i, t] -= f * y[p, t]
        d = low[i, i]
        for t in range(upto[i]):
            y[i, t] /= d
    return y


@njit(cache=True)
def complement(k, rhs, nc, cols, y, yj, upto):
    """S = K_cc - Y^T Y and rc = rhs_c - Y^T y_j on the live rows (nc, nc and nc: zero,
    and rhs_c, on the rows left out), the lower half summed and mirrored."""
    nl, extra = len(cols), len(yj)
    sub = np.empty((nl, nl))
    rl = np.empty(nl)
    for a in range(nl):
        rl[a] = rhs[cols[a]]
        for b in range(a + 1):
            sub[a, b] = k[cols[a], cols[b]]
    for p in range(extra):
        for a in range(upto[p]):
            ya = y[p, a]
            if ya != 0.0:
                rl[a] -= ya * yj[p]
                for b in range(a + 1):
                    sub[a, b] -= ya * y[p, b]
    schur = np.zeros((nc, nc))
    rc = rhs[:nc].copy()
    for a in range(nl):
        ca = cols[a]
        rc[ca] = rl[a]
        for b in range(a + 1):
            schur[ca, cols[b]] = schur[cols[b], ca] = sub[a, b]
    return schur, rc


@njit(cache=True)
def joints_back(elim, lam_c):
    """The joints' impulses (in their rows' order) L^-T (y_j - Y lambda_c) for the
    contacts' lambda_c, from `eliminate`'s elimination."""
    low, nz, order, y, cols, lead, yj = elim
    z = yj.copy()
    for t in range(len(cols)):
        lc = lam_c[cols[t]]
        if lc != 0.0:
            for p in range(lead[t], len(z)):
                z[p] -= y[p, t] * lc
    x = back(low, nz, z)
    nc = len(lam_c)
    out = np.empty(len(z))
    for i in range(len(z)):
        out[order[i] - nc] = x[i]
    return out
