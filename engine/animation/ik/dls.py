"""Damped least squares (Levenberg-Marquardt) on the positional Jacobian, under the
chain's joint-limit model.

Each joint but the end effector turns about the world x, y and z axes through its
position: column (axis x (effector - joint)). A pass solves
    dtheta = J^T (J J^T + lambda^2 I)^-1 (target - effector)
(lambda = `damping` x the chain's reach), caps each joint's turn at 0.3 rad, applies all
turns at once to the local rotations, clamps each to its limit and re-poses the chain.
"""

from __future__ import annotations

import numpy as np

from engine.animation.ik.chain import Chain, iterate
from engine.math import small as sm

MAX_TURN = 0.3


def dls_pass(chain: Chain, target: sm.Vec, damping: float) -> None:
    n = len(chain) - 1  # the effector's own joint does not move the effector
    e = np.array(chain.effector)
    pos = np.array(chain.positions[:n])
    lever = e - pos  # (n, 3)
    jac = np.zeros((3, 3 * n))
    for axis in range(3):
        a = np.zeros(3)
        a[axis] = 1.0
        jac[:, axis::3] = np.cross(a, lever).T
    err = np.array(target) - e
    lam = damping * chain.reach()
    step = jac.T @ np.linalg.solve(jac @ jac.T + lam * lam * np.eye(3), err)
    turns = step.reshape(n, 3)
    new = []
    for i in range(n):
        w = turns[i]
        angle = float(np.linalg.norm(w))
        if angle < 1e-12:
            new.append(chain.rotations[i])
            continue
        turn = sm.axis_angle(tuple(w / angle), min(angle, MAX_TURN))
        _, parent_rot = chain.parent_frame(i)
        # a world turn about the joint, moved into the parent's frame, then applied
        local_turn = sm.qmul(sm.qmul(sm.qconj(parent_rot), turn), parent_rot)
        new.append(chain.clamp(i, sm.qnormalize(sm.qmul(local_turn, chain.rotations[i]))))
    chain.rotations[:n] = new
    chain.forward()


def solve(chain: Chain, target: sm.Vec, passes: int, damping: float = 0.05, tolerance: float = 1e-4) -> int:
    """Up to `passes` damped least-squares passes (damping: lambda over the reach)."""
    return iterate(lambda c, t: dls_pass(c, t, damping), chain, target, passes, tolerance)
