"""Contacts, limits and joints in one system, for an island with many joints and limits
pulling on each other (a ragdoll), where alternating the contact solve with the
joints' projection (engine.physics.contacts_exact) converges slowly.

The joints' velocity rows (J u = 0) join the contacts' and limits' rows in one system
(J W J^T) lambda = rhs over the island's bodies (engine.physics.island_system), solved
directly: the joints' impulses free, contacts that would pull dropped (an active set).
Where that answer leaves a friction disc (|lambda_t| <= mu lambda_n, the one friction
model) or a dropped contact approaching, projected Gauss-Seidel takes over on the same
rows, from last step's impulses where the system is the same one (the same contacts,
limits and joint rows: a ragdoll lying still), else from the direct answer clipped.
The push-out (split impulses, IslandSystem.push) holds the joints' rows at 0 the same
way, so it does not pull the joints apart.
"""

from __future__ import annotations

import numpy as np

from engine.physics.island_system import IslandSystem

ITERATIONS = 200   # Gauss-Seidel passes at most, where the direct answer slides or leaves a row behind ...
WARM_ITERATIONS = 50  # ... and where last step's impulses of the same system start them
TOLERANCE = 1e-10  # impulse change (N s) under which the passes stop


def impulses(coupled: IslandSystem, target: np.ndarray, u: np.ndarray, mu: np.ndarray, memory: dict | None = None
             ) -> np.ndarray:
    """The velocity change (6 (N + 1),) of the impulses that bring the rows to `target`
    (the joints to 0) from velocities u, friction within mu (per contact): the direct
    solve where it is inside every friction disc and leaves no dropped row approaching
    faster than its target; else projected Gauss-Seidel on the same rows, started from
    last step's impulses where `memory["lam"]` holds them for this same system and they
    are nearer the answer than the direct one (warm: WARM_ITERATIONS passes, the
    convergence carried on from step to step, as the iterative islands' warm start does),
    else from the direct answer clipped (ITERATIONS passes). The impulses are left in
    `memory["lam"]` for the next step."""
    from engine.physics.island_kernel import impulses as solve

    full = np.concatenate([target, np.zeros(len(coupled.body) - len(target))])
    warm = None if memory is None else memory.get("lam")
    lam, du = solve(coupled.body, coupled.jac, coupled.wjt, coupled.k, full, u.reshape(-1, 6), coupled.m,
                    np.ascontiguousarray(np.broadcast_to(mu, coupled.m), dtype=float),
                    np.zeros(0) if warm is None else warm, ITERATIONS, WARM_ITERATIONS, TOLERANCE)
    if memory is not None:
        memory["lam"] = lam
    return du.reshape(-1)
