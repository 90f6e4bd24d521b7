"""The exact islands' direct solve, compiled (numba, cached; engine.physics.island_kernel
compiles it into its own cached kernels, so after editing this file delete the
`engine/physics/__pycache__/island_kernel.*.nb[ic]` files, docs/design.md): K lambda = rhs with an
active set for contacts that would pull, by Cholesky in plain loops (no BLAS threads,
so the answer is the same on any machine and thread count). Where the rows after the
contacts (a ragdoll's joints) are always active, their block is factored once and the
active set iterates on the contacts' Schur complement only: the same answer, for the
price of a system the contacts' size instead of the whole island's each time round."""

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
    n = len(a)
    first = np.empty(n, dtype=np.int64)
    for i in range(n):
        j = 0
        while j < i and a[i, j] == 0.0:
            j += 1
        first[i] = j
    return first


@njit(cache=True)
def cholesky(a):
    """The lower factor L of a = L L^T, and whether every pivot was positive (False:
    singular, indefinite or not finite), within a's envelope."""
    n = len(a)
    low = np.zeros((n, n))
    first = envelope(a)
    for i in range(n):
        for j in range(first[i], i + 1):
            acc = a[i, j]
            for p in range(max(first[i], first[j]), j):
                acc -= low[i, p] * low[j, p]
            if i == j:
                if not acc > 0.0:   # also NaN
                    return low, False
                low[i, i] = np.sqrt(acc)
            else:
                low[i, j] = acc / low[j, j]
    return low, True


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
    n = len(y)
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        acc = y[i]
        for p in range(i + 1, n):
            if low[p, i] != 0.0:
                acc -= low[p, i] * x[p]
        x[i] = acc / low[i, i]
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
def active_set(k, rhs, m, per, extra, eps):
    """lambda with (k + eps I) lambda = rhs on the active rows of m contacts in groups of
    `per` (normal first), the `extra` rows after them always active: a contact whose
    normal impulse comes out negative is dropped and the rest solved again. A row K is
    zero on (a limit's tangent rows) stays out: its impulse is 0, the others' the same
    to the bit (its eps pivot never meets them)."""
    n = per * m + extra
    lam = np.zeros(n)
    active = np.ones(m, dtype=np.bool_)
    for _ in range(m + 1):
        idx = np.empty(n, dtype=np.int64)
        cnt = 0
        for i in range(n):
            if (i >= per * m or active[i // per]) and k[i, i] != 0.0:
                idx[cnt] = i
                cnt += 1
        lam[:] = 0.0
        if cnt == 0:
            break
        sub = np.empty((cnt, cnt))
        b = np.empty(cnt)
        for p in range(cnt):
            b[p] = rhs[idx[p]]
            for q in range(cnt):
                sub[p, q] = k[idx[p], idx[q]]
            sub[p, p] += eps
        x = solve_spd(sub, b)
        for p in range(cnt):
            lam[idx[p]] = x[p]
        pulling = False
        for c in range(m):
            if active[c] and lam[per * c] < 0.0:
                active[c] = False
                pulling = True
        if not pulling:
            break
    return lam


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
    """The rows after the first nc (joints: always active) eliminated from K lambda = rhs:
    their block's factor L (with eps on its diagonal; ok False where it is not positive
    definite), X^T = (L^-1 K_jc)^T a contact row at a time with each row's leading
    zeros' count `lead`, y_j = L^-1 rhs_j, and the first nc rows' Schur complement S =
    K_cc - X^T X and right-hand side rhs_c - X^T y_j: the contacts' system with the joints'
    impulses exactly in it (recovered by `joints_back`)."""
    extra = len(rhs) - nc
    kjj = k[nc:, nc:].copy()
    for i in range(extra):
        kjj[i, i] += eps
    low, ok = cholesky(kjj)
    xt = np.zeros((nc, extra))
    lead = np.full(nc, extra, dtype=np.int64)
    schur = np.zeros((nc, nc))
    rc = np.zeros(nc)
    if not ok:
        return ok, low, xt, lead, rhs[nc:].copy(), schur, rc
    first = envelope(kjj)
    for c in range(nc):              # (L^-1 K_jc)^T, a contact row's column at a time, zero before lead[c]
        xt[c] = forward(low, first, np.ascontiguousarray(k[nc:, c]))
        p = 0
        while p < extra and xt[c, p] == 0.0:
            p += 1
        lead[c] = p
    yj = forward(low, first, np.ascontiguousarray(rhs[nc:]))
    for i in range(nc):
        acc = rhs[i]
        for p in range(lead[i], extra):
            acc -= xt[i, p] * yj[p]
        rc[i] = acc
        for j in range(i + 1):
            acc = k[i, j]
            for p in range(max(lead[i], lead[j]), extra):
                acc -= xt[i, p] * xt[j, p]
            schur[i, j] = schur[j, i] = acc
    return ok, low, xt, lead, yj, schur, rc


@njit(cache=True)
def joints_back(low, xt, lead, yj, lam_c):
    """The joints' impulses L^-T (y_j - X lambda_c) for the contacts' lambda_c (eliminate's
    pieces)."""
    y = yj.copy()
    for c in range(len(lam_c)):
        if lam_c[c] != 0.0:
            for p in range(lead[c], len(y)):
                y[p] -= xt[c, p] * lam_c[c]
    return backward(low, y)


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
    ok, low, xt, lead, yj, schur, rc = eliminate(k, rhs, nc, eps)
    if not ok:   # the joints' block alone not positive definite: the whole system's active set
        return active_set(k, rhs, m, per, extra, eps)
    lam = np.zeros(nc + extra)
    lam[:nc] = active_set(schur, rc, m, per, 0, eps)
    lam[nc:] = joints_back(low, xt, lead, yj, lam[:nc])
    return lam
