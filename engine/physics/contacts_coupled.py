"""Contacts, limits and joints in one system, for an island with many joints and limits
pulling on each other (a ragdoll), where alternating the contact solve with the
joints' projection (engine.physics.contacts_exact) converges slowly.

The joints' velocity rows (J u = 0) join the contacts' and limits' rows in one dense
system (J W J^T) lambda = rhs over the island's bodies, solved directly: the joints'
impulses free, contacts that would pull dropped (an active set). Where that answer
leaves a friction disc (|lambda_t| <= mu lambda_n, the one friction model) or a dropped
contact approaching, the one solver's bounded Gauss-Seidel (engine.physics.solver)
takes over on the same matrix, from the direct answer clipped. The push-out (split
impulses) holds the joints' rows at 0 the same way, so it does not pull the joints
apart.
"""

from __future__ import annotations

import numpy as np

ITERATIONS = 200   # Gauss-Seidel passes at most, where the direct answer slides or leaves a row behind


def system(jac: np.ndarray, wjt: np.ndarray, joint_rows, inv_m: np.ndarray, inv_i: np.ndarray, n_b: int):
    """(J, W J^T, J W J^T, joint rows): the contacts' and limits' rows (`jac`, `wjt`,
    dense) with the joints' (`joint_rows`: blocks (R, 2, 6) and bodies (R, 2), -1 the
    world, padded as body n_b) after them."""
    jb, body = joint_rows
    r = len(jb)
    side = np.where(body < 0, n_b, body)
    jj = np.zeros((r, 6 * (n_b + 1)))
    wj = np.zeros((6 * (n_b + 1), r))
    w = np.empty_like(jb)
    w[..., :3] = inv_m[side][..., None] * jb[..., :3]
    w[..., 3:] = np.einsum("rsij,rsj->rsi", inv_i[side], jb[..., 3:])
    rows = np.arange(r)[:, None]
    for s in (0, 1):   # a row's two sides are never the same body: plain assignment, no add.at
        cols = 6 * side[:, s, None] + np.arange(6)
        jj[rows, cols] = jb[:, s]
        wj[cols, rows] = w[:, s]
    jfull, wfull = np.concatenate([jac, jj]), np.concatenate([wjt, wj], axis=1)
    return jfull, wfull, jfull @ wfull, r


def impulses(coupled, target: np.ndarray, u: np.ndarray, m: int, mu: np.ndarray) -> np.ndarray:
    """The impulses (3 m contact and limit rows, then the joints') that bring the rows to
    `target` (the joints to 0) from velocities u, friction within mu (per row triple): the direct
    solve (engine.physics.direct_solve.direct) where it is inside every friction
    pyramid and leaves no dropped row approaching faster than its target; else
    projected Gauss-Seidel on the same matrix, started from it (clipped): engine.physics.solver's bounded rows."""
    from engine.physics.direct_solve import direct, in_cones

    jfull, _, kfull, extra = coupled
    rhs = np.concatenate([target, np.zeros(extra)]) - jfull @ u
    lam = direct(kfull, rhs, m, extra=extra)
    normal = np.arange(0, 3 * m, 3)
    tol = 1e-9 + 1e-9 * float(np.abs(rhs).max())
    behind = (lam[normal] <= 0.0) & (kfull[normal] @ lam - rhs[normal] < -tol)
    if in_cones(lam[:3 * m], mu) and not behind.any():
        return lam
    from engine.physics.solver import bounded, threes

    lam = bounded(kfull, rhs, *threes(m, extra, mu), lam=lam, iterations=ITERATIONS, iterate=True)
    return lam


def push(coupled, bias: np.ndarray, m: int) -> np.ndarray:
    """Split impulses: pseudo-velocities (N + 1, 6) that move each contact's (and
    limit's) normal row by `bias` (the joints' rows held at 0)."""
    from engine.physics.direct_solve import direct

    _, wfull, kfull, extra = coupled
    rows = np.concatenate([np.arange(0, 3 * m, 3), 3 * m + np.arange(extra)])
    p = direct(kfull[np.ix_(rows, rows)], np.concatenate([bias, np.zeros(extra)]), m, normal_only=True, extra=extra)
    return (wfull[:, rows] @ p).reshape(-1, 6)
