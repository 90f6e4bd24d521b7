"""Feet of a retargeted clip, fixed with the foot lock's analytic two-bone leg IK: with
`lock`, each run of frames where the source's foot is planted holds the target's ankle at
its mean position over the run (blended in and out over RAMP seconds at the run's ends);
then, on every frame, a foot with a joint below the floor has its ankle raised until
none is. The foot keeps its world rotation; the hip and knee bend in the leg's plane."""

from __future__ import annotations

import numpy as np

from engine.animation.foot_contact import foot_joints, runs
from engine.animation.foot_lock import two_bone
from engine.math import small as sm

RAMP = 0.05  # seconds at each end of a planted run over which the lock blends in and out


def ankle_targets(pos: np.ndarray, flags: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(F, 3) where the ankle should be: the lock's blend of its own path and the run's mean."""
    out = pos.copy()
    dt = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    ramp = max(1, round(RAMP / dt))
    for a, b in runs(flags):
        k = np.arange(a, b)
        x = np.minimum(np.minimum(k - a + 1, b - k) / ramp, 1.0)[:, None]
        w = x * x * (3 - 2 * x)
        out[a:b] = (1 - w) * pos[a:b] + w * pos[a:b].mean(axis=0)
    return out


def _within_reach(goal: np.ndarray, f: int, hip: np.ndarray, reach: float) -> None:
    """Pull goal[f] horizontally towards the hip until the leg reaches it, keeping its
    height (so a lock never drags a stretched leg's foot into the floor)."""
    d = goal[f] - hip
    if np.linalg.norm(d) <= reach or abs(d[1]) >= reach:
        return
    flat = np.hypot(d[0], d[2])
    goal[f, [0, 2]] = hip[[0, 2]] + d[[0, 2]] * (np.sqrt(reach * reach - d[1] * d[1]) / flat)


def fix_feet(motion, legs, contacts: np.ndarray, sk, rest_t: np.ndarray, R: np.ndarray, lock: bool) -> int:
    """Edit the local rotations R (N, F, 4) in place as the module docstring says, from the
    target's world `motion` (a retarget.Motion), its legs (hip, knee, ankle) and the
    source's (legs, F) planted flags; the number of (leg, frame) pairs changed."""
    pos, rot = motion.positions, motion.rotations
    changed = 0
    for (hip, knee, ankle), flags in zip(legs, contacts, strict=True):
        feet = foot_joints(sk, ankle)
        goal = ankle_targets(pos[ankle], flags, motion.times) if lock else pos[ankle].copy()
        move = goal - pos[ankle]
        clearance = (pos[feet, :, 1] - rest_t[feet, 1][:, None]).min(axis=0) + move[:, 1]
        goal[:, 1] += np.maximum(-clearance, 0.0)
        parent = int(sk.parents[hip])
        reach = (np.linalg.norm(pos[knee, 0] - pos[hip, 0]) + np.linalg.norm(pos[ankle, 0] - pos[knee, 0])
                 - 1e-5)
        for f in np.flatnonzero(np.linalg.norm(goal - pos[ankle], axis=-1) > 1e-9):
            _within_reach(goal, f, pos[hip, f], reach)
            h, k, a = (tuple(pos[j, f].tolist()) for j in (hip, knee, ankle))
            hip_w, knee_w, ankle_w = (tuple(rot[j, f].tolist()) for j in (hip, knee, ankle))
            thigh, shin = two_bone(h, k, a, hip_w, knee_w, tuple(goal[f].tolist()))
            up = tuple(rot[parent, f].tolist()) if parent >= 0 else sm.IDENTITY
            R[hip, f] = sm.qmul(sm.qconj(up), thigh)
            R[knee, f] = sm.qmul(sm.qconj(thigh), shin)
            R[ankle, f] = sm.qmul(sm.qconj(shin), ankle_w)
            changed += 1
    return changed
