"""Bodies that come and go while running: the arrays behind `World.add_body`, `remove`
and `set_shape`.

Every per-body array (bodies, shapes, sleep) grows or shrinks in place; indices after a
removed body move down by one in the joints, springs, limits and never-collide pairs.
The broadphase starts its sort order afresh (one full sort), the warm-start impulses are
dropped for one step, the islands (engine.physics.islands) keep theirs (a removed body's
island is marked for splitting), and the joints' band pattern is rebuilt from the
joints that remain (engine.physics.joints_live). Nothing else of the world is rebuilt.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.physics.shapes import BOX, CAPSULE, SPHERE

KINDS = {"sphere": SPHERE, "box": BOX, "capsule": CAPSULE}


@dataclass
class BodySpec:
    """One body as the World takes it: its shape (None: no collider), mass (0: fixed),
    pose, velocities, inertia (principal moments), bounce, friction, collision group and
    whether it is a bullet (continuous collision against moving bodies too)."""

    name: str
    shape: str | None = None
    half: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0
    height: float = 0.0
    mass: float = 1.0
    fixed: bool = False
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    angular_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray | None = None
    restitution: float = 0.0
    friction: float | None = None   # None: the world's
    group: str | None = None
    bullet: bool = False


def append(w, s: BodySpec) -> int:
    """Add body `s` to world `w`'s arrays; returns its index."""
    b = w.bodies
    k = len(b)
    inv = 0.0 if s.fixed else 1.0 / s.mass
    b.names.append(s.name)
    b.x = np.vstack([b.x, np.asarray(s.position, dtype=float)])
    b.q = np.vstack([b.q, np.asarray(s.rotation, dtype=float)])
    b.v = np.vstack([b.v, np.asarray(s.velocity, dtype=float)])
    b.w = np.vstack([b.w, np.asarray(s.angular_velocity, dtype=float)])
    b.inv_mass = np.append(b.inv_mass, inv)
    b.mass = np.append(b.mass, 0.0 if s.fixed else s.mass)
    b.inertia = np.vstack([b.inertia, s.inertia])
    w.jointed = np.append(w.jointed, False)
    c = w.colliders
    groups = c.cache.setdefault("group_names", {})
    c.kind = np.append(c.kind, KINDS[s.shape] if s.shape is not None else -1)
    c.half = np.vstack([c.half, np.asarray(s.half, dtype=float)])
    c.radius = np.append(c.radius, s.radius)
    c.height = np.append(c.height, s.height)
    c.restitution = np.append(c.restitution, s.restitution)
    c.mu = np.append(c.mu, c.friction if s.friction is None else s.friction)
    c.bullet = np.append(c.bullet, s.bullet)
    gid = -1 if s.group is None else groups.setdefault(s.group, 10_000 + len(groups))
    c.group = np.append(c.group, gid)
    reset(c)
    sl = w.sleep
    if sl is not None:
        sl.inv_mass = np.append(sl.inv_mass, inv)
        sl.can_sleep = np.append(sl.can_sleep, s.shape is not None and inv > 0)
        sl.still = np.append(sl.still, 0)
        sl.asleep = np.append(sl.asleep, False)
        sl.group = np.append(sl.group, -1)
    return k


def delete(w, k: int) -> None:
    """Take body k out of world `w`: its arrays' rows, and the joints, springs and limits on it."""
    from engine.physics.joints_live import drop

    b = w.bodies
    n = len(b)
    keep = np.arange(n) != k
    if w.sleep is not None:   # a removed sleeper's island wakes (what it held up may fall)
        from engine.physics.sleep import wake

        wake(w.sleep, b, k)
    remap = np.full(n + 1, -1)
    remap[np.flatnonzero(keep)] = np.arange(n - 1)
    remap[n] = -1   # the world (-1 indexes the last slot) stays the world
    del b.names[k]
    for name in ("x", "q", "v", "w", "inv_mass", "mass", "inertia"):
        setattr(b, name, getattr(b, name)[keep])
    c = w.colliders
    for name in ("kind", "half", "radius", "height", "restitution", "group", "mu", "bullet"):
        setattr(c, name, getattr(c, name)[keep])
    c.never = frozenset((int(remap[i]), int(remap[j])) for i, j in c.never if k not in (i, j))
    c.islands.keep(keep)
    sl = w.sleep
    if sl is not None:
        for name in ("inv_mass", "can_sleep", "still", "asleep", "group"):
            setattr(sl, name, getattr(sl, name)[keep])
        sl.group = np.where(sl.group >= 0, remap[sl.group], -1)

    def on(obj) -> np.ndarray:
        return np.zeros(0, dtype=bool) if obj is None else (obj.a == k) | (obj.b == k)

    drop(w, on(w.joints), on(w.params.springs), on(w.limits), on(w.cone_limits), remap, on(w.motors))
    reset(c, keyed=True)   # drop's refresh keyed the never-colliding pairs for the new count


def reshape(w, k: int, shape: str | None, half, radius: float, height: float, inertia) -> None:
    """Body k's collider replaced (None: none) and, unless None, its inertia; it wakes."""
    from engine.physics.joints_live import refresh

    if inertia is not None and w.bodies.mass[k] > 0:
        w.bodies.inertia[k] = inertia
    c = w.colliders
    c.kind[k] = KINDS[shape] if shape is not None else -1
    c.half[k] = half
    c.radius[k] = radius
    c.height[k] = height
    c.cache.pop("warm", None)   # its contacts are new
    c.cache.pop("coupled", None)
    if w.sleep is not None:
        from engine.physics.sleep import wake

        wake(w.sleep, w.bodies, k)
    refresh(w)


def reset(c, keyed: bool = False) -> None:
    """The broadphase's order and the solver's warm start start afresh next step; the
    pairs that never collide are keyed for the new body count unless `keyed` already."""
    c.broad.resize(len(c.kind), None if keyed else c.skip)
    c.islands.grow(len(c.kind))
    c.cache.pop("warm", None)
    c.cache.pop("coupled", None)   # the exact islands' warm start is keyed by body indices too
