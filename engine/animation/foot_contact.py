"""When a captured foot is planted: its lowest joint (ankle, toe, toe end) near the
floor and nearly still. The floor is found per foot (the 10th percentile of its lowest
joint's height over the clip), since markers sit at different heights on the two feet and
a capture has the odd glitch below the rest. Flickers are settled: gaps and contacts
shorter than SETTLE seconds are filled or dropped."""

from __future__ import annotations

import numpy as np

from engine.animation.skeleton import Skeleton

CONTACT = 0.05     # planted within this share of the leg length above the foot's floor
SLOW = 0.3         # ... moving slower than this many leg lengths per second
FLOOR_PERCENTILE = 10.0
SETTLE = 0.05      # seconds: gaps in a contact this short are filled, contacts this short dropped


def foot_joints(sk: Skeleton, ankle: int) -> list[int]:
    """The ankle and every joint below it."""
    out = [ankle]
    for j in range(ankle + 1, len(sk)):
        if int(sk.parents[j]) in out:
            out.append(j)
    return out


def planted(sk: Skeleton, pos: np.ndarray, times: np.ndarray, ankle: int, leg_length: float) -> np.ndarray:
    """(F,) True where the foot under `ankle` is planted, from world positions (N, F, 3)."""
    feet = foot_joints(sk, ankle)
    heights = pos[feet, :, 1]
    low = np.argmin(heights, axis=0)
    frames = np.arange(pos.shape[1])
    lowest = heights[low, frames]
    floor = np.percentile(lowest, FLOOR_PERCENTILE)
    flat = pos[feet][:, :, [0, 2]]
    step = np.gradient(flat, times, axis=1) if len(times) > 1 else np.zeros_like(flat)
    speed = np.linalg.norm(step[low, frames], axis=-1)
    flags = (lowest - floor < CONTACT * leg_length) & (speed < SLOW * leg_length)
    dt = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    n = max(1, round(SETTLE / dt))
    return _drop_short(~_drop_short(~flags, n), n)


def runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) of every run of True."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], flags.astype(np.int8), [0]])))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def _drop_short(flags: np.ndarray, n: int) -> np.ndarray:
    """`flags` with every run of True shorter than n frames cleared."""
    out = flags.copy()
    for a, b in runs(flags):
        if b - a < n:
            out[a:b] = False
    return out
