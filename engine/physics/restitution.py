"""The one restitution rule, for every contact solve (engine.physics.contacts' iterative
islands and engine.physics.contacts_exact's direct ones): Guendelman, Bridson and
Fedkiw's collision passes, before the solve, compiled (numba).

Each contact of a bouncy pair that approaches faster than BOUNCE_SPEED (and closes its
gap within the step) gets the impulse that turns its normal speed into -e times it;
passes repeat until no contact approaches that fast. One pass after another carries a hit
down a row of touching balls, so a Newton's cradle passes it through (Box2D's
restitution after the solve does not: the solve spreads the hit over the whole row).
The solve that follows sees separating contacts and leaves them alone.

Rows are the contacts' normal rows in the contact solvers' layout: (v_a - v_b) . d +
w_a . ang_a - w_b . ang_b, responses resp = I^-1 ang, eff = 1 / (J W J^T); body N (the
padded last row of v, w, inv_m) is the world.
"""

from __future__ import annotations

import numpy as np

from engine.physics.contact_tuning import BOUNCE_SPEED


def thresholds(depth: np.ndarray, h: float) -> np.ndarray:
    """Per contact, the normal speed (negative: approaching) below which it bounces: faster
    than BOUNCE_SPEED and fast enough to close its gap (-depth) within the step."""
    return -np.maximum(BOUNCE_SPEED, np.maximum(-depth, 0.0) / h)


def bounce(a, b, d, ang_a, ang_b, resp_a, resp_b, eff, inv_m, e, fast, v, w) -> int:
    """The collision passes on velocities v, w (N + 1, 3), in place, over the contacts
    with e > 0 (a contact's normal row: d, ang_a, ang_b, resp_a, resp_b (M, 3), eff (M,));
    `fast` (M,): each contact's threshold (thresholds). Returns the passes run."""
    bouncy = np.flatnonzero(e > 0.0).astype(np.int64)
    if not len(bouncy):
        return 0
    from engine.physics.restitution_kernel import collision_passes

    return collision_passes(bouncy, a.astype(np.int64), b.astype(np.int64), np.ascontiguousarray(d),
                            np.ascontiguousarray(ang_a), np.ascontiguousarray(ang_b),
                            np.ascontiguousarray(resp_a), np.ascontiguousarray(resp_b),
                            np.ascontiguousarray(eff), inv_m, e, fast, v, w)
