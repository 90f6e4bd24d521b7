"""Foot locking: while a foot is planted, keep its ankle (and the foot's orientation) where
it touched down in the world, bending the leg with analytic two-bone IK. A clip synced to
the walking speed already plants the feet on straight paths; on a curve the body turns
under a planted foot, which would drag it round (the sliding a viewer sees). After
lift-off the correction fades out within `release` seconds while the foot is in the air.

A foot counts as planted while its ankle, in the character's model space, is within
`contact_height` of the lowest the clip puts it (found from the walk clip on load).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from engine.animation.local_to_world import world_matrices
from engine.math import small as sm


@dataclass
class FootLock:
    """The legs to lock (hip, knee, ankle joint names each), how close to its lowest the
    ankle must be to count as planted (m), and the fade after lift-off (s)."""

    legs: list[list[str]] = field(default_factory=lambda: [["Bone14", "Bone15", "Bone16"],
                                                           ["Bone18", "Bone19", "Bone20"]])
    contact_height: float = 0.004
    release: float = 0.15
    state: list[Any] = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        if any(len(leg) != 3 for leg in self.legs):
            raise ValueError("legs: each leg is three joint names (hip, knee, ankle)")
        if self.contact_height <= 0 or self.release < 0:
            raise ValueError("contact_height must be above 0 and release 0 or more")


@dataclass
class _Leg:
    joints: tuple[int, int, int]
    floor: float                      # the ankle's lowest model-space height in the walk
    locked: tuple | None = None      # world ankle position while planted
    locked_rot: tuple | None = None
    offset: tuple | None = None      # model-space correction fading after lift-off
    offset_rot: tuple | None = None
    fade: float = 0.0


def setup(lock: FootLock, skeleton, ankle_floor: dict[int, float]) -> None:
    lock.state = []
    for names in lock.legs:
        j = tuple(skeleton.index(n) for n in names)
        lock.state.append(_Leg(j, ankle_floor[j[2]]))


def apply(lock: FootLock, skeleton, pose, model: np.ndarray, dt: float) -> None:
    """Edit the local pose (T, R, S) in place so planted ankles stay put in the world."""
    T, R, S = pose
    world = world_matrices(skeleton, T, R, S)
    m_scale = float(np.linalg.norm(model[:3, 0]))
    m_rot = sm.from_matrix((model[:3, :3] / m_scale).tolist())
    m_pos = tuple(model[:3, 3].tolist())

    def to_world(p):
        return sm.add(m_pos, sm.scale(sm.rotate(m_rot, p), m_scale))

    def to_model(p):
        return sm.scale(sm.rotate(sm.qconj(m_rot), sm.sub(p, m_pos)), 1.0 / m_scale)

    for leg in lock.state:
        hip, knee, ankle = leg.joints
        parent = int(skeleton.parents[hip])
        pos = {j: tuple(world[j, :3, 3].tolist()) for j in leg.joints}
        rot = {j: _rotation(world[j]) for j in (*leg.joints, parent) if j >= 0}
        if pos[ankle][1] <= leg.floor + lock.contact_height:
            if leg.locked is None:  # touch-down: remember where, in the world
                leg.locked = to_world(pos[ankle])
                leg.locked_rot = sm.qmul(m_rot, rot[ankle])
                leg.offset = None
            target = to_model(leg.locked)
            target_rot = sm.qmul(sm.qconj(m_rot), leg.locked_rot)
        else:
            if leg.locked is not None:  # lift-off: fade the correction out in the air
                leg.offset = sm.sub(to_model(leg.locked), pos[ankle])
                leg.offset_rot = sm.qmul(sm.qmul(sm.qconj(m_rot), leg.locked_rot), sm.qconj(rot[ankle]))
                leg.fade = 1.0
                leg.locked = None
            if leg.offset is None or leg.fade <= 0 or lock.release == 0:
                continue
            leg.fade = max(0.0, leg.fade - dt / lock.release)
            w = leg.fade * leg.fade * (3 - 2 * leg.fade)
            target = sm.add(pos[ankle], sm.scale(leg.offset, w))
            target_rot = sm.qmul(sm.slerp(sm.IDENTITY, leg.offset_rot, w), rot[ankle])
        thigh_w, shin_w = two_bone(pos[hip], pos[knee], pos[ankle], rot[hip], rot[knee], target)
        R[hip] = sm.qmul(sm.qconj(rot[parent]), thigh_w) if parent >= 0 else thigh_w
        R[knee] = sm.qmul(sm.qconj(thigh_w), shin_w)
        R[ankle] = sm.qmul(sm.qconj(shin_w), target_rot)


def _rotation(m: np.ndarray) -> sm.Quat:
    """The rotation of a world matrix with uniform scale."""
    rows = m[:3, :3].tolist()
    s = math.sqrt(rows[0][0] ** 2 + rows[1][0] ** 2 + rows[2][0] ** 2)
    return sm.from_matrix([[x / s for x in r] for r in rows])


def two_bone(h, k, a, hip_rot, knee_rot, target):
    """Analytic two-bone IK: new world rotations of the upper and lower bone that put the
    end at `target` (or as near as the lengths allow), bending in the pose's own plane."""
    l1, l2 = sm.norm(sm.sub(k, h)), sm.norm(sm.sub(a, k))
    to = sm.sub(target, h)
    dist = sm.norm(to)
    d = min(max(dist, abs(l1 - l2) + 1e-6), l1 + l2 - 1e-6)
    e = sm.scale(to, 1.0 / dist) if dist > 1e-12 else sm.unit(sm.sub(a, h))
    n = sm.cross(sm.sub(k, h), sm.sub(a, h))  # the bend plane of the pose, kept
    if sm.norm(n) < 1e-9:
        n = sm.rotate(hip_rot, (1.0, 0.0, 0.0))
    side = sm.unit(sm.cross(sm.unit(n), e))  # unit: e need not lie in the pose's plane
    cos_a = (l1 * l1 + d * d - l2 * l2) / (2 * l1 * d)
    alpha = math.acos(min(1.0, max(-1.0, cos_a)))
    ca, sa = math.cos(alpha), math.sin(alpha)
    knees = [sm.add(h, sm.scale(sm.add(sm.scale(e, ca), sm.scale(side, s * sa)), l1)) for s in (1.0, -1.0)]
    new_knee = min(knees, key=lambda c: sm.norm(sm.sub(c, k)))
    q1 = sm.between(sm.sub(k, h), sm.sub(new_knee, h))
    thigh_w = sm.qmul(q1, hip_rot)
    q2 = sm.between(sm.rotate(q1, sm.sub(a, k)), sm.sub(sm.add(h, sm.scale(e, d)), new_knee))
    return thigh_w, sm.qmul(q2, sm.qmul(q1, knee_rot))


def ankle_floors(skeleton, clip, legs: list[list[str]]) -> dict[int, float]:
    """The lowest model-space height each ankle reaches in `clip` (sampled finely)."""
    from engine.animation.local_to_world import world_matrices
    from engine.animation.sampling import compile_clip, sample

    times = np.linspace(0.0, clip.duration, 241)
    world = world_matrices(skeleton, *sample(compile_clip(clip), skeleton, times))
    out = {}
    for names in legs:
        j = skeleton.index(names[2])
        out[j] = float(world[j, :, 1, 3].min())
    return out
