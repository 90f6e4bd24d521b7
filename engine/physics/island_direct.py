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
TAKE_BACK = 2        # rounds of the active set that may take dropped contacts back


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
    return factor(a, order, 0.0, block_envelope(a, order))


@njit(cache=True)
def factor(k, order, eps, first):
    """`cholesky` of k's block on the rows and columns `order` (read in place) with eps
    on its diagonal, its envelope `first` given (the caller solves with it too); the
    products inside the envelope that meet one of its zeros skipped (a tree's rows taken
    leaves first leave most of it zero: an exact skip, the same answer)."""
    n = len(order)
    low = np.zeros((n, n))
    for i in range(n):
        ki = order[i]
        for j in range(first[i], i + 1):
            acc = k[ki, order[j]] + (eps if i == j else 0.0)
            for p in range(max(first[i], first[j]), j):
                f = low[i, p]
                if f != 0.0:
                    acc -= f * low[j, p]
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
    return back(low, envelope(low), y)


@njit(cache=True)
def back(low, first, y):
    """L^-T y, L's rows starting at `first`: each unknown once found taken out of the
    rows its column reaches, read along L's rows (within their envelope)."""
    n = len(y)
    x = y.copy()
    for i in range(n - 1, -1, -1):
        x[i] /= low[i, i]
        xi = x[i]
        if xi != 0.0:
            for p in range(first[i], i):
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
def active_set(k, rhs, m, per, extra, eps):
    """lambda with (k + eps I) lambda = rhs on the active rows of m contacts in groups of
    `per` (normal first), the `extra` rows after them always active: a contact whose
    normal impulse comes out negative is dropped and the rest solved again (`pivoting`'s
    first answer). A row K is zero on (a limit's tangent rows) stays out: its impulse
    is 0."""
    return pivoting(k, rhs, m, per, extra, eps, np.inf, np.zeros(0))[0]


@njit(cache=True)
def pivoting(k, rhs, m, per, extra, eps, behind, mu):
    """`active_set`'s answer, then, where a contact it dropped approaches faster than
    its target by more than `behind`, that contact taken back and the rounds carried on
    (dropping those that pull, taking back those that approach: principal pivoting for
    the normals' complementarity) until neither is left, or TAKE_BACK rounds have taken
    some back (then only dropping, so it ends); only while every friction is inside its
    disc (mu (m,): a triple's; per 3), where the answer then holds without the passes.
    Returns both answers (the same one where nothing was taken back). Each round keeps
    the factor's rows above the first row it drops (a principal block's factor is the
    whole one's leading part), puts the rows taken back last, and factors only the rest
    again."""
    n = per * m + extra
    lam = np.zeros(n)
    rows, a, b = gathered(k, rhs, eps)
    if len(rows) == 0:
        return lam, lam
    idx = np.arange(len(rows))   # the active rows, positions in `rows`
    low = np.zeros((len(rows), len(rows)))
    start = 0                    # the factor's first row to make again
    takes = TAKE_BACK            # rounds that may take contacts back
    first = lam
    for _ in range(3 * m + 2):
        x, valid = solve_kept(a, b, idx, low, start)
        lam = np.zeros(n)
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
        if kept < len(idx):
            start = min(start, valid)
            idx = idx[:kept]
            if kept == 0:   # every row dropped: no impulses
                lam = np.zeros(n)
                break
            continue
        if takes == TAKE_BACK:
            first = lam
        if takes == 0 or (per == 3 and not in_cones(lam, m, mu)):
            break
        back = approaching(a, b, rows, idx, x, per * m, per, behind)
        if len(back) == 0:
            break
        takes -= 1
        start = min(len(idx), valid)
        idx = np.concatenate((idx, back))
    return (lam if takes == TAKE_BACK else first), lam


@njit(cache=True)
def in_cones(lam, m, mu):
    """Every contact's friction inside its disc, |lambda_t| <= mu lambda_n (with a hair
    of tolerance)."""
    for c in range(m):
        i = 3 * c
        if not np.sqrt(lam[i + 1] ** 2 + lam[i + 2] ** 2) <= mu[c] * lam[i] + 1e-12:   # NaN: outside
            return False
    return True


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
def approaching(a, b, rows, idx, x, contact_rows, per, behind):
    """The positions (in `rows`) of the rows of every contact left out of idx whose
    normal row approaches faster than its target by more than `behind` at the active
    rows' impulses x: (a x - b) < -behind."""
    cnt = len(rows)
    out = np.zeros(cnt, dtype=np.bool_)
    for q in range(len(idx)):
        out[idx[q]] = True
    back = np.empty(cnt, dtype=np.int64)
    nb = 0
    p = 0
    while p < cnt:
        i = rows[p]
        if i >= contact_rows or out[p] or i % per != 0:
            p += 1
            continue
        res = -b[p]
        for q in range(len(idx)):
            res += a[p, idx[q]] * x[q]
        end = p + 1
        while end < cnt and rows[end] < contact_rows and rows[end] // per == i // per:
            end += 1
        if res < -behind:
            for r in range(p, end):
                back[nb] = r
                nb += 1
        p = end
    return back[:nb]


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
    definite), the elimination (L, its envelope, the rows' `order`, Y = L^-1 K_jc on the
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
    low, ok = factor(k, order, eps, first)
    if not ok:
        at = np.zeros(0, dtype=np.int64)
        return ok, (low, first, order, np.zeros((extra, 0)), at, at, np.zeros(extra)), np.zeros((nc, nc)), np.zeros(nc)
    cols, lead, upto = live_columns(k, nc, order)
    y = columns(low, first, k, cols, order, upto)
    bj = np.empty(extra)
    for i in range(extra):
        bj[i] = rhs[order[i]]
    yj = forward(low, first, bj)
    schur, rc = complement(k, rhs, nc, cols, y, yj, upto)
    return ok, (low, first, order, y, cols, lead, yj), schur, rc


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
            while p < extra and k[order[p], c] == 0.0:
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
def columns(low, first, k, cols, order, upto):
    """Y = L^-1 K_jc on the sorted live columns, row by row of L; a column is zero above
    its first row, so row i computes only the upto[i] columns started by it."""
    extra, nl = len(order), len(cols)
    y = np.empty((extra, nl))
    for i in range(extra):
        for t in range(upto[i]):
            y[i, t] = k[order[i], cols[t]]
        for p in range(first[i], i):
            f = low[i, p]
            if f != 0.0:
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
    low, first, order, y, cols, lead, yj = elim
    z = yj.copy()
    for t in range(len(cols)):
        lc = lam_c[cols[t]]
        if lc != 0.0:
            for p in range(lead[t], len(z)):
                z[p] -= y[p, t] * lc
    x = back(low, first, z)
    nc = len(lam_c)
    out = np.empty(len(z))
    for i in range(len(z)):
        out[order[i] - nc] = x[i]
    return out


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
