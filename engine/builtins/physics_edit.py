"""Bodies that come and go while running: the physics resource's `add` and `remove`.

    ps = app.resources["physics"]
    e = app.world.create("crate", Transform(...), Shape(...), RigidBody(mass=2.0))
    ps.add(app, e)                    # it simulates from the next step
    ps.remove(app, e)                 # out of the simulation, with its joints, springs, limits

Every per-body array (bodies, shapes, sleep) grows or shrinks in place; indices after a
removed body move down by one in the joints, springs, limits, never-collide pairs and
each RigidBody's `index`. The broadphase starts its sort order afresh (one full sort),
the warm-start impulses and islands are dropped for one step, and the joints' band
pattern is rebuilt from the joints that remain (only where a removed body had joints or
bodies before it moved). Nothing else of the world is rebuilt.
"""

from __future__ import annotations

import numpy as np

from engine.components import Shape, Transform
from engine.physics import constraints as cons

_KINDS = {"sphere": 0, "box": 1, "capsule": 2}


def add(ps, app, entity: int) -> int:
    """Start simulating `entity` (it needs Transform and RigidBody; Shape to collide);
    returns its body index."""
    from engine.builtins.physics import RigidBody, body_inertia

    tr = app.world.get(entity, Transform)
    rb = app.world.get(entity, RigidBody)
    shape = app.world.try_get(entity, Shape)
    inert = body_inertia(rb, shape)
    b = ps.bodies
    k = len(b)
    inv = 0.0 if rb.fixed else 1.0 / rb.mass
    b.names.append(app.world.name_of(entity) or f"body_{entity}")
    b.x = np.vstack([b.x, np.asarray(tr.position, dtype=float)])
    b.q = np.vstack([b.q, np.asarray(tr.rotation, dtype=float)])
    b.v = np.vstack([b.v, np.asarray(rb.linear_velocity, dtype=float)])
    b.w = np.vstack([b.w, np.asarray(rb.angular_velocity, dtype=float)])
    b.inv_mass = np.append(b.inv_mass, inv)
    b.mass = np.append(b.mass, 0.0 if rb.fixed else rb.mass)
    b.inertia = np.vstack([b.inertia, inert])
    ps.entities.append(entity)
    rb.index = k
    ps.jointed = np.append(ps.jointed, False)
    c = ps.colliders
    if c is not None:
        groups = c.cache.setdefault("group_names", {})
        c.kind = np.append(c.kind, _KINDS[shape.kind] if shape is not None else -1)
        c.half = np.vstack([c.half, shape.size / 2 if shape is not None else np.zeros(3)])
        c.radius = np.append(c.radius, shape.radius if shape is not None else 0.0)
        c.height = np.append(c.height, shape.height if shape is not None else 0.0)
        c.restitution = np.append(c.restitution, rb.restitution)
        gid = -1 if rb.collision_group is None else groups.setdefault(rb.collision_group, 10_000 + len(groups))
        c.group = np.append(c.group, gid)
        _reset(c)
    s = ps.sleep
    if s is not None:
        s.inv_mass = np.append(s.inv_mass, inv)
        s.can_sleep = np.append(s.can_sleep, shape is not None and inv > 0)
        s.still = np.append(s.still, 0)
        s.asleep = np.append(s.asleep, False)
        s.group = np.append(s.group, -1)
    return k


def remove(ps, app, entity: int) -> None:
    """Stop simulating `entity`: its body, and the joints, springs and limits on it."""
    from engine.builtins.physics import RigidBody

    k = ps.entities.index(entity)
    b = ps.bodies
    n = len(b)
    keep = np.arange(n) != k
    if ps.sleep is not None:   # a removed sleeper's island wakes (what it held up may fall)
        from engine.physics.sleep import wake

        wake(ps.sleep, b, k)
    remap = np.full(n + 1, -1)
    remap[np.flatnonzero(keep)] = np.arange(n - 1)
    remap[n] = -1   # the world (-1 indexes the last slot) stays the world
    del b.names[k]
    for field in ("x", "q", "v", "w", "inv_mass", "mass", "inertia"):
        setattr(b, field, getattr(b, field)[keep])
    del ps.entities[k]
    rb = app.world.try_get(entity, RigidBody)
    if rb is not None:
        rb.index = -1
    for e in ps.entities[k:]:
        app.world.get(e, RigidBody).index -= 1
    _drop_joints(ps, k, remap)
    c = ps.colliders
    if c is not None:
        for field in ("kind", "half", "radius", "height", "restitution", "group"):
            setattr(c, field, getattr(c, field)[keep])
        c.skip = frozenset((int(remap[i]), int(remap[j])) for i, j in c.skip if k not in (i, j))
        _reset(c)
    s = ps.sleep
    if s is not None:
        for field in ("inv_mass", "can_sleep", "still", "asleep", "group"):
            setattr(s, field, getattr(s, field)[keep])
        s.group = np.where(s.group >= 0, remap[s.group], -1)


def _drop_joints(ps, k: int, remap: np.ndarray) -> None:
    """Joints, springs and hinge limits on body k go; the others' body indices move down."""
    j = ps.joints
    if len(j.kind):
        on = (j.a == k) | (j.b == k)
        ps.joints = cons.Joints(j.kind[~on], remap[j.a[~on]], remap[j.b[~on]], j.ra[~on], j.rb[~on], j.length[~on],
                                j.rb2[~on])
    sp = ps.params.springs
    if sp is not None and len(sp):
        on = (sp.a == k) | (sp.b == k)
        for field in ("a", "b", "ra", "rb", "length", "stiffness", "damping"):
            setattr(sp, field, getattr(sp, field)[~on])
        sp.a, sp.b = remap[sp.a], remap[sp.b]
    lim = ps.limits
    if lim is not None and len(lim):
        on = (lim.a == k) | (lim.b == k)
        for field in ("a", "b", "axis_b", "rest", "lo", "hi"):
            setattr(lim, field, getattr(lim, field)[~on])
        lim.a, lim.b = remap[lim.a], remap[lim.b]
    jointed = np.zeros(len(ps.bodies), dtype=bool)
    jj = ps.joints
    jointed[jj.a[jj.a >= 0]] = jointed[jj.b[jj.b >= 0]] = True
    ps.jointed = jointed


def _reset(c) -> None:
    """The broadphase's order and the solver's warm start start afresh next step."""
    c.broad.resize(len(c.kind), c.skip)
    c.cache.pop("warm", None)
    c.cache.pop("island", None)
