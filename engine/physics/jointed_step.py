"""A jointed world's sub-step without the compiled contact front (a hanging chain: no
limits, no floor) in one compiled call (numba, cached; imported by engine.physics.step):
RATTLE's step (rattle_kernel.step), the sweep's tests for fast bodies (ccd.maybe_fast,
ccd.near_mask) and the broadphase's pairs (broadphase.bounds_into, kept_pairs). Where
nothing is near anything, that is the whole sub-step; else the caller runs the sweep or
the contacts' stages from there, as they run after the integrator. The same kernels in
the same order as the stages, so the answers are theirs bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.broadphase import bounds_into, kept_pairs
from engine.physics.ccd import maybe_fast, near_mask
from engine.physics.joint_kernels import rotations_into
from engine.physics.rattle_kernel import step as rattle_step

SPLIT, FAST, PAIRS, NOTHING = 0, 1, 2, 3   # sub_step's outcomes: SHAKE failed (nothing changed, the step is to
# be split); a fast body may meet something (the sweep and the contacts are the caller's); bodies may touch
# (the contacts' stages are the caller's); nothing near anything (the sub-step is done)


@njit(cache=True)
def sub_step(rattle, fast, bullet, floor, collisions, margin, grow, orders, group, skip_keys):
    """RATTLE's sub-step (rattle_kernel.step's arguments `rattle`, may_split true, its
    last four the new x, q, v, w), then where it finished the fast bodies' tests (ccd.
    maybe_fast's arguments `fast` on those arrays; near_mask with the bodies' `bullet`
    marks, the `floor` and `collisions` flags and the contact `margin`) and, where no
    fast body is near anything, the broadphase on the new poses (bounds grown by `grow`,
    the kept `orders` brought up to date, the bodies' collision `group` and the skipped
    pairs' keys). Returns the outcome (SPLIT, FAST, PAIRS, NOTHING), SHAKE's iterations
    and the worst factorisation outcome."""
    iters, _, done, outcome = rattle_step(*rattle)
    if not done:
        return SPLIT, iters, outcome
    if fast_near(fast, bullet, floor, collisions, margin):
        return FAST, iters, outcome
    kind, half, radius, height, inv_mass, x = fast[0], fast[1], fast[2], fast[3], fast[4], fast[5]
    if floor:
        return PAIRS, iters, outcome
    if not collisions:
        return NOTHING, iters, outcome
    q = rattle[14]
    n = len(q)
    rot = np.empty((n, 3, 3))
    rotations_into(q, rot)
    lo, hi = np.empty((n, 3)), np.empty((n, 3))
    bounds_into(kind, half, radius, height, x, rot, grow, lo, hi)
    if len(kept_pairs(orders, lo, hi, kind, inv_mass, group, skip_keys)):
        return PAIRS, iters, outcome
    return NOTHING, iters, outcome


@njit(cache=True)
def fast_near(fast, bullet, floor, collisions, margin) -> bool:
    """Whether a body is fast (ccd.maybe_fast's arguments `fast`) and may meet something
    (ccd.near_mask): the sweep has work to do."""
    ids, _, outer = maybe_fast(*fast)
    if not len(ids):
        return False
    near = near_mask(fast[0], fast[1], fast[2], fast[3], fast[4], bullet, floor, collisions, fast[6], fast[5], ids,
                     outer, margin)
    for t in range(len(near)):
        if near[t]:
            return True
    return False
