"""Bodies that come and go while running: the physics resource's `add` and `remove`.

    ps = app.resources["physics"]
    e = app.world.create("crate", Transform(...), Shape(...), RigidBody(mass=2.0))
    ps.add(app, e)                    # it simulates from the next step
    ps.remove(app, e)                 # out of the simulation, with its joints, springs, limits

Every per-body array (bodies, shapes, sleep) grows or shrinks in place; indices after a
removed body move down by one in the joints, springs, limits, never-collide pairs and
each RigidBody's `index`. The broadphase starts its sort order afresh (one full sort),
the warm-start impulses and islands are dropped for one step, and the joints' band
pattern is rebuilt from the joints that remain (engine.builtins.physics_joints). `set_shape`
swaps a body's collider (and its inertia). Nothing else of the world is rebuilt.
"""

from __future__ import annotations

import numpy as np

from engine.components import Shape, Transform

_KINDS = {"sphere": 0, "box": 1, "capsule": 2}


def add(ps, app, entity: int) -> int:
    """Start simulating `entity` (it needs Transform and RigidBody; Shape to collide);
    returns its body index."""
    from engine.builtins.physics import RigidBody, body_inertia

    tr, rb = app.world.try_get(entity, Transform), app.world.try_get(entity, RigidBody)
    if tr is None or rb is None:
        raise ValueError(f"physics.add: entity '{_name(app, entity)}' needs a transform and a rigid_body")
    if entity in ps.entities:
        raise ValueError(f"physics.add: entity '{_name(app, entity)}' is simulated already")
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

    k = _index(ps, app, entity, "physics.remove")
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
    c = ps.colliders
    if c is not None:
        for field in ("kind", "half", "radius", "height", "restitution", "group"):
            setattr(c, field, getattr(c, field)[keep])
        c.never = frozenset((int(remap[i]), int(remap[j])) for i, j in c.never if k not in (i, j))
    s = ps.sleep
    if s is not None:
        for field in ("inv_mass", "can_sleep", "still", "asleep", "group"):
            setattr(s, field, getattr(s, field)[keep])
        s.group = np.where(s.group >= 0, remap[s.group], -1)
    _drop_joints(ps, k, remap)   # and the never-colliding pairs, from the joints left
    if c is not None:
        _reset(c)


def _drop_joints(ps, k: int, remap: np.ndarray) -> None:
    """Joints, springs, hinge and cone-twist limits on body k go; the others' body indices move down."""
    from engine.builtins.physics_joints import drop

    def on(obj) -> np.ndarray:
        return np.zeros(0, dtype=bool) if obj is None else (obj.a == k) | (obj.b == k)

    drop(ps, on(ps.joints), on(ps.params.springs), on(ps.limits), on(ps.cone_limits), remap)


def set_shape(ps, app, entity: int, shape: Shape | None) -> None:
    """A simulated body's shape (its collider, and its inertia unless its rigid_body gives
    one) replaced, added or (None) taken away from the next step; the body wakes."""
    from engine.builtins.physics import RigidBody, body_inertia
    from engine.builtins.physics_joints import refresh

    k = _index(ps, app, entity, "physics.set_shape")
    rb = app.world.get(entity, RigidBody)
    if shape is None:
        app.world.remove(entity, Shape)
    else:
        app.world.add(entity, shape)
    if not rb.fixed:
        ps.bodies.inertia[k] = body_inertia(rb, shape)
    c = ps.colliders
    if c is not None:
        c.kind[k] = _KINDS[shape.kind] if shape is not None else -1
        c.half[k] = shape.size / 2 if shape is not None else 0.0
        c.radius[k] = shape.radius if shape is not None else 0.0
        c.height[k] = shape.height if shape is not None else 0.0
        c.cache.pop("warm", None)   # its contacts are new
    if ps.sleep is not None:
        from engine.physics.sleep import wake

        wake(ps.sleep, ps.bodies, k)
    refresh(ps)


def _name(app, entity: int) -> str:
    return app.world.name_of(entity) or f"body_{entity}"


def _index(ps, app, entity: int, what: str) -> int:
    """The entity's body index (ValueError, one line, where it is not simulated)."""
    if entity not in ps.entities:
        raise ValueError(f"{what}: entity '{_name(app, entity)}' is not a simulated body")
    return ps.entities.index(entity)


def _reset(c) -> None:
    """The broadphase's order and the solver's warm start start afresh next step."""
    c.broad.resize(len(c.kind), c.skip)
    c.cache.pop("warm", None)
    c.cache.pop("island", None)
