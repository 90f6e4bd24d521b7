"""Contacts, limits and joints in one system, for an island with many joints and limits
pulling on each other (a ragdoll), where alternating the contact solve with the
joints' projection (engine.physics.contacts_exact) converges slowly; its sub-step after
the rows in one compiled call (numba, cached).

The joints' velocity rows (J u = 0) join the contacts' and limits' rows in one system
(J W J^T) lambda = rhs over the island's bodies (engine.physics.island_system), solved
directly: the joints' impulses free, contacts that would pull dropped (an active set).
Where that answer leaves a friction disc (|lambda_t| <= mu lambda_n, the one friction
model) or a dropped contact approaching, projected Gauss-Seidel takes over on the same
rows, from last step's impulses where the system is the same one (the same contacts,
limits and joint rows: a ragdoll lying still), else from the direct answer clipped
(engine.physics.island_kernel.impulses). Then the positions drift with the impulses
(engine.physics.tuning_kernel, contact_tuning.drift's one rule) and the split-impulse
push-out (island_kernel.push) holds the joints' rows at 0, so it does not pull the
joints apart, and moves the bodies at a bounded speed.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.island_kernel import impulses, push
from engine.physics.rattle_kernel import rotate_all
from engine.physics.tuning_kernel import bounded_into, drift_into

ITERATIONS = 120   # Gauss-Seidel passes at most (over-relaxed: island_kernel.OMEGA), where the direct
                   # answer slides or leaves a row behind ...
WARM_ITERATIONS = 50  # ... and where last step's impulses of the same system start them
TOLERANCE = 1e-10  # impulse change (N s) under which the passes stop

@njit(cache=True)
def step(body, jac, wjt, k, target, u, m, mu, warm, iterations, warm_iterations, tol,
         x, q, v0, inv_mass, bias, h, cap, push_most):
    """From velocities u (N + 1, 6, the world last), the bodies' x (N, 3) and q (N, 4):
    the impulses lambda, the new u, x, q and which bodies the drift or the push-out
    moved (N,). The drift follows the velocity change from v0 (N, 3: before the
    restitution's passes, as the iterative islands' does); `bias` (m,): the push-out's
    speed per contact and limit row; `cap`: the drift's cap |g| h (0: no drift);
    `push_most`: the push-out's speed bound."""
    n_b = len(x)
    lam, du = impulses(body, jac, wjt, k, target, u, m, mu, warm, iterations, warm_iterations, tol)
    out = u + du
    moved = np.zeros(n_b, dtype=np.bool_)
    x = x.copy()
    if cap > 0.0:
        dv = np.empty((n_b, 3))
        for i in range(n_b):
            for e in range(3):
                dv[i, e] = out[i, e] - v0[i, e]
        drift_into(x, inv_mass, dv, cap, h, moved)
    most = 0.0
    for i in range(m):
        most = max(most, bias[i])
    if most <= 0.0:
        return lam, out, x, q, moved
    pu = push(body, wjt, k, bias, m, len(u))
    lin = np.empty((n_b, 3))
    bounded_into(pu[:n_b, :3], push_most, lin)
    turn = np.zeros((n_b, 3))
    for i in range(n_b):
        if inv_mass[i] > 0.0:
            for e in range(3):
                x[i, e] += h * lin[i, e]
                turn[i, e] = h * pu[i, 3 + e]
                if pu[i, e] != 0.0 or pu[i, 3 + e] != 0.0:
                    moved[i] = True
    return lam, out, x, rotate_all(q, turn), moved
