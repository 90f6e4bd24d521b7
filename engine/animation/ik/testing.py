"""Reachable-by-construction IK targets for tests and benchmarks: forward kinematics of
random joint rotations inside each joint's limit (rotation angle up to twice the half-
angle limit, about a random axis)."""

from __future__ import annotations

import numpy as np

from engine.animation.ik.chain import Chain
from engine.math import small as sm


def random_reachable(chain: Chain, rng: np.random.Generator) -> sm.Vec:
    saved = list(chain.rotations)
    for i in range(len(chain) - 1):
        axis = sm.unit(tuple(rng.normal(size=3).tolist()))
        angle = 2.0 * chain.max_angle[i] * float(rng.uniform(0.0, 1.0))
        chain.rotations[i] = sm.qmul(sm.axis_angle(axis, angle), chain.rest[i])
    chain.forward()
    target = chain.effector
    chain.rotations = saved
    chain.forward()
    return target


def guy_chain(model, names, limits, priority) -> Chain:
    """The chain of `names` on a model's rest pose (base: the first joint's parent)."""
    from engine.animation.local_to_world import world_matrices
    from engine.animation.sampling import rest_pose

    sk = model.skeleton
    idx = [sk.index(n) for n in names]
    base = world_matrices(sk, *rest_pose(sk))[sk.parents[idx[0]]]
    return Chain(list(names), [sk.rest_t[i] for i in idx], [sk.rest_r[i] for i in idx], [sk.rest_r[i] for i in idx],
                 [limits[n] for n in names], tuple(base[:3, 3].tolist()), sm.from_matrix(base[:3, :3].tolist()),
                 [names.index(p) for p in priority])
