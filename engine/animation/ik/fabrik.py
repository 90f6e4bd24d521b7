"""FABRIK (forward and backward reaching IK) under the chain's joint-limit model.

A pass moves the joint positions backwards from the target and forwards from the fixed
first joint, keeping bone lengths; then, joint by joint from the base, the rotation that
turns the bone onto its new direction (the shortest arc) is applied, clamped to the
joint's limit, and the chain is re-posed by forward kinematics, so the limits hold after
every pass exactly as for CCD.
"""

from __future__ import annotations

from engine.animation.ik.chain import Chain, iterate
from engine.math import small as sm


def fabrik_pass(chain: Chain, target: sm.Vec) -> None:
    n = len(chain)
    p = list(chain.positions)
    lengths = [sm.norm(o) for o in chain.offsets]
    root = p[0]
    p[-1] = target
    for i in range(n - 2, -1, -1):
        p[i] = sm.add(p[i + 1], sm.scale(sm.unit(sm.sub(p[i], p[i + 1])), lengths[i + 1]))
    p[0] = root
    for i in range(1, n):
        p[i] = sm.add(p[i - 1], sm.scale(sm.unit(sm.sub(p[i], p[i - 1])), lengths[i]))
    for i in range(n - 1):
        current = sm.sub(chain.positions[i + 1], chain.positions[i])
        wanted = sm.sub(p[i + 1], chain.positions[i])
        if sm.norm(current) < 1e-9 or sm.norm(wanted) < 1e-9:
            continue
        turn = sm.between(current, wanted)
        _, parent_rot = chain.parent_frame(i)
        new_world = sm.qmul(turn, chain.world_rot[i])
        local = sm.qnormalize(sm.qmul(sm.qconj(parent_rot), new_world))
        chain.rotations[i] = chain.clamp(i, local)
        chain.forward(i)


def solve(chain: Chain, target: sm.Vec, passes: int, damping: float = 1.0, tolerance: float = 1e-4) -> int:
    """Up to `passes` FABRIK passes (damping is unused: FABRIK needs none)."""
    return iterate(fabrik_pass, chain, target, passes, tolerance)
