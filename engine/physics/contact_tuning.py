"""The contact tunings both contact solvers share (engine.physics.contacts' iterative
islands, engine.physics.contacts_exact's direct ones): one slop, one position
correction (split impulses at a bounded push speed, and `drift`), one bounce threshold."""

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


def drift(x: np.ndarray, inv_mass: np.ndarray, dv: np.ndarray, gravity, h: float) -> np.ndarray:
    """Positions x (N, 3) made to agree with the contacts' impulses, in place; returns the
    bodies moved. The integrator drifted every body by h^2 / 2 of gravity before the
    contacts acted; a contact force that acts over the whole step (resting, sliding)
    moves the body by h / 2 of its velocity change dv, so that much is added, with dv
    capped at what gravity gives in a step (|g| h): a hit's larger impulse is not a force
    over the step. This is what makes friction hold on a slope (no creep) and a resting
    body's reported velocity its true motion, in every island, jointed or not."""
    if gravity is None:
        return np.zeros(0, dtype=int)
    cap = float(np.linalg.norm(gravity)) * h
    size = np.sqrt(np.einsum("ij,ij->i", dv, dv))
    moved = np.flatnonzero((size > 0.0) & (inv_mass > 0))
    if cap <= 0.0 or not len(moved):
        return np.zeros(0, dtype=int)
    scale = np.minimum(1.0, cap / size[moved])
    x[moved] += 0.5 * h * dv[moved] * scale[:, None]
    return moved
