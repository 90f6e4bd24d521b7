"""Resting bodies go to sleep: a body (with a shape, in no joint) that has moved slower
than LINEAR m/s and ANGULAR rad/s for FRAMES frames stops being simulated, held as a
fixed body (its inverse mass set to 0, its velocities to 0), so a settled stack costs
nothing. It wakes, with its own mass back, when a moving body comes within its bounding
sphere (plus MARGIN, plus twice what it can travel in the frame), or when the mouse
grabs it; the bodies it rests on and those on it
wake in turn as they are touched. The rule reads only the state, so runs stay
bit-identical."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.physics.bodies import Bodies
from engine.physics.collide import Colliders

LINEAR = 0.02    # m/s
ANGULAR = 0.05   # rad/s
FRAMES = 60      # one second at 60 Hz
MARGIN = 0.02    # metres beyond the bounding spheres


@dataclass
class Sleep:
    inv_mass: np.ndarray    # (N,) each body's own inverse mass
    can_sleep: np.ndarray   # (N,) bool: has a shape, moves, in no joint
    still: np.ndarray       # (N,) frames in a row below the thresholds
    asleep: np.ndarray      # (N,) bool


def make(b: Bodies, c: Colliders, jointed: np.ndarray) -> Sleep:
    n = len(b)
    return Sleep(b.inv_mass.copy(), (c.kind >= 0) & (b.inv_mass > 0) & ~jointed, np.zeros(n, dtype=int),
                 np.zeros(n, dtype=bool))


def wake(s: Sleep, b: Bodies, k) -> None:
    """Wake bodies k (an index or an index array)."""
    k = np.atleast_1d(k)
    k = k[s.asleep[k]]
    s.asleep[k] = False
    s.still[k] = 0
    b.inv_mass[k] = s.inv_mass[k]


def before_frame(s: Sleep, b: Bodies, c: Colliders, dt: float) -> None:
    """Wake the sleepers a moving body is near, or can reach within this frame."""
    if not s.asleep.any() or not len(c.pairs):
        return
    i, j = c.pairs[:, 0], c.pairs[:, 1]
    moving = ~s.asleep & (b.inv_mass > 0) & ((np.einsum("ij,ij->i", b.v, b.v) > LINEAR * LINEAR)
                                             | (np.einsum("ij,ij->i", b.w, b.w) > ANGULAR * ANGULAR))
    d = b.x[i] - b.x[j]
    reach = 2.0 * dt * np.sqrt(np.maximum(np.einsum("ij,ij->i", b.v[i], b.v[i]), np.einsum("ij,ij->i", b.v[j], b.v[j])))
    near = np.einsum("ij,ij->i", d, d) < (c.bound[i] + c.bound[j] + MARGIN + reach) ** 2
    hit = near & ((s.asleep[i] & moving[j]) | (s.asleep[j] & moving[i]))
    if hit.any():
        wake(s, b, np.concatenate([i[hit], j[hit]]))


def after_frame(s: Sleep, b: Bodies) -> None:
    """Count still frames; put bodies still for long enough to sleep."""
    slow = ((np.einsum("ij,ij->i", b.v, b.v) < LINEAR * LINEAR)
            & (np.einsum("ij,ij->i", b.w, b.w) < ANGULAR * ANGULAR) & s.can_sleep & ~s.asleep)
    s.still = np.where(slow, s.still + 1, 0)
    tired = slow & (s.still >= FRAMES)
    if tired.any():
        s.asleep |= tired
        b.inv_mass[tired] = 0.0
        b.v[tired] = 0.0
        b.w[tired] = 0.0
