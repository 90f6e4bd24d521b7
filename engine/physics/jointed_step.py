"""A jointed world's sub-step in one compiled call (numba, cached; imported by
engine.physics.step), where it has no compiled contact front (a hanging chain: no limits,
no floor): RATTLE's step (rattle_kernel.step), the sweep's tests for fast bodies
(ccd.maybe_fast, ccd.near_mask), the broadphase's pairs (broadphase.bounds_into,
kept_pairs) and, where nothing is near anything, the motors' stage (motor_kernel.stage):
that is the whole sub-step; else the caller runs the sweep or the contacts' stages and
the motors from there, as they run after the integrator. The same kernels in the same order as the stages, so the
answers are theirs bit for bit.
The outcomes of both sub-step kernels (this one and engine.physics.jointed_frame's) are
named here.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.broadphase import bounds_into, kept_pairs
from engine.physics.ccd import maybe_fast, near_mask
from engine.physics.joint_kernels import rotations_into
from engine.physics.motor_kernel import stage
from engine.physics.rattle_kernel import step as rattle_step

SPLIT = 0     # SHAKE failed: nothing the step keeps changed; integrators.rattle splits it
FAST = 1      # a fast body may meet something: the sweep and the contacts' stages are the caller's
PAIRS = 2     # bodies may touch: the contacts' stages are the caller's
NOTHING = 3   # nothing near anything: the sub-step is done
SOLVED = 4    # jointed_contacts: the contacts solved to the direct solve; the iterative islands are the caller's

Q_OUT = 14    # rattle_kernel.step's arguments: the new q it writes (x, q, v, w the last four) ...
X_OUT = 13    # ... and the first of those four
X, X0 = 5, 6  # ccd.maybe_fast's arguments (ccd.fast_args): the new positions, the step's start


@njit(cache=True)
def sub_step(rattle, fast, near, grow, orders, group, skip_keys, motors, loads):
    """`rattle_and_fast`, then where it finished with no fast body near anything, the
    broadphase on the new poses (bounds grown by `grow`, the kept `orders` brought up to
    date, the bodies' collision `group` and the skipped pairs' keys; the world has no
    floor); where nothing is near, the motors' stage on the new state (motor_kernel.stage:
    `motors`, motor_step.kernel_args, balancing `loads`: no direct island takes any).
    Returns the outcome (SPLIT, FAST, PAIRS, NOTHING), SHAKE's iterations, the worst
    factorisation outcome and the motors' torques (where NOTHING; otherwise the motors are
    the caller's, after its contacts' stages)."""
    torque = np.zeros((len(motors[0]), 3))
    done, iters, outcome = rattle_and_fast(rattle, fast, near)
    if done == NOTHING and near[2]:   # bodies collide: are any near?
        kind, half, radius, height, inv_mass, x = fast[0], fast[1], fast[2], fast[3], fast[4], fast[X]
        q = rattle[Q_OUT]
        n = len(q)
        rot = np.empty((n, 3, 3))
        rotations_into(q, rot)
        lo, hi = np.empty((n, 3)), np.empty((n, 3))
        bounds_into(kind, half, radius, height, x, rot, grow, lo, hi)
        if len(kept_pairs(orders, lo, hi, kind, inv_mass, group, skip_keys)):
            done = PAIRS
    if done == NOTHING and len(motors[0]):
        torque = stage(motors, rattle[0], rattle[1], rattle[2], rattle[X_OUT:] + rattle[3][4:], loads, rattle[8])
    return done, iters, outcome, torque


@njit(cache=True)
def rattle_and_fast(rattle, fast, near):
    """RATTLE's sub-step (rattle_kernel.step's arguments `rattle`, may_split true, its
    last four the new x, q, v, w), then where it finished the sweep's tests (ccd.
    maybe_fast's arguments `fast` on those arrays; ccd.near_mask with `near`: the bodies'
    bullet marks, the floor and collisions flags, the contact margin). Returns SPLIT,
    FAST or NOTHING (no fast body near anything), SHAKE's iterations and the worst
    factorisation outcome."""
    iters, _, done, outcome = rattle_step(*rattle)
    if not done:
        return SPLIT, iters, outcome
    ids, _, outer = maybe_fast(*fast)
    if len(ids):
        bullet, floor, collisions, margin = near
        mask = near_mask(fast[0], fast[1], fast[2], fast[3], fast[4], bullet, floor, collisions, fast[X0], fast[X],
                         ids, outer, margin)
        for t in range(len(mask)):
            if mask[t]:
                return FAST, iters, outcome
    return NOTHING, iters, outcome
