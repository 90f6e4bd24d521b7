"""Joints that come and go while running: `World.add_joint` and `remove_joint`, and the
rows each `joints:` entry becomes (shared with the scene's load).

    k = world.add_joint("ball", link3, link2, anchor_a=[0, 0.1, 0], anchor_b=[0, -0.1, 0])
    world.remove_joint(k)

A joint's id is its place in the scene's `joints:` list for the joints loaded with the
scene; each added joint takes the next number. Ids are never reused. A spec takes the
same keys as a `joints:` entry. Its length defaults to the distance now, and a hinge's
limits count from the pose now. Where the joint does not hold now, the bodies move to
the nearest pose where every joint holds. The velocities are always projected onto the
joints (once for all the joints added before the next step or read of them: `settle`),
so a joint that engages while its bodies move takes out the velocity along it (an
inelastic catch). The joints' arrays grow or shrink in place, and their pattern is
rebuilt from the joints now present (engine.physics.joint_pattern: the rows' least-fill
elimination order, near-linear in their number). The islands follow on the next step.
Bodies, contacts, the broadphase and the warm start are kept.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.physics import constraints as cons
from engine.physics.bodies import Bodies
from engine.physics.limits import concat_limits

SPRING_FIELDS = ("a", "b", "ra", "rb", "length", "stiffness", "damping")
LIMIT_FIELDS = ("a", "b", "axis_b", "rest", "lo", "hi")
CONE_FIELDS = ("a", "b", "axis_a", "axis_b", "ref_a", "ref_b", "swing", "twist_lo", "twist_hi")
HOLD = 1e-6   # metres: a joint further off than this moves its bodies onto it


@dataclass
class Owners:
    """Which joint id each entry of the joints, springs, hinge limits and cone-twist
    limits came from (a ragdoll's whole set of joints shares one id)."""

    joints: np.ndarray                          # (K,) a hinge is two entries: its ball and its align
    springs: np.ndarray                         # (S,)
    limits: np.ndarray                          # (L,)
    cones: np.ndarray                           # (C,)
    specs: dict = field(default_factory=dict)   # id -> JointSpec, the joints present
    next: int = 0                               # the id the next added joint takes


def entries(s, ia: int, ib: int) -> tuple[list[tuple], tuple | None, tuple | None, tuple | None]:
    """A JointSpec between bodies ia and ib (-1: the world) as its rows for cons.Joints
    (kind, a, b, ra, rb, length (NaN: the distance at load), rb2), its spring, its hinge
    limit and its swing-and-twist limit (each None where it has none)."""
    if s.type == "spring":
        return [], (ia, ib, np.asarray(s.anchor_a, dtype=float), np.asarray(s.anchor_b, dtype=float), s.length,
                    s.stiffness, s.damping), None, None
    rows = cons.joint_rows(s.type, ia, ib, s.anchor_a, s.anchor_b, s.axis_a, s.axis_b,
                           s.length if s.length is not None else np.nan)
    limit = cone = None
    if s.swing is not None or s.twist is not None:
        cone = (ia, ib, np.asarray(s.axis_a, dtype=float), s.swing, s.twist)
    if s.type == "hinge" and s.limits is not None:
        limit = (ia, ib, np.asarray(s.axis_b, dtype=float) / np.linalg.norm(s.axis_b),
                 np.radians(s.limits[0]), np.radians(s.limits[1]))
    return rows, None, limit, cone


def _concat(cls, old, new, names: tuple[str, ...]):
    return cls(*(np.concatenate([getattr(old, f), getattr(new, f)]) for f in names))


def _spec(spec):
    """A JointSpec from a spec or a mapping of a `joints:` entry's keys (ValueError if bad)."""
    from engine.core.schema import Lines, build
    from engine.errors import EngineError
    from engine.physics.joint_spec import JointSpec

    if isinstance(spec, JointSpec):
        return spec
    try:
        return build(JointSpec, spec, ("joint",), Lines("add_joint"))
    except EngineError as exc:
        raise ValueError(f"add_joint: {exc.message}") from None


def _same(s, t) -> bool:
    """The same type of joint between the same bodies at the same anchors (either way round)."""
    if s.type != t.type:
        return False
    ends = (s.a, s.b, np.asarray(s.anchor_a), np.asarray(s.anchor_b))
    for a, b, ra, rb in ((t.a, t.b, t.anchor_a, t.anchor_b), (t.b, t.a, t.anchor_b, t.anchor_a)):
        if (a, b) == ends[:2] and np.allclose(ra, ends[2], atol=1e-9) and np.allclose(rb, ends[3], atol=1e-9):
            return True
    return False


def add_joint(ps, spec) -> int:
    """Join two simulated bodies (or a body and the world) from the next step; returns the
    joint's id. ValueError, one line, for a bad spec, an unknown body or a duplicate."""
    s = _spec(spec)
    index = {nm: i for i, nm in enumerate(ps.bodies.names)}
    for side in (s.a, s.b):
        if side != "world" and side not in index:
            raise ValueError(f"add_joint: no simulated rigid body named '{side}'")
    ia, ib = (-1 if side == "world" else index[side] for side in (s.a, s.b))
    if ia == ib:
        raise ValueError(f"add_joint: a joint needs two different bodies (got '{s.a}' twice)")
    own = ps.owners
    ends = {s.a, s.b}
    dup = next((k for k, t in own.specs.items() if t.type == s.type and {t.a, t.b} == ends and _same(s, t)), None)
    if dup is not None:
        raise ValueError(f"add_joint: a {s.type} joint between '{s.a}' and '{s.b}' at these anchors "
                         f"exists already (joint {dup})")
    rows, spring, limit, cone = entries(s, ia, ib)
    b = ps.bodies
    new = cons.from_rows(rows, b.x, b.q)
    if np.any(new.length[new.kind == cons.DISTANCE] <= 0):
        raise ValueError("add_joint: a distance joint of zero length")
    if ps.sleep is not None:
        from engine.physics.sleep import wake

        wake(ps.sleep, b, np.array([k for k in (ia, ib) if k >= 0]))
    k = own.next
    own.next += 1
    own.specs[k] = s
    if rows:
        ps.joints = cons.concat(ps.joints, new)
        own.joints = np.append(own.joints, np.full(len(rows), k))
    if spring is not None:
        from engine.physics.springs import Springs

        one = springs_of([spring], b)
        ps.params.springs = one if ps.params.springs is None else _concat(Springs, ps.params.springs, one,
                                                                           SPRING_FIELDS)
        own.springs = np.append(own.springs, k)
    if limit is not None:

        ps.limits = concat_limits(ps.limits, limits_of([limit], b))
        own.limits = np.append(own.limits, k)
    if cone is not None:
        ps.cone_limits = concat_limits(ps.cone_limits, cones_of([cone], b))
        own.cones = np.append(own.cones, k)
    refresh(ps)
    if rows:
        _hold(ps, k)
    if s.motor is not None:
        motor_of(ps, k, s, ia, ib)
    return k


def motor_of(ps, k: int, s, ia: int, ib: int) -> None:
    """Joint k's motor (spec `s.motor`) on bodies ia, ib, its angle 0 the pose now."""
    from engine.physics.motors import attach

    attach(ps.motors, k, s.motor, ia, ib, ps.bodies.q, s.axis_b if s.type == "hinge" else None)
    refresh(ps)


def _hold(ps, k: int) -> None:
    """Bodies onto the joints where joint k does not hold now; velocities onto them at the
    next step or read of the World's velocities (`settle`: a tree of N joints added one by
    one is projected once, not N times, each over all the joints)."""
    from engine.physics.integrators import Params, project_positions
    from engine.physics.joint_pattern import quiet

    b, j = ps.bodies, ps.joints
    off = float(np.abs(cons.violation(j, b.x, b.q)).max())
    if off > HOLD:
        x, q = b.x, b.q
        with quiet():
            project_positions(b, j, Params(np.zeros(3), max_iterations=100))
        left = float(np.abs(cons.violation(j, b.x, b.q)).max())
        if not left < HOLD:
            b.x, b.q = x, q
            remove_joint(ps, k)
            raise ValueError(f"add_joint: the joints cannot all hold at once with this one (off by {off:.3g} m, "
                             f"{left:.3g} after projecting); check its anchors and length")
    ps.unprojected = True


def settle(ps) -> None:
    """The velocities onto the joints where one was added since the last call (add_joint's
    inelastic catch, for all those added since at once); World.step and the World's calls
    that read or change velocities, poses, shapes or bodies run it first, so what they see
    is what a projection at each add_joint would have left."""
    if not ps.unprojected:
        return
    ps.unprojected = False
    if len(ps.joints.kind):
        from engine.physics.integrators import project_velocities

        project_velocities(ps.bodies, ps.joints)


def remove_joint(ps, k: int) -> None:
    """Take joint `k` (its id) out from the next step: its rows, spring and limit."""
    own = ps.owners
    if k not in own.specs:
        present = ", ".join(str(i) for i in sorted(own.specs)) or "none"
        raise ValueError(f"remove_joint: no joint {k} (joints now: {present})")
    on = np.unique(np.concatenate([ps.joints.a[own.joints == k], ps.joints.b[own.joints == k],
                                   ps.motors.a[ps.motors.owner == k], ps.motors.b[ps.motors.owner == k]]))
    drop(ps, own.joints == k, own.springs == k, own.limits == k, own.cones == k, motors=ps.motors.owner == k)
    if ps.sleep is not None:
        from engine.physics.sleep import wake

        wake(ps.sleep, ps.bodies, on[on >= 0])


def drop(ps, joints: np.ndarray, springs: np.ndarray, limits: np.ndarray, cones: np.ndarray,
         remap: np.ndarray | None = None, motors: np.ndarray | None = None) -> None:
    """Drop the masked joint, spring, limit and motor entries; `remap` (old body -> new,
    with remap[-1] = -1) renumbers the bodies of those left after a body was removed."""
    from engine.physics.motors import keep as keep_motors

    own = ps.owners
    if motors is not None and len(motors):
        keep_motors(ps.motors, ~motors, remap)
    elif remap is not None:
        keep_motors(ps.motors, np.ones(len(ps.motors), dtype=bool), remap)

    def keep(obj, names, mask, body=("a", "b")):
        for f in names:
            setattr(obj, f, getattr(obj, f)[~mask])
        if remap is not None:
            for f in body:
                setattr(obj, f, remap[getattr(obj, f)])

    j = ps.joints
    ps.joints = cons.Joints(*(getattr(j, f)[~joints] for f in cons.FIELDS))
    if remap is not None:
        ps.joints = cons.Joints(*(remap[getattr(ps.joints, f)] if f in ("a", "b") else getattr(ps.joints, f)
                                  for f in cons.FIELDS))
    own.joints = own.joints[~joints]
    if ps.params.springs is not None:
        keep(ps.params.springs, SPRING_FIELDS, springs)
        own.springs = own.springs[~springs]
    if ps.limits is not None:
        keep(ps.limits, LIMIT_FIELDS, limits)
        own.limits = own.limits[~limits]
    if ps.cone_limits is not None:
        keep(ps.cone_limits, CONE_FIELDS, cones)
        own.cones = own.cones[~cones]
    alive = (set(own.joints.tolist()) | set(own.springs.tolist()) | set(own.limits.tolist())
             | set(own.cones.tolist()) | set(ps.motors.owner.tolist()))
    own.specs = {k: s for k, s in own.specs.items() if k in alive}
    refresh(ps)


def refresh(ps) -> None:
    """What follows from the joints: the jointed bodies, the pairs that never collide (and
    the broadphase's copy), which bodies may sleep."""
    n = len(ps.bodies)
    j = ps.joints
    jointed = np.zeros(n, dtype=bool)
    jointed[j.a[j.a >= 0]] = jointed[j.b[j.b >= 0]] = True
    ps.jointed = jointed
    c = ps.colliders
    if c is not None:
        c.skip = frozenset((min(x, y), max(x, y)) for x, y in zip(j.a.tolist(), j.b.tolist(), strict=True)
                           if x >= 0 and y >= 0) | c.never
        c.broad.n = n
        c.broad.set_skip(c.skip)
        if ps.sleep is not None:   # motor-driven bodies never sleep (nor, so, their islands)
            motored = np.zeros(n + 1, dtype=bool)
            motored[ps.motors.a] = motored[ps.motors.b] = True
            ps.sleep.can_sleep = (c.kind >= 0) & (ps.sleep.inv_mass > 0) & ~motored[:n]


def limits_of(specs: list, bodies: Bodies):
    """The hinges' limits as arrays, with each hinge's start pose (its angle 0)."""
    from engine.physics.limits import HingeLimits, relative

    a = np.array([h[0] for h in specs], dtype=int)
    b = np.array([h[1] for h in specs], dtype=int)
    return HingeLimits(a, b, np.array([h[2] for h in specs]).reshape(-1, 3), relative(a, b, bodies.q).reshape(-1, 4),
                       np.array([h[3] for h in specs]), np.array([h[4] for h in specs]))


def springs_of(specs: list, bodies: Bodies):
    """The `spring` entries as arrays; a rest length left out is the distance at load."""
    from engine.physics.springs import Springs, stretch

    if not specs:
        return None
    sp = Springs(*(np.array([s[k] for s in specs]) for k in range(4)), np.zeros(len(specs)),
                 np.array([s[5] for s in specs]), np.array([s[6] for s in specs]))
    at_load = stretch(sp, bodies.x, bodies.q)   # with rest length 0: the length now
    sp.length = np.array([s[4] if s[4] is not None else at_load[k] for k, s in enumerate(specs)], dtype=float)
    return sp


def cones_of(specs: list, bodies: Bodies):
    """The ball joints' swing and twist limits (a, b, axis_a, swing, twist in degrees),
    their zero the pose now (None: none)."""
    if not specs:
        return None
    from engine.physics.cone_twist import at_start, radians

    swing, lo, hi = radians([s[3] for s in specs], [s[4] for s in specs])
    return at_start([s[0] for s in specs], [s[1] for s in specs], [s[2] for s in specs], bodies.q, swing, lo, hi)

