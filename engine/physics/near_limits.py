"""Which joint limits a step's contacts stage takes rows for: a World's limit sets (at
most one of hinges and one of cone-twist limits) told apart from any other set of sets,
and the near limits' rows (the limits within MARGIN, and those the bodies close on within
a reach), in one compiled call for a World's (cone_twist.near_rows)."""

from __future__ import annotations

import numpy as np

from engine.physics.bodies import Bodies
from engine.physics.cone_twist import ConeTwistLimits, near_rows
from engine.physics.limits import HingeLimits


def no_limits(limits) -> bool:
    """Whether `limits` (as engine.physics.contacts.solve takes them) hold no limit that could make a row."""
    return world_limits(limits) == (None, None)


def world_limits(limits):
    """(hinges, cones), either None, where `limits` are as `rows` gives to near_rows
    (at most one set of each kind, the hinges first; empty sets left out); else None."""
    if type(limits) is list and len(limits) == 2:   # a World's step: [hinge limits, cone-twist limits]
        hinges, cones = limits
        if (hinges is None or type(hinges) is HingeLimits) and (cones is None or type(cones) is ConeTwistLimits):
            return (hinges if hinges is not None and len(hinges) else None,
                    cones if cones is not None and len(cones) else None)
    sets = _sets(limits)
    kinds = [type(s) for s in sets]
    if kinds not in _WORLD_LIMITS:
        return None
    return (sets[0] if kinds[:1] == [HingeLimits] else None, sets[-1] if kinds[-1:] == [ConeTwistLimits] else None)


def _sets(limits) -> list:
    """The non-empty limit sets of `limits` (one set, a list or tuple of them, or None)."""
    return [s for s in (limits if isinstance(limits, list | tuple) else [limits]) if s is not None and len(s)]


_WORLD_LIMITS = ([], [HingeLimits], [ConeTwistLimits], [HingeLimits, ConeTwistLimits])


def rows(limits, b: Bodies, reach: float = 0.0):
    """The near limits' rows (a, b, axis, gap): `limits` is one set (engine.physics.limits.
    HingeLimits, engine.physics.cone_twist.ConeTwistLimits: anything with `rows(q)`), a list
    of them, or None; a World's (world_limits) also gets the rows its bodies close on within
    `reach` seconds (cone_twist.near_rows, one call for both kinds)."""
    lims = world_limits(limits)
    if lims is not None:
        return NO_LIMITS if lims[0] is lims[1] is None else near_rows(*lims, b.q, b.w, reach)
    parts = [s.rows(b.q) for s in _sets(limits)]
    return tuple(np.concatenate([p[k] for p in parts]) for k in range(4))


NO_LIMITS = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0))  # shared:
# empty arrays cannot change in place
