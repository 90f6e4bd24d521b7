"""Physics as a plugin: `rigid_body` components, the scene's `physics:` settings and
`joints:` list. Each fixed step runs `substeps` steps of the chosen integrator in the
schedule's `simulate` stage (after the game plugins' `update` and the characters'
`animate` and `edit_pose`), then writes the bodies back into their transforms in `post`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from engine.builtins.physics_draw import debug_draw, plot  # noqa: F401  (hooks: registered with this module)
from engine.builtins.picking import PickState
from engine.components import Shape, Transform
from engine.errors import EngineError, StateError
from engine.physics import constraints as cons
from engine.physics.bodies import mass_error, shape_inertia
from engine.physics.bodies_live import BodySpec
from engine.physics.joint_spec import JointSpec
from engine.physics.world import World
from engine.plugins import hookimpl
from engine.schedule import step

__all__ = ["JointSpec", "PhysicsSettings", "PhysicsState", "RigidBody"]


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
    friction: float | None = None      # None: the scene's; a pair uses the geometric mean
    bullet: bool = False               # continuous collision against moving bodies too (fast, small bodies)
    index: int = field(default=-1, init=False)

    def __post_init__(self) -> None:
        why = None if self.fixed else mass_error(self.mass, "fixed: true")
        if why:
            raise ValueError(why)
        if self.inertia is not None and np.any(np.asarray(self.inertia) <= 0):
            raise ValueError("inertia must be three moments above 0 (a singular inertia cannot turn)")
        if not 0.0 <= self.restitution <= 1.0:
            raise ValueError(f"restitution must lie in [0, 1] (got {self.restitution})")
        if self.friction is not None and not self.friction >= 0:
            raise ValueError(f"friction must be 0 or more (got {self.friction})")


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


class PhysicsState(World):
    """The scene's World (engine.physics.World), with the calls a plugin makes on it by
    entity while running (docs/physics_api.md): `add`, `remove`, `add_joint`,
    `remove_joint`, `set_shape`. A body's id in the World is its entity. The resource
    `app.resources[PhysicsState]` (`.physics`)."""

    resource_name = "physics"

    def __init__(self, settings: PhysicsSettings) -> None:
        st = settings
        super().__init__(st.gravity, substeps=st.substeps, floor=st.floor, friction=st.friction,
                         collisions=st.collisions, sleep=st.sleep, integrator=st.integrator, tolerance=st.tolerance,
                         damping=st.damping)
        self.params.ks, self.params.kd = st.ks, st.kd
        self.settings = st

    def add(self, app, entity: int) -> int:
        """Start simulating an entity with a transform and a rigid_body (and a shape to
        collide) while running; returns its body index."""
        tr, rb = app.world.try_get(entity, Transform), app.world.try_get(entity, RigidBody)
        if tr is None or rb is None:
            raise ValueError(f"physics.add: entity '{_name(app, entity)}' needs a transform and a rigid_body")
        if entity in self.keys:
            raise ValueError(f"physics.add: entity '{_name(app, entity)}' is simulated already")
        rb.index = self.insert(entity, _spec(app, entity, tr, rb))
        return rb.index

    def remove(self, app, entity: int) -> None:  # type: ignore[override]  (by entity, with the app)
        """Stop simulating an entity: its body and the joints, springs and limits on it."""
        k = self.index_of(app, entity, "physics.remove")
        super().remove(entity)
        app.world.get(entity, RigidBody).index = -1
        for e in self.keys[k:]:
            app.world.get(e, RigidBody).index -= 1

    def add_joint(self, app, spec) -> int:  # type: ignore[override]
        """Join bodies while running (a JointSpec or a mapping of a `joints:` entry's keys,
        bodies by name); returns the joint's id (engine.physics.joints_live)."""
        from engine.physics.joints_live import add_joint

        return add_joint(self, spec)

    def remove_joint(self, app, joint: int) -> None:  # type: ignore[override]
        """Take out the joint with this id (a scene joint's id is its place in `joints:`)."""
        super().remove_joint(joint)

    def set_shape(self, app, entity: int, shape: Shape | None) -> None:  # type: ignore[override]
        """Give a simulated body a new shape (None: none) while running; its inertia follows
        unless its rigid_body gives one."""
        from engine.physics.bodies_live import reshape

        k = self.index_of(app, entity, "physics.set_shape")
        rb = app.world.get(entity, RigidBody)
        if shape is None:
            app.world.remove(entity, Shape)
        else:
            app.world.add(entity, shape)
        s = _spec(app, entity, app.world.get(entity, Transform), rb)
        reshape(self, k, s.shape, s.half, s.radius, s.height, s.inertia)

    def index_of(self, app, entity: int, what: str) -> int:
        """The entity's body index: World.index, with the error naming the entity."""
        try:
            return self.index(entity, what)
        except ValueError:
            raise ValueError(f"{what}: entity '{_name(app, entity)}' is not a simulated body") from None


def _name(app, entity: int) -> str:
    return app.world.name_of(entity) or f"body_{entity}"


def _spec(app, entity: int, tr: Transform, rb: RigidBody) -> BodySpec:
    """The World's description of an entity's body."""
    shape = app.world.try_get(entity, Shape)
    return BodySpec(_name(app, entity), None if shape is None else shape.kind,
                    shape.size / 2 if shape is not None else np.zeros(3),
                    shape.radius if shape is not None else 0.0, shape.height if shape is not None else 0.0,
                    rb.mass, rb.fixed, tr.position, tr.rotation, rb.linear_velocity, rb.angular_velocity,
                    body_inertia(rb, shape), rb.restitution, rb.friction, rb.collision_group, rb.bullet)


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
    ps = PhysicsState(app.sections.get("physics") or PhysicsSettings())
    for entity, tr, rb in ents:
        rb.index = ps.insert(entity, _spec(app, entity, tr, rb))
    _load_joints(app, ps, app.sections.get("joints", []))
    app.resources.insert(ps)


def _load_joints(app, ps: PhysicsState, specs: list) -> None:
    """The scene's `joints:` into the World (engine.physics.joints_load), its errors one
    line at the entry; where the start pose did not hold, a warning and the transforms
    moved to where the bodies now start."""
    from engine.core.system import log
    from engine.physics.joints_load import JointLoadError, load_joints

    try:
        off = load_joints(ps, specs)
    except JointLoadError as exc:
        raise app.scene.lines.error(("joints", *exc.where), str(exc)) from None
    except ValueError as exc:
        raise EngineError(str(exc), app.scene.path) from None
    if off:
        log.warning("physics: the joints did not hold in the scene's start pose (off by %.3g); the bodies "
                    "start from the nearest pose where they do", off)
        for k, entity in enumerate(ps.keys):
            tr = app.world.get(entity, Transform)
            tr.position, tr.rotation = ps.bodies.x[k].copy(), ps.bodies.q[k].copy()


@step("simulate")
def simulate(app, dt):
    """One frame of the World (engine.physics.step: `substeps` steps with contacts, joints
    and the mouse spring; more where those would pass engine.physics.world.MAX_SUBSTEP)."""
    ps: PhysicsState | None = app.resources.get(PhysicsState)
    if ps is None:
        return
    from engine.physics.step import frame
    from engine.physics.world import substeps_for

    count = substeps_for(dt, ps.settings.substeps)   # (sub-steps over 1/30 s split: World.step's rule)
    bad = frame(ps, dt, count, _mouse_spring(app, ps))
    if bad is not None:
        raise StateError(f"physics: body '{ps.bodies.names[bad]}' went non-finite at frame {app.frame + 1} "
                         f"(integrator {ps.settings.integrator}, dt {dt / count:g} s); the run "
                         "stops here", app.scene.path)


@step("post")
def write_back(app, dt):
    """The bodies' positions and orientations into their entities' transforms: each a row
    of this frame's one copy of the bodies' arrays (its own memory, as a copy of its own
    would be, at two copies a frame instead of two a body)."""
    ps: PhysicsState | None = app.resources.get(PhysicsState)
    if ps is None:
        return
    transforms = app.world.store(Transform)
    for entity, x, q in zip(ps.keys, ps.bodies.x.copy(), ps.bodies.q.copy(), strict=False):
        tr = transforms[entity]
        tr.position = x
        tr.rotation = q


SPRING_STIFFNESS = 60.0   # 1/s^2 per unit mass: the grabbed point follows the mouse in ~0.2 s
SPRING_DAMPING = 12.0     # 1/s per unit mass


def _mouse_spring(app, ps: PhysicsState):
    """While the mouse holds a `pickable: {mode: spring}` body, a damped spring pulls the
    grabbed point towards the drag point (force at that point, so it also turns)."""
    st = app.resources.get(PickState)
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
    ps: PhysicsState | None = app.resources.get(PhysicsState)
    rb = app.world.try_get(entity, RigidBody)
    if ps is None or rb is None:
        return None
    return {"linear_velocity": ps.bodies.v[rb.index].tolist(), "angular_velocity": ps.bodies.w[rb.index].tolist()}


energies = World.energies   # energies(ps): kinetic and potential (J)


@hookimpl
def dump_metrics(app):
    ps: PhysicsState | None = app.resources.get(PhysicsState)
    if ps is None:
        return None
    kinetic, potential = energies(ps)
    gaps = cons.joint_gaps(ps.joints, ps.bodies.x, ps.bodies.q)
    return {"kinetic_energy": kinetic, "potential_energy": potential,
            "constraint_error": float(gaps.max()) if len(gaps) else 0.0}
