"""The contact tunings both contact solvers share (engine.physics.contacts' iterative
islands, engine.physics.coupled_kernel's direct ones): one slop, one position
correction (split impulses at a bounded push speed, and `drift`), one bounce threshold."""

from __future__ import annotations

import numpy as np

SLOP = 5e-5          # metres of penetration left alone (no jitter at rest)
BETA = 0.8           # share of the remaining penetration removed per step
BOUNCE_SPEED = 0.2   # m/s: slower approaches do not bounce (resting contacts stay resting)
PUSH_SPEED = 1.0     # m/s: overlaps are pushed apart no faster than this (never teleported)


TUNE = np.array([BOUNCE_SPEED, SLOP, BETA, PUSH_SPEED])   # engine.physics.contact_rules' tunings, in its order


def push_speed(depth: np.ndarray, h: float, cap: float = PUSH_SPEED) -> np.ndarray:
    """The split impulses' target speed per contact: BETA of the depth beyond SLOP per
    step, at most PUSH_SPEED (a deep overlap is undone over several steps, not in one);
    the rule compiled in engine.physics.contact_rules.speeds, which the compiled
    sub-steps call too."""
    from engine.physics.contact_rules import speeds

    return speeds(np.ascontiguousarray(depth, dtype=np.float64), float(h), TUNE, float(cap))[1]


def bounded(pv: np.ndarray) -> np.ndarray:
    """Pseudo-velocities (N, 3) of the push-out scaled so that no body moves faster than
    PUSH_SPEED (a stack of overlaps would otherwise add its contacts' speeds up);
    compiled in engine.physics.tuning_kernel, which the exact islands' kernel calls too."""
    from engine.physics.tuning_kernel import bounded_into

    pv = np.ascontiguousarray(pv, dtype=np.float64)
    out = np.empty_like(pv)
    bounded_into(pv, PUSH_SPEED, out)
    return out


def drift(x: np.ndarray, inv_mass: np.ndarray, dv: np.ndarray, gravity, h: float) -> np.ndarray:
    """Positions x (N, 3) made to agree with the contacts' impulses, in place; returns the
    bodies moved. The integrator drifted every body by h^2 / 2 of gravity before the
    contacts acted; a contact force that acts over the whole step (resting, sliding)
    moves the body by h / 2 of its velocity change dv, so that much is added, with dv
    capped at what gravity gives in a step (|g| h): a hit's larger impulse is not a force
    over the step. This is what makes friction hold on a slope (no creep) and a resting
    body's reported velocity its true motion, in every island, jointed or not."""
    cap = 0.0 if gravity is None else float(np.linalg.norm(gravity)) * h
    if cap <= 0.0 or not len(x):
        return np.zeros(0, dtype=int)
    from engine.physics.tuning_kernel import drift_into

    moved = np.zeros(len(x), dtype=bool)
    drift_into(x, np.ascontiguousarray(inv_mass, dtype=np.float64), np.ascontiguousarray(dv, dtype=np.float64),
               cap, h, moved)
    return np.flatnonzero(moved)
