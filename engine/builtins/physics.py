"""Physics as a plugin: `rigid_body` components, the scene's `physics:` settings and
`joints:` list. Each fixed step runs `substeps` steps of the chosen integrator in the
schedule's `simulate` stage (after the game plugins' `update` and the characters'
`animate` and `edit_pose`), then writes the bodies back into their transforms in `post`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from engine.builtins.physics_draw import debug_draw, plot  # noqa: F401  (hooks: registered with this module)
from engine.builtins.physics_joints import Owners, cones_of, entries, limits_of, springs_of
from engine.components import Shape, Transform
from engine.errors import EngineError, StateError
from engine.physics import constraints as cons
from engine.physics.bodies import MASS_RANGE, Bodies, shape_inertia
from engine.plugins import hookimpl
from engine.schedule import step


@dataclass
class RigidBody:
    """A rigid body: mass (kg), fixed bodies never move; initial velocities (world frame);
    principal inertia (kg m^2) from the entity's shape unless given."""

    mass: float = 1.0
    fixed: bool = False
    linear_velocity: tuple[float, float, float] = field(default_factory=lambda: np.zeros(3))
    angular_velocity: tuple[float, float, float] = field(default_factory=lambda: np.zeros(3))
    inertia: tuple[float, float, float] | None = None
    restitution: float = 0.0           # bounce, 0 (none) to 1 (elastic); a pair uses the larger
    collision_group: str | None = None  # bodies in the same group pass through each other
    index: int = field(default=-1, init=False)

    def __post_init__(self) -> None:
        if not self.fixed and not MASS_RANGE[0] <= self.mass <= MASS_RANGE[1]:
            raise ValueError(f"mass must lie in [{MASS_RANGE[0]:g}, {MASS_RANGE[1]:g}] kg (got {self.mass}); "
                             f"use fixed: true for a static body")
        if self.inertia is not None and np.any(np.asarray(self.inertia) <= 0):
            raise ValueError("inertia must be three moments above 0 (a singular inertia cannot turn)")
        if not 0.0 <= self.restitution <= 1.0:
            raise ValueError(f"restitution must lie in [0, 1] (got {self.restitution})")


@dataclass
class PhysicsSettings:
    """The scene's `physics:` section."""

    gravity: tuple[float, float, float] = field(default_factory=lambda: np.array([0.0, -9.81, 0.0]))
    integrator: Literal["rattle", "damped_euler", "symplectic_euler", "rk4"] = "rattle"
    substeps: int = 4
    damping: float = 0.0
    ks: float = 0.0
    kd: float = 0.0
    tolerance: float = 1e-10   # metres: SHAKE iterates until every joint is this close
    floor: bool = True
    friction: float = 0.5
    collisions: bool = True   # body-body contacts (the floor is `floor`)
    sleep: bool = True        # resting bodies stop being simulated until something moves near

    def __post_init__(self) -> None:
        if self.friction < 0:
            raise ValueError("friction must be 0 or more")
        if self.substeps < 1:
            raise ValueError("substeps must be at least 1")
        if self.damping < 0 or self.ks < 0 or self.kd < 0:
            raise ValueError("damping, ks and kd must be 0 or more")


@dataclass
class JointSpec:
    """One entry of `joints:`: a ball joint, a distance rod, a hinge or a spring between
    body `a` and body `b` (`world` for a fixed point), at anchors given in each body's
    frame (world coordinates on the world side); `length` defaults to the distance at
    load; a hinge turns about `axis_a` (in a's frame), kept along `axis_b` (in b's
    frame), within `limits` if given; a spring pulls with `stiffness` and `damping`."""

    type: Literal["ball", "distance", "hinge", "spring"]
    a: str
    b: str = "world"
    anchor_a: tuple[float, float, float] = field(default_factory=lambda: np.zeros(3))
    anchor_b: tuple[float, float, float] = field(default_factory=lambda: np.zeros(3))
    length: float | None = None
    axis_a: tuple[float, float, float] = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    axis_b: tuple[float, float, float] = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    limits: tuple[float, float] | None = None   # hinge: [lowest, highest] angle, degrees from the start pose
    swing: float | None = None                  # ball: the cone's half angle about axis_a, degrees
    twist: tuple[float, float] | None = None    # ball: [lowest, highest] turn about axis_a, degrees
    stiffness: float = 0.0                      # spring: N/m (a spring is a force, not a constraint)
    damping: float = 0.0                        # spring: N s/m along the spring

    def __post_init__(self) -> None:
        if self.type == "hinge" and (np.linalg.norm(self.axis_a) < 1e-9 or np.linalg.norm(self.axis_b) < 1e-9):
            raise ValueError("a hinge axis of zero length")
        if self.length is not None and not self.length >= 0:
            raise ValueError(f"length must be 0 m or more (got {self.length})")
        if self.type == "spring" and not (self.stiffness > 0 and self.damping >= 0):
            raise ValueError(f"a spring needs stiffness > 0 and damping >= 0 "
                             f"(got {self.stiffness:g}, {self.damping:g})")
        if self.swing is not None or self.twist is not None:
            from engine.physics.cone_twist import check

            if self.type != "ball":
                raise ValueError("swing and twist limits belong to a ball joint")
            if np.linalg.norm(self.axis_a) < 1e-9:
                raise ValueError("a twist axis of zero length")
            check(self.swing, self.twist)
        if self.limits is not None:
            lo, hi = (float(v) for v in self.limits)
            if self.type != "hinge":
                raise ValueError("limits belong to a hinge joint")
            if not (np.isfinite(lo) and np.isfinite(hi) and -180.0 < lo <= 0.0 <= hi < 180.0):
                raise ValueError(f"hinge limits must satisfy -180 < lowest <= 0 <= highest < 180 degrees "
                                 f"(the start pose is 0; got [{lo:g}, {hi:g}])")


@dataclass
class PhysicsState:
    bodies: Bodies
    entities: list[int]
    joints: cons.Joints
    params: Any
    integrator: Any
    settings: PhysicsSettings
    colliders: Any = None
    limits: Any = None     # engine.physics.limits.HingeLimits
    jointed: Any = None    # (N,) bool: bodies in a joint (contacts on them need the joints re-projected)
    sleep: Any = None      # engine.physics.sleep.Sleep, or None where sleeping is off
    owners: Any = None     # engine.builtins.physics_joints.Owners: the joint id of each entry
    cone_limits: Any = None  # engine.physics.cone_twist.ConeTwistLimits (ragdolls' ball joints)
    couple_joints: bool = False  # solve the joints with the contacts and limits in one system (ragdolls)

    def add(self, app, entity: int) -> int:
        """Start simulating an entity with a transform and a rigid_body (and a shape to
        collide) while running; returns its body index (engine.builtins.physics_edit)."""
        from engine.builtins.physics_edit import add

        return add(self, app, entity)

    def remove(self, app, entity: int) -> None:
        """Stop simulating an entity: its body and the joints, springs and limits on it."""
        from engine.builtins.physics_edit import remove

        remove(self, app, entity)

    def add_joint(self, app, spec) -> int:
        """Join bodies while running (a JointSpec or a mapping of a `joints:` entry's keys);
        returns the joint's id (engine.builtins.physics_joints)."""
        from engine.builtins.physics_joints import add_joint

        return add_joint(self, app, spec)

    def remove_joint(self, app, joint: int) -> None:
        """Take out the joint with this id (a scene joint's id is its place in `joints:`)."""
        from engine.builtins.physics_joints import remove_joint

        remove_joint(self, app, joint)

    def set_shape(self, app, entity: int, shape: Shape | None) -> None:
        """Give a simulated body a new shape (None: none) while running; its inertia follows
        unless its rigid_body gives one (engine.builtins.physics_edit)."""
        from engine.builtins.physics_edit import set_shape

        set_shape(self, app, entity, shape)


def body_inertia(rb: RigidBody, shape: Shape | None) -> np.ndarray:
    """Principal moments: given, else from the shape, else a 0.1 m ball's."""
    if rb.inertia is not None:
        return np.asarray(rb.inertia, dtype=float)
    if shape is not None:
        return shape_inertia(shape.kind, rb.mass, shape.size, shape.radius, shape.height)
    return np.full(3, 0.4 * rb.mass * 0.1 ** 2)


@hookimpl
def register_components(registry):
    registry.component("rigid_body", RigidBody)
    registry.section("physics", PhysicsSettings)
    registry.section("joints", list[JointSpec])


@hookimpl(tryfirst=True)
def scene_loaded(app):
    ents = list(app.world.query(Transform, RigidBody))
    if not ents and "physics" not in app.sections:
        return
    names, x, q, v, w, inv_m, inertia, ids = [], [], [], [], [], [], [], []
    for k, (entity, tr, rb) in enumerate(ents):
        rb.index = k
        inert = body_inertia(rb, app.world.try_get(entity, Shape))
        names.append(app.world.name_of(entity) or f"body_{entity}")
        ids.append(entity)
        x.append(tr.position)
        q.append(tr.rotation)
        v.append(rb.linear_velocity)
        w.append(rb.angular_velocity)
        inv_m.append(0.0 if rb.fixed else 1.0 / rb.mass)
        inertia.append(inert)
    n = len(names)
    bodies = Bodies(names, np.array(x).reshape(n, 3), np.array(q).reshape(n, 4), np.array(v).reshape(n, 3),
                    np.array(w).reshape(n, 3), np.array(inv_m), np.array(inertia).reshape(n, 3))
    specs = app.sections.get("joints", [])
    index = {nm: i for i, nm in enumerate(names)}
    rows, hinge_limits, springs, cones, owner = [], [], [], [], ([], [], [], [])
    for i, s in enumerate(specs):
        where = ("joints", i)
        for side in (s.a, s.b):
            if side != "world" and side not in index:
                raise app.scene.lines.error(where, f"joints.{i}: no rigid body named '{side}'")
        ia = -1 if s.a == "world" else index[s.a]
        ib = -1 if s.b == "world" else index[s.b]
        if ia < 0 and ib < 0:
            raise app.scene.lines.error(where, f"joints.{i}: a joint needs at least one body")
        mine, spring, limit, cone = entries(s, ia, ib)
        rows += mine
        owner[0].extend([i] * len(mine))
        for store, got, mark in ((springs, spring, owner[1]), (hinge_limits, limit, owner[2]), (cones, cone, owner[3])):
            if got is not None:
                store.append(got)
                mark.append(i)
    joints = cons.from_rows(rows, bodies.x, bodies.q)
    if len(rows):
        if np.any(joints.length[joints.kind == cons.DISTANCE] <= 0):
            raise app.scene.lines.error(("joints",), "joints: a distance joint of zero length")
        off = np.abs(cons.violation(joints, bodies.x, bodies.q)).max()
        if off > 1e-6:  # start from the nearest pose where they hold (a step from here could explode)
            from engine.core.system import log
            from engine.physics.band_system import quiet
            from engine.physics.integrators import Params, project_positions

            with quiet():
                project_positions(bodies, joints, Params(np.zeros(3), max_iterations=100))
            left = np.abs(cons.violation(joints, bodies.x, bodies.q)).max()
            if not left < 1e-6:
                raise EngineError(f"physics: the joints cannot all hold at once (off by {off:.3g} m in the start "
                                  f"pose, {left:.3g} after projecting); check their anchors and lengths",
                                  app.scene.path)
            log.warning("physics: the joints did not hold in the scene's start pose (off by %.3g); the bodies "
                        "start from the nearest pose where they do", off)
            for k, (_, tr, _) in enumerate(ents):
                tr.position, tr.rotation = bodies.x[k].copy(), bodies.q[k].copy()
    from engine.physics.integrators import INTEGRATORS, Params  # scipy: only for physics scenes

    st: PhysicsSettings = app.sections.get("physics") or PhysicsSettings()
    params = Params(np.asarray(st.gravity, dtype=float), st.damping, st.ks, st.kd, st.tolerance,
                    springs=springs_of(springs, bodies))
    colliders = _colliders(app, ents, ids, joints, st)
    limits = limits_of(hinge_limits, bodies)
    jointed = np.zeros(n, dtype=bool)
    jointed[joints.a[joints.a >= 0]] = jointed[joints.b[joints.b >= 0]] = True
    from engine.physics import sleep

    app.resources["physics"] = PhysicsState(bodies, ids, joints, params, INTEGRATORS[st.integrator], st,
                                            colliders, limits, jointed,
                                            sleep.make(bodies, colliders, jointed) if st.sleep else None,
                                            Owners(*(np.array(o, dtype=int) for o in owner), dict(enumerate(specs)),
                                                   len(specs)),
                                            cones_of(cones, bodies))


def _colliders(app, ents: list, ids: list[int], joints: cons.Joints, st: PhysicsSettings):
    """Shapes for the contact solver: the floor, and the pairs that may touch (bodies in
    one joint or one collision group never do; none where no body has a shape)."""
    from engine.physics.collide import BOX, CAPSULE, SPHERE, Colliders

    kinds = {"sphere": SPHERE, "box": BOX, "capsule": CAPSULE}
    shapes = [app.world.try_get(e, Shape) for e in ids]
    bodies_rb = [rb for _, _, rb in ents]
    n = len(ids)
    groups = {g: k for k, g in enumerate(sorted({r.collision_group for r in bodies_rb} - {None}))}
    joined = frozenset((min(x, y), max(x, y)) for x, y in zip(joints.a.tolist(), joints.b.tolist(), strict=True)
                       if x >= 0 and y >= 0)
    colliders = Colliders(
        kind=np.array([kinds[s.kind] if s is not None else -1 for s in shapes], dtype=int),
        half=np.array([s.size / 2 if s is not None else np.zeros(3) for s in shapes]).reshape(n, 3),
        radius=np.array([s.radius if s is not None else 0.0 for s in shapes]),
        height=np.array([s.height if s is not None else 0.0 for s in shapes]), friction=st.friction,
        restitution=np.array([r.restitution for r in bodies_rb]), floor=st.floor, skip=joined,
        group=np.array([groups.get(r.collision_group, -1) for r in bodies_rb], dtype=int),
        collisions=st.collisions)
    colliders.cache["group_names"] = groups   # bodies added while running join the same groups
    return colliders


@step("simulate")
def simulate(app, dt):
    """`substeps` integrator steps with contacts, joints and the mouse spring."""
    ps: PhysicsState | None = app.resources.get("physics")
    if ps is None:
        return
    h = dt / ps.settings.substeps
    b = ps.bodies
    if ps.sleep is not None:
        from engine.physics import sleep

        sleep.before_frame(ps.sleep, b, ps.colliders, dt)
    spring = _mouse_spring(app, ps)
    with np.errstate(all="ignore"):  # a body gone non-finite is reported below, by name
        for _ in range(ps.settings.substeps):
            if spring is not None:
                spring()
            ps.integrator(b, ps.joints, ps.params, h)
            if ps.colliders is not None:
                _contacts_and_joints(ps, b, h)
    ps.params.extra_force = ps.params.extra_torque = None
    if ps.sleep is not None:
        sleep.after_frame(ps.sleep, b, None if ps.colliders is None else ps.colliders.cache.get("island"))
    with np.errstate(all="ignore"):  # a speed whose square overflows counts as non-finite too
        bad = ~(np.all(np.isfinite(b.x), axis=1) & np.isfinite(np.sum(b.v * b.v, axis=1))
                & np.isfinite(np.sum(b.w * b.w, axis=1)) & np.all(np.isfinite(b.q), axis=1))
    if np.any(bad):
        first = b.names[int(np.flatnonzero(bad)[0])]
        raise StateError(f"physics: body '{first}' went non-finite at frame {app.frame + 1} "
                          f"(integrator {ps.settings.integrator}, dt {h:g} s); the run stops here", app.scene.path)


@step("post")
def write_back(app, dt):
    """The bodies' positions and orientations into their entities' transforms."""
    ps: PhysicsState | None = app.resources.get("physics")
    if ps is None:
        return
    b = ps.bodies
    for k, entity in enumerate(ps.entities):
        tr = app.world.get(entity, Transform)
        tr.position = b.x[k].copy()
        tr.rotation = b.q[k].copy()


def _contacts_and_joints(ps: PhysicsState, b: Bodies, h: float) -> None:
    """Contacts and limits after the joints, alternating with the joints' velocity
    projection where they touch jointed bodies (see engine.physics.contacts.solve)."""
    from engine.physics.contacts import solve as contacts
    from engine.physics.integrators import project_positions, project_velocities

    between = (lambda: project_velocities(b, ps.joints)) if len(ps.joints.kind) else None
    contacts(ps.colliders, b, h, [ps.limits, ps.cone_limits], ps.jointed, between,
             lambda: project_positions(b, ps.joints, ps.params), ps.joints if ps.couple_joints else None)


SPRING_STIFFNESS = 60.0   # 1/s^2 per unit mass: the grabbed point follows the mouse in ~0.2 s
SPRING_DAMPING = 12.0     # 1/s per unit mass


def _mouse_spring(app, ps: PhysicsState):
    """While the mouse holds a `pickable: {mode: spring}` body, a damped spring pulls the
    grabbed point towards the drag point (force at that point, so it also turns)."""
    st = app.resources.get("picking")
    if st is None or st.entity is None or st.drag_point is None:
        return None
    rb = app.world.try_get(st.entity, RigidBody)
    if rb is None or rb.index < 0:
        return None
    if ps.sleep is not None:
        from engine.physics.sleep import wake

        wake(ps.sleep, ps.bodies, rb.index)
    if ps.bodies.inv_mass[rb.index] == 0:
        return None
    from engine.math.quat import rotate

    k, b = rb.index, ps.bodies

    def apply() -> None:
        lever = rotate(b.q[k], st.local_grab)
        point = b.x[k] + lever
        vel = b.v[k] + np.cross(b.w[k], lever)
        f = b.mass[k] * (SPRING_STIFFNESS * (st.drag_point - point) - SPRING_DAMPING * vel)
        force, torque = np.zeros_like(b.x), np.zeros_like(b.x)
        force[k], torque[k] = f, np.cross(lever, f)
        ps.params.extra_force, ps.params.extra_torque = force, torque

    return apply


@hookimpl
def dump_entity(app, entity, name):
    ps: PhysicsState | None = app.resources.get("physics")
    rb = app.world.try_get(entity, RigidBody)
    if ps is None or rb is None:
        return None
    return {"linear_velocity": ps.bodies.v[rb.index].tolist(), "angular_velocity": ps.bodies.w[rb.index].tolist()}


def energies(ps: PhysicsState) -> tuple[float, float]:
    b = ps.bodies
    lw = np.einsum("nij,nj->ni", b.inertia_world(), b.w)
    kinetic = 0.5 * float(np.sum(b.mass * np.sum(b.v * b.v, axis=1)) + np.sum(b.w * lw))
    potential = -float(np.sum(b.mass * (b.x @ ps.params.gravity)))
    sp = ps.params.springs
    if sp is not None:
        from engine.physics.springs import stretch

        potential += float(np.sum(0.5 * sp.stiffness * stretch(sp, b.x, b.q) ** 2))
    return kinetic, potential


@hookimpl
def dump_metrics(app):
    ps: PhysicsState | None = app.resources.get("physics")
    if ps is None:
        return None
    kinetic, potential = energies(ps)
    gaps = cons.joint_gaps(ps.joints, ps.bodies.x, ps.bodies.q)
    return {"kinetic_energy": kinetic, "potential_energy": potential,
            "constraint_error": float(gaps.max()) if len(gaps) else 0.0}
