"""The one restitution rule, for every contact solve (engine.physics.contacts' iterative
islands and engine.physics.contacts_exact's direct ones): Guendelman, Bridson and
Fedkiw's collision passes, before the solve, compiled (numba).

Each contact of a bouncy pair that approaches faster than BOUNCE_SPEED (and closes its
gap within the step) gets the impulse that turns its normal speed into -e times it;
passes repeat until no contact approaches that fast. One pass after another carries a hit
down a row of touching balls, so a Newton's cradle passes it through (Box2D's
restitution after the solve does not: the solve spreads the hit over the whole row).
The solve that follows sees separating contacts and leaves them alone.

Rows are the contact solvers' rows in the sides form (engine.physics.row_sweep: body,
J and W J^T on each side, contact c's normal row 3 c, eff = 1 / (J W J^T) its effective
mass); velocities u (N + 1, 6), body N (the padded last row) the world.
"""

from __future__ import annotations

import numpy as np

from engine.physics.contact_tuning import PUSH_SPEED, TUNE


def thresholds(depth: np.ndarray, h: float) -> np.ndarray:
    """Per contact, the normal speed (negative: approaching) below which it bounces: faster
    than BOUNCE_SPEED and fast enough to close its gap (-depth) within the step (the rule
    compiled in engine.physics.contact_rules.speeds)."""
    from engine.physics.contact_rules import speeds

    return speeds(np.ascontiguousarray(depth, dtype=np.float64), float(h), TUNE, PUSH_SPEED)[0]


def bounce(body, jac, wjt, eff, e, fast, u) -> int:
    """The collision passes on velocities u (N + 1, 6), in place, over the contacts with
    e > 0 (contact c's normal row 3 c of the sides body, jac, wjt; eff (M,) its effective
    mass); `fast` (M,): each contact's threshold (thresholds). Returns the passes run."""
    bouncy = np.flatnonzero(e > 0.0).astype(np.int64)
    if not len(bouncy):
        return 0
    from engine.physics.restitution_kernel import collision_passes

    return collision_passes(bouncy, body, jac, wjt, np.ascontiguousarray(eff), e, fast, u)
