"""Phase sync of a blend space: where in each clip the left foot touches down, measured
from the clip at 60 frames a second (the start of the longest stretch with the foot
within 15% of its height range above its lowest point and sliding back, as a planted
foot does in an in-place clip), or given in the clip's extras (`foot_down`, a share of its length), and
how many gait cycles the clip holds (extras `cycles`, default 1). A blend space then plays clip c, at P gait cycles
since it began, at ((P / cycles_c + down_c) mod 1) * duration_c: touchdowns aligned, one
step for one step whatever the clips' lengths. A clip with no steps (idle) has 1 cycle
and aligns at 0."""

from __future__ import annotations

import re

import numpy as np

from engine.animation.foot_contact import runs
from engine.animation.local_to_world import world_matrices
from engine.animation.sampling import compile_clip, sample
from engine.assets.model import Model

FPS = 60.0
CONTACT = 0.15   # share of the foot's height range above its lowest point that counts as down
_LEFT_FOOT = re.compile(r"(foot|ankle).?l$|^l.?(foot|ankle)|left.?(foot|ankle)", re.IGNORECASE)


def left_foot(model: Model) -> int | None:
    """The skeleton index of the joint that looks like the left foot (FootL, LeftFoot, ...)."""
    for i, name in enumerate(model.skeleton.names):
        if _LEFT_FOOT.search(name):
            return i
    return None


def foot_down(model: Model, clip_index: int, foot: int | None) -> tuple[float, int]:
    """(down, cycles): the share of the clip at its left-foot touchdown, and its cycles."""
    clip = model.clips[clip_index]
    given, cycles = clip.extras.get("foot_down"), clip.extras.get("cycles", 1)
    cycles = max(1, int(cycles)) if isinstance(cycles, int | float) and not isinstance(cycles, bool) else 1
    if isinstance(given, int | float) and not isinstance(given, bool):
        return float(given) % 1.0, cycles
    if foot is None or clip.duration <= 0:
        return 0.0, cycles
    sk = model.skeleton
    times = np.arange(0.0, clip.duration, 1.0 / FPS)
    if len(times) < 4:
        return 0.0, 1
    pos = world_matrices(sk, *sample(compile_clip(clip), sk, times))[foot, :, :3, 3]
    height = pos[:, 1]
    low, span = float(height.min()), float(np.ptp(height))
    if span < 1e-6:
        return 0.0, cycles
    near = height - low < CONTACT * span
    vel = np.gradient(pos[:, [0, 2]], times, axis=0)
    back = (vel * near[:, None]).sum(axis=0)           # a planted foot slides back in place
    flags = near & (vel @ back > 0) if np.linalg.norm(back) > 1e-9 else near
    if flags.all() or not flags.any():
        return 0.0, cycles
    shift = int(np.argmin(flags))                     # start the scan where the foot is up
    a, _ = max(runs(np.roll(flags, -shift)), key=lambda r: r[1] - r[0])
    return float(times[(a + shift) % len(flags)] / clip.duration), cycles
