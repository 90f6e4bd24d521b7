"""A direct island's motors (numba, cached; engine.physics.coupled_kernel calls them): the
motors' rows (engine.physics.motor_kernel.prepared: angular, soft, each impulse within
+-max_torque h) that the island takes into its one system beside its joints' rows,
placed next to the rows of the joint on the same two bodies (so the joints' block still
factors leaves first, as a tree), and the torque bounds kept by an outer active set
around the island's solve (island_kernel.impulses): a row whose impulse passes its bound
is held there, its impulse applied, and the rest solved again.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.island_kernel import change, impulses, speeds

ROUNDS = 4   # the outer active set's solves at most after the first: each holds every motor row then past
             # its bound at the bound and lets go of a held one that would push less


@njit(cache=True)
def covered(mb, where, inv_mass):
    """Which motor rows (bodies mb (R, 2), -1 the world) the island of `where` (each scene
    body's index in it, -1 outside) takes: each side in the island, the world or fixed,
    and at least one side in it."""
    out = np.zeros(len(mb), dtype=np.bool_)
    for r in range(len(mb)):
        inside, whole = False, True
        for s in range(2):
            g = mb[r, s]
            if g < 0 or inv_mass[g] == 0.0:
                continue
            if where[g] >= 0:
                inside = True
            else:
                whole = False
        out[r] = inside and whole
    return out


@njit(cache=True)
def next_to(r, mb, a, b):
    """Motor row r joins the same two bodies as a joint on a, b (either way round)."""
    return (mb[r, 0] == a and mb[r, 1] == b) or (mb[r, 0] == b and mb[r, 1] == a)


@njit(cache=True)
def side_of(g, where, n_b):
    """A scene body's side in the island's rows: its index there, else the padded world."""
    return where[g] if g >= 0 and where[g] >= 0 else n_b


@njit(cache=True)
def into_system(k, target, took, m_row, first, soft, m_target, m_hi, cols, ids):
    """The motor rows `took` into the island's system, in place: each one's compliance
    `soft` on K's diagonal and its target at its row (m_row: its place among the rows
    after the `first` (the contacts' and limits'), made its row in the system here).
    Returns every row's impulse bound (inf but the motors') and compliance (0 but the
    motors'), and the taken rows' linear responses through the joints on the island's
    bodies `ids` (N, 3, R: `cols` of motor_kernel.prepared), which the drift leaves out."""
    hi = np.full(len(target), np.inf)
    row_soft = np.zeros(len(target))
    at = np.flatnonzero(took)
    resp = np.zeros((len(ids), 3, len(at)))
    for t in range(len(at)):
        r = at[t]
        i = first + m_row[r]
        k[i, i] += soft[r]
        target[i], hi[i], row_soft[i] = m_target[r], m_hi[r], soft[r]
        m_row[r] = i
        for g in range(len(ids)):
            for e in range(3):
                resp[g, e, t] = cols[ids[g], e, r]
    return hi, row_soft, resp


@njit(cache=True)
def bounded(body, jac, wjt, k, target, u, m, mu, warm, iterations, warm_iterations, tol, hi, soft):
    """island_kernel.impulses with each row kept within +-hi (inf but the motors' rows;
    `soft`: their compliance, 0 elsewhere) by an outer active set: a row whose impulse
    passes its bound is held at it, its impulse applied to u and the row taken out of the
    system; a held row whose speed then shows it would push less (target - J u - soft
    lambda of the other sign) is let go; the rest solved again from there, until nothing
    changes or ROUNDS solves more. A row still past its bound after them is clamped to it,
    the excess taken back from the velocities. Returns lambda (every row), the velocity
    change, the last solve's elimination and the rows' sides and K it was made on (the
    push-out's system: a held motor row is not in it)."""
    lam, du, elim = impulses(body, jac, wjt, k, target, u, m, mu, warm, iterations, warm_iterations, tol)
    rows = np.flatnonzero(hi < np.inf)
    s_body, s_wjt, s_k = body, wjt, k
    if not len(rows):
        return lam, du, elim, s_body, s_wjt, s_k
    n = len(target)
    held = np.zeros(n, dtype=np.bool_)
    at = np.zeros(n)
    for _ in range(ROUNDS):
        changed = False
        speed = speeds(body, jac, u + du)
        for i in rows:
            if held[i]:
                push = target[i] - speed[i] - soft[i] * at[i]   # > 0: the row would push further up
                if (at[i] > 0.0 and push < 0.0) or (at[i] < 0.0 and push > 0.0):
                    held[i], changed = False, True
            elif abs(lam[i]) > hi[i]:
                held[i], changed = True, True
                at[i] = hi[i] if lam[i] > 0.0 else -hi[i]
        if not changed:
            break
        keep = np.flatnonzero(~held)
        fixed = np.zeros(n)
        for i in rows:
            if held[i]:
                fixed[i] = at[i]
        u_held = u + change(body, wjt, fixed, len(u))
        s_k = np.empty((len(keep), len(keep)))
        for p in range(len(keep)):
            for q in range(len(keep)):
                s_k[p, q] = k[keep[p], keep[q]]
        s_body, s_wjt = body[keep], wjt[keep]
        part, du_part, elim = impulses(s_body, jac[keep], s_wjt, s_k, target[keep], u_held, m, mu, np.zeros(0),
                                       iterations, warm_iterations, tol)
        lam = fixed
        for p in range(len(keep)):
            lam[keep[p]] = part[p]
        du = u_held - u + du_part
    excess = np.zeros(n)
    over = False
    for i in rows:
        if abs(lam[i]) > hi[i]:
            bound = hi[i] if lam[i] > 0.0 else -hi[i]
            excess[i], lam[i], over = bound - lam[i], bound, True
    if over:
        du = du + change(body, wjt, excess, len(u))
    return lam, du, elim, s_body, s_wjt, s_k
