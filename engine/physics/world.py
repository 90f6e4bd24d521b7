"""`World`: all physics state and its step, with no App and no window: usable from a plain
script or a notebook, and the state behind a scene's physics (engine.builtins.physics
adapts components to it; the ragdoll joins its bodies in the same World).

    from engine.physics import World

    w = World(gravity=(0, -9.81, 0), substeps=4)
    ground = w.add_body("box", size=(4, 0.2, 4), fixed=True, position=(0, -0.1, 0))
    box = w.add_body("box", size=(0.2, 0.2, 0.2), mass=1.0, position=(0, 1, 0))
    rod = w.add_joint("distance", box, None, anchor_b=(0, 2, 0))
    for _ in range(60):
        w.step(1 / 60)
    w.position(box), w.rotation(box), w.velocity(box), w.contacts()

Bodies and joints are named by ids that never change (a removal renumbers the arrays
inside, not the ids). docs/physics_api.md sets the calls beside PyBullet's.
"""

from __future__ import annotations

import numpy as np

from engine.physics import constraints as cons
from engine.physics.bodies import Bodies
from engine.physics.bodies_live import BodySpec, append, delete, reshape
from engine.physics.joints_live import Owners, limits_of, settle
from engine.physics.values import number, vector
from engine.physics.world_input import body_spec, listed, motor_spec

_UP = np.array([0.0, 0.0, 0.0, 1.0])
MAX_SUBSTEP = 1.0 / 30.0   # s: World.step takes more sub-steps than `substeps` where its own would be longer


class World:
    """Bodies, joints, limits, contacts and the step. Sleep, the floor (the plane y = 0)
    and body-body collisions are on unless turned off; `substeps` steps of dt / substeps
    make one `step(dt)`."""

    def __init__(self, gravity=(0.0, -9.81, 0.0), *, substeps: int = 1, floor: bool = True, friction: float = 0.5,
                 collisions: bool = True, sleep: bool = True, integrator: str = "rattle",
                 tolerance: float = 1e-10, damping: float = 0.0) -> None:
        from engine.physics.collide import Colliders
        from engine.physics.integrators import INTEGRATORS, Params

        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {', '.join(INTEGRATORS)} (got {integrator!r})")
        if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
            raise ValueError(f"World: substeps must be a whole number, 1 or more (got {substeps!r})")
        if not number(friction, "World: friction") >= 0:
            raise ValueError(f"World: friction must be 0 or more (got {friction!r})")
        empty = np.zeros((0, 3))
        self.bodies = Bodies([], empty, np.zeros((0, 4)), empty.copy(), empty.copy(), np.zeros(0), empty.copy())
        self.keys: list = []          # each body's id (an entity's, in a scene)
        self.joints = cons.from_rows([], self.bodies.x, self.bodies.q)
        self.params = Params(vector(gravity, 3, "World: gravity"), damping, tolerance=tolerance)
        self.integrator = INTEGRATORS[integrator]
        self.substeps = int(substeps)
        self.colliders = Colliders(np.zeros(0, dtype=int), empty.copy(), np.zeros(0), np.zeros(0), friction=friction,
                                   floor=floor, collisions=collisions)
        self.limits = limits_of([], self.bodies)
        self.cone_limits = None
        self.jointed = np.zeros(0, dtype=bool)
        self.sleep = None
        if sleep:
            from engine.physics.sleep import make

            self.sleep = make(self.bodies, self.colliders)
        self.owners = Owners(*(np.zeros(0, dtype=int) for _ in range(4)))
        from engine.physics.motors import Motors

        self.motors = Motors()        # joint motors (engine.physics.motors)
        self.next_key = 0
        self.unprojected = False      # a joint added since the velocities were projected (joints_live.settle)

    # bodies ---------------------------------------------------------------------------

    def add_body(self, shape: str | None = "box", *, size=None, radius: float | None = None,
                 height: float | None = None, mass: float = 1.0, fixed: bool = False, position=(0.0, 0.0, 0.0),
                 rotation=(0.0, 0.0, 0.0, 1.0), velocity=(0.0, 0.0, 0.0), angular_velocity=(0.0, 0.0, 0.0),
                 friction: float | None = None, restitution: float = 0.0, inertia=None, group: str | None = None,
                 bullet: bool = False, name: str | None = None) -> int:
        """A body from the next step: a box of full extents `size`, a sphere of `radius`, a
        capsule of `radius` and `height` (between its end spheres, along its local y), or
        None (no collider); `fixed=True` for one that never moves. Returns its id."""
        key = self.next_key
        spec = body_spec(name or f"body{key}", shape, size, radius, height, mass, fixed, position, rotation,
                         velocity, angular_velocity, friction, restitution, inertia, group, bullet)
        if spec.name in self.bodies.names:
            raise ValueError(f"add_body: a body named '{spec.name}' exists already")
        self.insert(key, spec)
        self.next_key += 1
        return key

    def insert(self, key, spec: BodySpec) -> int:
        """Add a body described by `spec` under id `key`; returns its index in the arrays."""
        k = append(self, spec)
        self.keys.append(key)
        return k

    def remove(self, key) -> None:
        """Take body `key` out, with the joints, springs and limits on it."""
        settle(self)
        k = self.index(key, "remove")
        delete(self, k)
        del self.keys[k]

    def set_shape(self, key, shape: str | None, *, size=None, radius: float | None = None,
                  height: float | None = None) -> None:
        """Give body `key` a new collider (None: none); its inertia follows, its mass stays."""
        settle(self)
        k = self.index(key, "set_shape")
        mass = float(self.bodies.mass[k]) or 1.0
        s = body_spec("", shape, size, radius, height, mass, False, np.zeros(3), _UP, np.zeros(3), np.zeros(3),
                      None, 0.0, None, None, False, call="set_shape")
        reshape(self, k, s.shape, s.half, s.radius, s.height, s.inertia if shape is not None else None)

    def index(self, key, what: str = "body") -> int:
        """Body `key`'s row in the arrays (ValueError, one line, for an unknown id)."""
        try:
            return self.keys.index(key)
        except ValueError:
            raise ValueError(f"{what}: no body {key!r}") from None

    # joints ---------------------------------------------------------------------------

    def add_joint(self, type: str, a, b=None, **options) -> int:
        """Join body `a` to body `b` (None: the world) from the next step: `ball`,
        `distance`, `hinge` or `spring`, with the options of a scene's `joints:` entry
        (anchor_a, anchor_b, length, axis_a, axis_b, limits, swing, twist, stiffness,
        damping, motor). Returns the joint's id. `motor={...}` (a hinge or ball joint):
        `target` [x, y, z, w] (or a hinge's `angle`, rad) with `stiffness`, `damping`,
        `max_torque`, or `velocity` with `max_torque` (engine.physics.motors)."""
        from engine.physics.joints_live import add_joint

        names = self.bodies.names
        spec = {"type": type, "a": names[self.index(a, "add_joint")],
                "b": "world" if b is None else names[self.index(b, "add_joint")]}
        spec.update({k: listed(v) for k, v in options.items()})
        return add_joint(self, spec)

    def add_motor(self, a, b=None, *, axis_b=None, **motor) -> int:
        """A motor alone between bodies a and b (None: the world), for joints made another
        way (a ragdoll's): a hinge's one row about `axis_b` (b's frame), or without it a ball
        joint's three; the keys of `motor:`. Returns its id (set_motor, motor_torque,
        remove_joint take it)."""
        from engine.physics.motors import attach

        ia = self.index(a, "add_motor")
        ib = -1 if b is None else self.index(b, "add_motor")
        spec = motor_spec(motor)
        if axis_b is not None:
            axis_b = vector(axis_b, 3, "add_motor: axis_b")
            if np.linalg.norm(axis_b) < 1e-9:
                raise ValueError("add_motor: axis_b of zero length")
        own = self.owners
        k = own.next
        from engine.physics.joints_live import refresh

        attach(self.motors, k, spec, ia, ib, self.bodies.q, axis_b)
        own.next += 1
        own.specs[k] = MotorOnly()
        refresh(self)
        self._wake([ia, ib])   # an island with a motor never sleeps
        return k

    def set_motor(self, joint: int, *, target=None, angle=None, velocity=None, stiffness=None, damping=None,
                  max_torque=None) -> None:
        """Change joint `joint`'s motor from the next step: a new position target (target
        or angle) or velocity target, and/or its gains and torque limit (the rest stay)."""
        m = self.motors
        at = np.flatnonzero(self._motored(joint, "set_motor"))
        from engine.physics.motors import change

        given = {"target": listed(target), "angle": angle, "velocity": listed(velocity), "stiffness": stiffness,
                 "damping": damping, "max_torque": max_torque}
        try:
            change(m, at.tolist(), [given] * len(at))
        except (ValueError, TypeError) as exc:
            raise ValueError(f"set_motor: {exc}") from None
        self._wake(np.concatenate([m.a[at], m.b[at]]))

    def set_motors(self, joints, *, target=None, angle=None) -> None:
        """New position targets for many motors at once (a ragdoll's, every frame; PyBullet's
        setJointMotorControlArray): `target` (J, 4) xyzw rotations or `angle` (J,) hinge
        angles, row k for joints[k]; the same as set_motor on each, checked as a whole."""
        from engine.physics.motors import NoMotor, set_targets

        if (target is None) == (angle is None):
            raise ValueError("set_motors: give target (J, 4 rotations) or angle (J angles), one of them")
        missing = None
        try:
            woken = set_targets(self.motors, joints, target, angle)
        except NoMotor as exc:   # gone, or never motored: _motored's line says which
            missing = exc.joint
        except (ValueError, TypeError) as exc:
            raise ValueError(f"set_motors: {exc}") from None
        if missing is not None:
            self._motored(missing, "set_motors")
        self._wake(woken)

    def motor_torque(self, joint: int) -> np.ndarray:
        """The torque (N m, world frame, on body a) joint `joint`'s motor applied over the
        last step's last sub-step."""
        m = self.motors
        at = self._motored(joint, "motor_torque")
        return m.torque[at].sum(axis=0)

    def _motored(self, joint, what: str) -> np.ndarray:
        """The motors' mask of joint `joint` (ValueError, one line: no such joint, or no motor on it)."""
        at = self.motors.owner == joint
        if not at.any():
            if joint not in self.owners.specs:
                raise ValueError(f"{what}: no joint {joint!r} (joints now: {_present(self)})")
            raise ValueError(f"{what}: joint {joint!r} has no motor")
        return at

    def remove_joint(self, joint: int) -> None:
        """Take out joint `joint` (its id): its rows, its spring, its limits."""
        settle(self)
        from engine.physics.joints_live import remove_joint

        remove_joint(self, joint)

    # the step and the state -------------------------------------------------------------

    def step(self, dt: float, forces=None) -> None:
        """Advance by dt seconds (> 0) in `substeps` equal steps, or more where those would
        be longer than MAX_SUBSTEP (contacts at longer steps rest visibly above the floor and
        can gain energy); `forces()` before each. ValueError for a bad dt, or where a body
        went non-finite: then, as where forces() raises, the bodies are back where the step
        began (nothing of it kept), so the World can go on once the cause is mended."""
        from engine.physics.step import frame

        if not 0.0 < number(dt, "step: dt") < np.inf:
            raise ValueError(f"step: dt must be a positive, finite number of seconds (got {dt!r})")
        b = self.bodies
        before = b.x.copy(), b.q.copy(), b.v.copy(), b.w.copy(), self.motors.torque.copy()
        try:
            bad = frame(self, float(dt), substeps_for(float(dt), self.substeps), forces)
        except BaseException:   # forces() raised, or the user interrupted: the step did not happen
            self._undo(before)
            raise
        if bad is not None:
            self._undo(before)
            raise ValueError(f"step: body '{b.names[bad]}' went non-finite; the World is back where this step "
                             "began")

    def _undo(self, before: tuple) -> None:
        """The bodies' state (and the motors' torques) as they were before a step that
        failed, and the solver's warm starts from it dropped (they may hold its NaNs)."""
        b = self.bodies
        if before[0].shape != b.x.shape or before[4].shape != self.motors.torque.shape:
            return   # forces() added or removed bodies or motors before it failed: nothing to go back to
        b.x, b.q, b.v, b.w, self.motors.torque = before
        from engine.physics.contacts import forget

        forget(self.colliders)

    def position(self, key) -> np.ndarray:
        return self.bodies.x[self.index(key, "position")].copy()

    def rotation(self, key) -> np.ndarray:
        """Unit quaternion [x, y, z, w]."""
        return self.bodies.q[self.index(key, "rotation")].copy()

    def velocity(self, key) -> np.ndarray:
        settle(self)
        return self.bodies.v[self.index(key, "velocity")].copy()

    def angular_velocity(self, key) -> np.ndarray:
        settle(self)
        return self.bodies.w[self.index(key, "angular_velocity")].copy()

    def joint_error(self, joint: int | None = None) -> float:
        """How far the joints are from holding now, in metres: the largest gap between
        their anchors (a distance joint's from its length) over joint `joint` (its id) or
        every joint (None; 0.0 with none): the scene dump's constraint_error."""
        j = self.joints
        gaps = cons.joint_gaps(j, self.bodies.x, self.bodies.q)
        if joint is not None:
            if joint not in self.owners.specs:
                raise ValueError(f"joint_error: no joint {joint!r} (joints now: {_present(self)})")
            gaps = gaps[self.owners.joints == joint]
        return float(gaps.max()) if len(gaps) else 0.0

    def set_velocity(self, key, velocity=None, angular_velocity=None) -> None:
        """Set body `key`'s velocity and/or angular velocity (world frame); its island wakes."""
        settle(self)
        k = self.index(key, "set_velocity")
        self._wake(k)
        if velocity is not None:
            self.bodies.v[k] = vector(velocity, 3, "set_velocity: velocity")
        if angular_velocity is not None:
            self.bodies.w[k] = vector(angular_velocity, 3, "set_velocity: angular_velocity")

    def set_pose(self, key, position=None, rotation=None) -> None:
        """Move body `key` to `position` and/or `rotation` (xyzw), as PyBullet's
        resetBasePositionAndOrientation: a jump, its joints are not carried along; its
        island wakes."""
        settle(self)
        k = self.index(key, "set_pose")
        q = None if rotation is None else vector(rotation, 4, "set_pose: rotation (x, y, z, w)")
        if q is not None and abs(np.linalg.norm(q) - 1.0) > 1e-6:
            raise ValueError(f"set_pose: rotation must be a unit quaternion (x, y, z, w) (got {rotation!r})")
        self._wake(k)
        if position is not None:
            self.bodies.x[k] = vector(position, 3, "set_pose: position")
        if q is not None:
            self.bodies.q[k] = q

    def wake(self, key) -> None:
        """Wake body `key`'s island (contacts and joints) now, if it sleeps."""
        self._wake(self.index(key, "wake"))

    def _wake(self, k) -> None:
        """Wake bodies k's islands (rows; -1, the world, skipped) where anything sleeps."""
        if self.sleep is not None and np.count_nonzero(self.sleep.asleep):
            from engine.physics.sleep import wake

            k = np.atleast_1d(np.asarray(k, dtype=np.int64))
            wake(self.sleep, self.bodies, k[k >= 0])

    def island(self, key) -> list:
        """The ids of the bodies in body `key`'s island (bodies joined by contacts, kept
        from step to step: engine.physics.islands, and by joints, springs and motors
        between moving bodies), its own first; sleep puts an island to sleep and wakes it
        whole."""
        k = self.index(key, "island")
        label = self.colliders.islands.label
        from engine.physics.sleep import labels, links

        label = labels((self.bodies if self.sleep is None else self.sleep).inv_mass > 0, label, *links(self))
        return [self.keys[k]] + [self.keys[j] for j in np.flatnonzero(label == label[k]).tolist() if j != k]

    def awake(self, key) -> bool:
        """Whether body `key` is simulated: False while its island sleeps."""
        k = self.index(key, "awake")
        return self.sleep is None or not bool(self.sleep.asleep[k])

    def energies(self) -> tuple[float, float]:
        """Kinetic and potential energy (J): gravity's and the springs'."""
        settle(self)
        b = self.bodies
        lw = np.einsum("nij,nj->ni", b.inertia_world(), b.w)
        kinetic = 0.5 * float(np.sum(b.mass * np.sum(b.v * b.v, axis=1)) + np.sum(b.w * lw))
        potential = -float(np.sum(b.mass * (b.x @ self.params.gravity)))
        sp = self.params.springs
        if sp is not None:
            from engine.physics.springs import stretch

            potential += float(np.sum(0.5 * sp.stiffness * stretch(sp, b.x, b.q) ** 2))
        return kinetic, potential

    def contacts(self) -> dict:
        """The last sub-step's contacts: body ids `a` and `b` (None: the floor or the world),
        `point`, `normal` (from b towards a) and `depth` (> 0: overlap) per contact."""
        con = self.colliders.cache.get("contacts")
        if con is None:
            return {"a": [], "b": [], "point": np.zeros((0, 3)), "normal": np.zeros((0, 3)), "depth": np.zeros(0)}
        return {"a": [self.keys[i] for i in con.a.tolist()],
                "b": [None if j < 0 else self.keys[j] for j in con.b.tolist()],
                "point": con.point.copy(), "normal": con.normal.copy(), "depth": con.depth.copy()}


def substeps_for(dt: float, substeps: int) -> int:
    """The sub-steps a step of dt takes: `substeps`, or the fewest multiple of it whose
    sub-steps are no longer than MAX_SUBSTEP."""
    return substeps * max(1, int(np.ceil(dt / (substeps * MAX_SUBSTEP) - 1e-9)))


def _present(w: World) -> str:
    """The joint ids present, for an error's line."""
    return ", ".join(str(k) for k in sorted(w.owners.specs)) or "none"


class MotorOnly:
    """What a motor added alone (World.add_motor) stands for among the joints' specs."""

    type = "motor"
