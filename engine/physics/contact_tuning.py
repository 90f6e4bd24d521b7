"""The contact tunings both contact solvers share (engine.physics.contacts' iterative
islands, engine.physics.contacts_exact's direct ones): one slop, one position
correction, one bounce threshold."""

from __future__ import annotations

import numpy as np

SLOP = 5e-5          # metres of penetration left alone (no jitter at rest)
BETA = 0.8           # share of the remaining penetration removed per step
BOUNCE_SPEED = 0.2   # m/s: slower approaches do not bounce (resting contacts stay resting)
PUSH_SPEED = 1.0     # m/s: overlaps are pushed apart no faster than this (never teleported)


def push_speed(depth: np.ndarray, h: float, cap: float = PUSH_SPEED) -> np.ndarray:
    """The split impulses' target speed per contact: BETA of the depth beyond SLOP per
    step, at most PUSH_SPEED (a deep overlap is undone over several steps, not in one)."""
    return np.minimum(np.where(depth > SLOP, BETA * (depth - SLOP) / h, 0.0), cap)


def bounded(pv: np.ndarray) -> np.ndarray:
    """Pseudo-velocities (N, 3) of the push-out scaled so that no body moves faster than
    PUSH_SPEED (a stack of overlaps would otherwise add its contacts' speeds up)."""
    size = np.sqrt(np.einsum("ij,ij->i", pv, pv))
    return pv * np.minimum(1.0, PUSH_SPEED / np.maximum(size, 1e-300))[:, None]
