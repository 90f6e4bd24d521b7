"""The one restitution rule, for every contact solve (engine.physics.contacts' iterative
islands and the direct ones, engine.physics.coupled_kernel): Guendelman, Bridson and
Fedkiw's collision passes, before the solve, compiled (numba: engine.physics.
restitution_kernel.collision_passes, which both call inside their sub-steps).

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
