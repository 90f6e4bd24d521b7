"""Resting islands go to sleep: an island (bodies joined by contacts, kept from step to
step: engine.physics.islands) whose every body (with a shape, in no joint) has
moved slower than LINEAR m/s and ANGULAR rad/s for FRAMES frames stops being simulated,
each body held as a fixed one (its inverse mass set to 0, its velocities to 0), so a
settled pile costs nothing. An island a link left (a box bounced off it) is split first,
when part of it is ready to sleep, so the part at rest sleeps while the rest moves on.
The whole island wakes, with its masses back, when a moving body's bounds (grown by
MARGIN and twice what it travels in the frame) reach any of its bodies, or the mouse
grabs one: a pile never wakes half way, with awake bodies pressed into sleeping ones, so
waking adds no energy. The rule reads only the state: runs stay bit-identical."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.physics.bodies import Bodies
from engine.physics.collide import Colliders
from engine.physics.islands import Islands, split_marked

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
    group: np.ndarray | None = None   # (N,) the island each sleeper fell asleep in (-1: awake)

    def __post_init__(self) -> None:
        if self.group is None:
            self.group = np.full(len(self.asleep), -1, dtype=np.int64)


def make(b: Bodies, c: Colliders, jointed: np.ndarray) -> Sleep:
    n = len(b)
    return Sleep(b.inv_mass.copy(), (c.kind >= 0) & (b.inv_mass > 0) & ~jointed, np.zeros(n, dtype=int),
                 np.zeros(n, dtype=bool))


def wake(s: Sleep, b: Bodies, k) -> None:
    """Wake bodies k (an index or an index array) and every body of their islands."""
    k = np.atleast_1d(k)
    k = k[s.asleep[k]]
    if not len(k):
        return
    k = np.flatnonzero(s.asleep & np.isin(s.group, s.group[k]))
    s.asleep[k] = False
    s.still[k] = 0
    s.group[k] = -1
    b.inv_mass[k] = s.inv_mass[k]


def before_frame(s: Sleep, b: Bodies, c: Colliders, dt: float) -> None:
    """Wake the sleepers a moving body is near, or can reach within this frame: the
    broadphase over bounds grown by MARGIN and twice what each body travels in the frame."""
    if not c.collisions or not np.count_nonzero(s.asleep):   # count_nonzero: a tenth of .any()'s cost
        return
    from engine.math import quat

    moving = ~s.asleep & (b.inv_mass > 0) & ((np.einsum("ij,ij->i", b.v, b.v) > LINEAR * LINEAR)
                                             | (np.einsum("ij,ij->i", b.w, b.w) > ANGULAR * ANGULAR))
    if not moving.any():
        return
    grow = 0.5 * MARGIN + 2.0 * dt * np.sqrt(np.einsum("ij,ij->i", b.v, b.v))
    pairs = c.candidates(b, quat.to_matrix(b.q), grow)
    i, j = pairs[:, 0], pairs[:, 1]
    hit = (s.asleep[i] & moving[j]) | (s.asleep[j] & moving[i])
    if hit.any():
        wake(s, b, np.concatenate([i[hit], j[hit]]))


def after_frame(s: Sleep, b: Bodies, islands: Islands | None = None) -> None:
    """Count still frames; put the islands (`islands`: kept step to step; None: each body
    its own) whose bodies have all been still for long enough to sleep. A marked island
    (a link of it went away) with a body ready is split first, and its pieces judged.
    Where no body can sleep (a chain: all jointed) there is nothing to count."""
    if not np.count_nonzero(s.can_sleep):
        return
    slow = ((np.einsum("ij,ij->i", b.v, b.v) < LINEAR * LINEAR)
            & (np.einsum("ij,ij->i", b.w, b.w) < ANGULAR * ANGULAR) & s.can_sleep & ~s.asleep)
    s.still = np.where(slow, s.still + 1, 0)
    n = len(s.still)
    if islands is None or len(islands) != n:
        label = np.arange(n)
    else:
        split_marked(islands, slow & (s.still >= FRAMES))
        label = islands.label
    ready = np.where(s.asleep, FRAMES, np.where(slow, s.still, -1))   # sleepers do not hold an island back
    least = np.full(n, np.iinfo(np.int64).max)
    np.minimum.at(least, label, ready)
    tired = slow & (least[label] >= FRAMES)
    if tired.any():
        s.asleep |= tired
        s.group[tired] = label[tired]
        b.inv_mass[tired] = 0.0
        b.v[tired] = 0.0
        b.w[tired] = 0.0
