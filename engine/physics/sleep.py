"""Resting islands go to sleep: an island (bodies joined by contacts, kept from step to
step: engine.physics.islands, and by joints, springs and motors: `links`) whose every
body (with a shape) has moved slower than LINEAR m/s and ANGULAR rad/s for STILL_FOR
seconds (FRAMES frames at 60 Hz; the frames a second makes at other frame times) stops
being simulated, each body held as a fixed one (its inverse mass set to 0, its
velocities to 0), so a settled pile, a ragdoll lying on the floor or a chain hanging
still costs next to nothing: the joints whose bodies are all held are left out of the
step (engine.physics.awake). A fixed body joins no island (a joint to it is a joint to
the world), so two chains hung from one beam sleep apart. An island with a motor never
sleeps (its motored bodies are never counted still): a motor has a target to reach.
An island a link left (a box bounced off it) is split first, when part of it is ready
to sleep, so the part at rest sleeps while the rest moves on.
The whole island wakes, joints and all, with its masses back, when a moving body's
bounds (grown by MARGIN and twice what it travels in the frame) reach any of its bodies,
the mouse grabs one, a joint or motor is added on one, one is removed, or the World API
sets one's velocity or pose (World.wake, set_velocity, set_pose): a pile never wakes
half way, with awake bodies pressed into sleeping ones, so waking adds no energy. The
rule reads only the state: runs stay bit-identical."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.physics.bodies import Bodies
from engine.physics.collide import Colliders
from engine.physics.islands import Islands, joined, split_marked
from engine.physics.sleep_kernel import count_still

LINEAR = 0.02    # m/s
ANGULAR = 0.05   # rad/s
STILL_FOR = 1.0  # seconds below the thresholds before an island sleeps ...
FRAMES = 60      # ... frames of it at 60 Hz (frames_for: at another frame time)
MARGIN = 0.02    # metres beyond the bounding spheres


@dataclass
class Sleep:
    inv_mass: np.ndarray    # (N,) each body's own inverse mass
    can_sleep: np.ndarray   # (N,) bool: has a shape, moves, drives no motor
    still: np.ndarray       # (N,) frames in a row below the thresholds
    asleep: np.ndarray      # (N,) bool
    group: np.ndarray | None = None   # (N,) the island each sleeper fell asleep in (-1: awake)

    def __post_init__(self) -> None:
        if self.group is None:
            self.group = np.full(len(self.asleep), -1, dtype=np.int64)


def make(b: Bodies, c: Colliders) -> Sleep:
    n = len(b)
    return Sleep(b.inv_mass.copy(), (c.kind >= 0) & (b.inv_mass > 0), np.zeros(n, dtype=int),
                 np.zeros(n, dtype=bool))


def links(w) -> tuple[np.ndarray, np.ndarray]:
    """World `w`'s joints, springs and motors as island links (a, b), b < 0 the world:
    what joins bodies into one island for sleep besides the contacts."""
    sp, m, j = w.params.springs, w.motors, w.joints
    parts = [(j.a, j.b)] + ([(sp.a, sp.b)] if sp is not None and len(sp) else []) + ([(m.a, m.b)] if len(m) else [])
    if len(parts) == 1:
        return j.a, j.b
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def held(s: Sleep) -> np.ndarray:
    """(N + 1,) bool: bodies that do not move this frame, asleep or fixed, and the world
    (the last entry, so index -1 reads it): a joint whose two sides are held is left out."""
    return np.append(s.asleep | (s.inv_mass <= 0), True)


def labels(moves: np.ndarray, label: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The contact islands `label` joined by the links (a, b) between two bodies that
    `moves` (N,) (a fixed body joins nothing): each body's sleep island, the smallest
    index in it."""
    if not len(a):
        return label
    moves = np.append(moves, False)
    ok = moves[a] & moves[b]
    return joined(label, a[ok], b[ok])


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


def own_mass(s: Sleep, b: Bodies, c: Colliders, k, inv_mass) -> None:
    """Bodies k given new inverse masses by their owner (a ragdoll's capsules going
    kinematic, 0, or limp again): their islands wake first (so nothing sleeps on a body
    that is placed, and waking cannot restore an old mass), then the new masses are the
    bodies' own, and only a dynamic body with a shape may sleep."""
    k = np.atleast_1d(np.asarray(k, dtype=np.int64))
    wake(s, b, k)
    b.inv_mass[k] = s.inv_mass[k] = inv_mass
    s.can_sleep[k] = (c.kind[k] >= 0) & (s.inv_mass[k] > 0)
    s.still[k] = 0


def before_frame(s: Sleep, b: Bodies, c: Colliders, dt: float) -> None:
    """Wake the sleepers a moving body is near, or can reach within this frame: the
    broadphase over bounds grown by MARGIN and twice what each body travels in the frame."""
    if not c.collisions or not np.count_nonzero(s.asleep):   # count_nonzero: a tenth of .any()'s cost
        return
    from engine.math import quat

    vv = speed2(b.v)
    moving = ~s.asleep & (b.inv_mass > 0) & ((vv > LINEAR * LINEAR) | (speed2(b.w) > ANGULAR * ANGULAR))
    if not moving.any():
        return
    grow = 0.5 * MARGIN + 2.0 * dt * np.sqrt(vv)
    pairs = c.candidates(b, quat.to_matrix(b.q), grow)
    i, j = pairs[:, 0], pairs[:, 1]
    hit = (s.asleep[i] & moving[j]) | (s.asleep[j] & moving[i])
    if hit.any():
        wake(s, b, np.concatenate([i[hit], j[hit]]))


def speed2(v: np.ndarray) -> np.ndarray:
    """Each row's squared length (N,) of (N, 3), summed x, y, z in turn as sleep_kernel's
    compiled count sums it (einsum's vector sums can round the last bit otherwise), so
    both stages judge a speed against the thresholds alike."""
    return v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2]


def frames_for(dt: float) -> int:
    """The still frames that make STILL_FOR seconds at frame time dt (FRAMES at 1/60 s)."""
    return max(1, int(round(STILL_FOR / dt)))


def after_frame(s: Sleep, b: Bodies, islands: Islands | None = None, linked=None, frames: int = FRAMES) -> None:
    """Count still frames; put the islands (`islands`: kept step to step; None: each body
    its own; `linked` (a, b): the joints' links joining them, see `links`) whose bodies
    have all been still for `frames` frames (`frames_for` the frame time) to sleep. A
    marked island (a link of it went away) with a body ready is split first, and its
    pieces judged. Where no body can sleep (all fixed or motored) there is nothing to
    count."""
    if not np.count_nonzero(s.can_sleep):
        return
    slow, s.still, ready = count_still(b.v, b.w, LINEAR * LINEAR, ANGULAR * ANGULAR, s.can_sleep, s.asleep,
                                       s.still, frames)
    if not ready:   # no body still long enough: none can tire (an island waits for its least still body)
        return
    n = len(s.still)
    if islands is None or len(islands) != n:
        label = np.arange(n)
    else:
        split_marked(islands, slow & (s.still >= frames))
        label = islands.label
    if linked is not None:
        label = labels(s.inv_mass > 0, label, *linked)
    ready = np.where(s.asleep, frames, np.where(slow, s.still, -1))   # sleepers do not hold an island back
    least = np.full(n, np.iinfo(np.int64).max)
    np.minimum.at(least, label, ready)
    tired = slow & (least[label] >= frames)
    if tired.any():
        s.asleep |= tired
        s.group[tired] = label[tired]
        b.inv_mass[tired] = 0.0
        b.v[tired] = 0.0
        b.w[tired] = 0.0
