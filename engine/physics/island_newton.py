"""The contacts' passes finished by Newton's method, compiled (numba, cached; compiled into
engine.physics.island_kernel's cached kernels: after editing, delete
`engine/physics/__pycache__/*.nb[ic]`).

On a falling ragdoll's Schur complement (the joints eliminated, the limits coupled through
them) projected Gauss-Seidel needs some 200 passes to its answer (120 left the impulses a
median 5e-7 of the largest off, up to 0.4 in a few systems where the passes cycle);
Newton's method on the same answer, the passes' fixed point, gets there in a few steps
once some passes have found which rows push and which contacts slide. The fixed point is
x = P(x + D^-1 (rhs - S x)) (D: S's diagonal; P: each normal >= 0, each contact's two
tangents scaled into the disc of mu times its normal: row_sweep's one rule), the natural
map F(x) = x - P(...) is zero there, and `newton` drives it to zero with the one
friction model unchanged: a sliding contact's friction on the disc's edge, along D^-1
times its tangent residual. Its Jacobian (`jacobian`) is factored (`lu_factor`) and kept
while the rows' states stay and each step cuts sum F^2 tenfold (SLOW; measured, a chord
step costs some eight passes, a factor some thirty), in plain loops like the rest (no
BLAS: the same bits on any machine)."""

from __future__ import annotations

import numpy as np
from numba import njit

DAMP = 1e-9   # on the Jacobian's diagonal (its rows scaled to 1 there): redundant rows (two contacts on
              # one spot) get a step, the answer is still F's zero
SLOW = 0.1    # a step that leaves more of the squared error than this makes a new factor


@njit(cache=True)
def natural(r, x, inv_d, lo, hi, bound, mu, f, state):
    """F(x) into f from the residual r = rhs - S x, and each row's state: 0 where F's
    derivative is the row's own (an impulse at its bound), 1 free (F_i = -r_i / S_ii),
    2 and 3 a sliding contact's tangents, 4 a lone friction row at mu times its normal.
    Returns sum F^2 and max |F|."""
    n = len(x)
    phi = big = 0.0
    i = 0
    while i < n:
        if bound[i] >= 0 and i + 1 < n and bound[i + 1] == bound[i]:
            z0, z1 = x[i] + r[i] * inv_d[i], x[i + 1] + r[i + 1] * inv_d[i + 1]
            rho = mu[i] * max(x[bound[i]], 0.0)
            size = np.sqrt(z0 * z0 + z1 * z1)
            if size <= rho:
                f[i], f[i + 1] = x[i] - z0, x[i + 1] - z1
                state[i] = state[i + 1] = 1
            else:
                f[i], f[i + 1] = x[i] - z0 * rho / size, x[i + 1] - z1 * rho / size
                state[i], state[i + 1] = (2, 3) if rho > 0.0 else (0, 0)
            phi += f[i] * f[i] + f[i + 1] * f[i + 1]
            big = max(big, abs(f[i]), abs(f[i + 1]))
            i += 2
            continue
        z = x[i] + r[i] * inv_d[i]
        lim = mu[i] * max(x[bound[i]], 0.0) if bound[i] >= 0 else 0.0
        p = min(max(z, -lim), lim) if bound[i] >= 0 else min(max(z, lo[i]), hi[i])
        f[i] = x[i] - p
        state[i] = 1 if p == z else (4 if bound[i] >= 0 and lim > 0.0 else 0)
        phi += f[i] * f[i]
        big = max(big, abs(f[i]))
        i += 1
    return phi, big


@njit(cache=True)
def jacobian(s, x, r, state, inv_d, bound, mu, act, pos, jac, full):
    """F's derivative at x: the na rows not in state 0 (act[:na], their place pos, -1
    for the others, which follow in act), each one's derivative along every row in full
    (na, n) and on the rows act[:na] in jac (na, na), DAMP on its diagonal. Returns na."""
    n = len(x)
    na = 0
    for i in range(n):
        pos[i] = na if state[i] != 0 else -1
        if state[i] != 0:
            act[na] = i
            na += 1
    t = na
    for i in range(n):   # then the rows at their bounds
        if state[i] == 0:
            act[t] = i
            t += 1
    for p in range(na):
        i = act[p]
        row = full[p]
        if state[i] == 1:   # F_i = -r_i / S_ii
            for j in range(n):
                row[j] = inv_d[i] * s[i, j]
        elif state[i] == 4:   # F_i = x_i -+ mu x_b
            row[:] = 0.0
            row[i] = 1.0
            row[bound[i]] -= mu[i] if x[i] + r[i] * inv_d[i] > 0.0 else -mu[i]
        else:   # F_t = x_t - mu x_b g, g = z / |z|, z = x_t + D^-1 r_t: g turns with z
            t0 = i if state[i] == 2 else i - 1
            z0, z1 = x[t0] + r[t0] * inv_d[t0], x[t0 + 1] + r[t0 + 1] * inv_d[t0 + 1]
            size = np.sqrt(z0 * z0 + z1 * z1)
            g0, g1 = z0 / size, z1 / size
            gk = g0 if i == t0 else g1
            turn = mu[i] * x[bound[i]] / size
            h0 = turn * ((1.0 if i == t0 else 0.0) - gk * g0)
            h1 = turn * ((0.0 if i == t0 else 1.0) - gk * g1)
            c0, c1 = h0 * inv_d[t0], h1 * inv_d[t0 + 1]
            for j in range(n):
                row[j] = c0 * s[t0, j] + c1 * s[t0 + 1, j]
            row[i] += 1.0
            row[t0] -= h0
            row[t0 + 1] -= h1
            row[bound[i]] -= mu[i] * gk
        row[i] += DAMP
        for q in range(na):
            jac[p, q] = row[act[q]]
    return na


@njit(cache=True)
def lu_factor(a, n, perm):
    """a's leading n x n block's LU factor in place, rows pivoted (perm); False where a
    column has no pivot. Four rows at a time take each pivot row's step (one pass over
    it instead of four; the same operations on each entry, so the same bits)."""
    for k in range(n):
        perm[k] = k
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[p, k]):
                p = i
        if a[p, k] == 0.0 or not np.isfinite(a[p, k]):
            return False
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            perm[k], perm[p] = perm[p], perm[k]
        piv = a[k, k]
        i = k + 1
        while i + 3 < n:
            f0, f1, f2, f3 = a[i, k] / piv, a[i + 1, k] / piv, a[i + 2, k] / piv, a[i + 3, k] / piv
            a[i, k], a[i + 1, k], a[i + 2, k], a[i + 3, k] = f0, f1, f2, f3
            for j in range(k + 1, n):
                akj = a[k, j]
                a[i, j] -= f0 * akj
                a[i + 1, j] -= f1 * akj
                a[i + 2, j] -= f2 * akj
                a[i + 3, j] -= f3 * akj
            i += 4
        for r in range(i, n):
            f = a[r, k] / piv
            a[r, k] = f
            for j in range(k + 1, n):
                a[r, j] -= f * a[k, j]
    return True


@njit(cache=True)
def lu_solve(a, n, perm, b, y):
    """y with A y = b from `lu_factor`'s a and perm."""
    for i in range(n):
        acc = b[perm[i]]
        for j in range(i):
            acc -= a[i, j] * y[j]
        y[i] = acc
    for i in range(n - 1, -1, -1):
        acc = y[i]
        for j in range(i + 1, n):
            acc -= a[i, j] * y[j]
        y[i] = acc / a[i, i]


@njit(cache=True)
def direction(s, f, pos, act, na, jac, perm, full, dx, sdx, b, y):
    """The step dx (and S dx into sdx) that zeroes F's linear model: the rows in state 0
    straight to their bound, the others from the factor."""
    n = len(f)
    for i in range(n):
        dx[i] = -f[i] if pos[i] < 0 else 0.0
    for p in range(na):
        acc = -f[act[p]]
        for q in range(na, n):   # act[na:]: the rows at their bounds
            j = act[q]
            acc -= full[p, j] * dx[j]
        b[p] = acc
    lu_solve(jac, na, perm, b, y)
    for p in range(na):
        dx[act[p]] = y[p]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += s[i, j] * dx[j]
        sdx[i] = acc


@njit(cache=True)
def newton(s, r, x, inv_d, lo, hi, bound, mu, tol, steps, factors):
    """x (and its residual r = rhs - S x) moved to F's zero, to max |F| < tol, in at most
    `steps` steps and `factors` factors; a step halved up to four times where the full one
    does not lower sum F^2, else taken whole. Returns whether it got there; if not, x and r
    are left at the best point found (for the passes to carry on from)."""
    n = len(x)
    vec, idx = np.empty((8, n)), np.empty((6, n), dtype=np.int64)
    f, ft, dx, sdx, xt, rt, b, y = vec[0], vec[1], vec[2], vec[3], vec[4], vec[5], vec[6], vec[7]
    state, st, kept, act, pos, perm = idx[0], idx[1], idx[2], idx[3], idx[4], idx[5]
    jac, full = np.empty((n, n)), np.empty((n, n))
    best_x, best_r = x.copy(), r.copy()
    phi, big = natural(r, x, inv_d, lo, hi, bound, mu, f, state)
    best, fresh, made, na = phi, False, 0, 0
    for _ in range(steps):
        if big < tol:
            return True
        if not (fresh and np.array_equal(state, kept)):
            if made == factors:
                break
            na = jacobian(s, x, r, state, inv_d, bound, mu, act, pos, jac, full)
            made += 1
            if not lu_factor(jac, na, perm):
                break
            kept[:], fresh = state, True
        direction(s, f, pos, act, na, jac, perm, full, dx, sdx, b, y)
        alpha = 1.0
        for trial in range(6):
            a = alpha if trial < 5 else 1.0   # none lowered it: the whole step
            for i in range(n):
                xt[i], rt[i] = x[i] + a * dx[i], r[i] - a * sdx[i]
            phit, bigt = natural(rt, xt, inv_d, lo, hi, bound, mu, ft, st)
            if phit < phi:
                break
            alpha *= 0.5
        fresh = fresh and phit <= SLOW * phi
        x[:], r[:], f[:], state[:] = xt, rt, ft, st
        phi, big = phit, bigt
        if phi < best:
            best, best_x[:], best_r[:] = phi, x, r
    if big < tol:
        return True
    x[:], r[:] = best_x, best_r
    return False
