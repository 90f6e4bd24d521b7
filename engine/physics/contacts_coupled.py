"""Contacts, limits and joints in one system, for an island with many joints and limits
pulling on each other (a ragdoll), where alternating the contact solve with the
joints' projection (engine.physics.contacts_exact) converges slowly.

The joints' velocity rows (J u = 0) join the contacts' and limits' rows in one dense
system (J W J^T) lambda = rhs over the island's bodies, solved directly: the joints'
impulses free, contacts that would pull dropped (an active set). Where that answer
leaves a friction disc (|lambda_t| <= mu lambda_n, the one friction model) or a dropped
contact approaching, the one solver's bounded Gauss-Seidel (engine.physics.solver)
takes over on the same matrix, from last step's impulses where the system is the same
one (the same contacts, limits and joint rows: a ragdoll lying still), else from the
direct answer clipped. The push-out (split
impulses) holds the joints' rows at 0 the same way, so it does not pull the joints
apart.
"""

from __future__ import annotations

import numpy as np

ITERATIONS = 200   # Gauss-Seidel passes at most, where the direct answer slides or leaves a row behind ...
WARM_ITERATIONS = 50  # ... and where last step's impulses of the same system start them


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


def impulses(coupled, target: np.ndarray, u: np.ndarray, m: int, mu: np.ndarray, memory: dict | None = None
             ) -> np.ndarray:
    """The impulses (3 m contact and limit rows, then the joints') that bring the rows to
    `target` (the joints to 0) from velocities u, friction within mu (per row triple): the
    direct solve (engine.physics.direct_solve.direct) where it is inside every friction
    disc and leaves no dropped row approaching faster than its target; else projected
    Gauss-Seidel on the same matrix (engine.physics.solver's bounded rows), started from
    last step's impulses where `memory["lam"]` holds them for this same system and they
    are nearer the answer than the direct one (`_error`; warm: WARM_ITERATIONS passes,
    the convergence carried on from step to step, as the iterative islands' warm start
    does), else from the direct answer clipped (ITERATIONS passes). The answer is left
    in `memory["lam"]` for the next step."""
    from engine.physics.direct_solve import direct, in_cones

    jfull, _, kfull, extra = coupled
    rhs = np.concatenate([target, np.zeros(extra)]) - jfull @ u
    lam = direct(kfull, rhs, m, extra=extra)
    normal = np.arange(0, 3 * m, 3)
    tol = 1e-9 + 1e-9 * float(np.abs(rhs).max())
    behind = (lam[normal] <= 0.0) & (kfull[normal] @ lam - rhs[normal] < -tol)
    if not (in_cones(lam[:3 * m], mu) and not behind.any()):
        from engine.physics.solver import bounded, clip, threes

        bounds = threes(m, extra, mu)
        warm = None if memory is None else memory.get("lam")
        start = lam
        if warm is not None and len(warm) == len(lam) and _error(kfull, rhs, clip(warm, *bounds), m) < _error(
                kfull, rhs, clip(lam, *bounds), m):
            start = warm
        lam = bounded(kfull, rhs, *bounds, lam=start, iterate=True,
                      iterations=ITERATIONS if start is lam else WARM_ITERATIONS)
    if memory is not None:
        memory["lam"] = lam
    return lam


def _error(k: np.ndarray, rhs: np.ndarray, lam: np.ndarray, m: int) -> float:
    """How far impulses inside their bounds are from the answer, in m/s (rad/s): the
    largest of the joints' rows' velocity error and the contacts' (and limits') speed
    into each other."""
    r = k @ lam - rhs
    return max(float(np.abs(r[3 * m:]).max(initial=0.0)), float(-r[0:3 * m:3].min(initial=0.0)))


def push(coupled, bias: np.ndarray, m: int) -> np.ndarray:
    """Split impulses: pseudo-velocities (N + 1, 6) that move each contact's (and
    limit's) normal row by `bias` (the joints' rows held at 0)."""
    from engine.physics.direct_solve import direct

    _, wfull, kfull, extra = coupled
    rows = np.concatenate([np.arange(0, 3 * m, 3), 3 * m + np.arange(extra)])
    p = direct(kfull[np.ix_(rows, rows)], np.concatenate([bias, np.zeros(extra)]), m, normal_only=True, extra=extra)
    return (wfull[:, rows] @ p).reshape(-1, 6)
