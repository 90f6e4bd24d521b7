"""ragdoll: a `ragdoll:` component on a character: capsule bodies that follow its
animation (kinematic), are driven toward it by joint motors (powered), or hang limp;
hits that stagger or floor him, and getting up.

At load the character gets one capsule body per body bone (engine.physics.ragdoll_fit:
lengths from the skeleton, radii from the skinned mesh), entities named `NAME.BONE`.
`mode: kinematic`: each body is a fixed body placed every frame where the animation puts
its bone; it goes limp when a moving body touches a capsule, its key is pressed or a
hit lands. `mode: powered`: the bodies are dynamic and jointed, and every frame motors
drive each joint toward the animation's pose while a bounded spring holds the pelvis
toward the animated pelvis (plugins/ragdoll_drive.py); a hit above `limp_impulse`, or a
tracking error above `limp_error`, makes him limp, a smaller one makes him stagger.
Limp and at rest, he gets up (plugins/ragdoll_getup.py) into idle and goes back to his
clip and mode. The states (plugins/ragdoll_modes.py) are kinematic, powered, limp,
getting_up and animated; `--dump-state` gives `ragdoll: {state, tracking_error}` per
character and the metric `ragdoll_limit_error` (the largest joint-limit violation,
radians).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from operator import attrgetter
from typing import Any

import numpy as np

from engine.animation import character as ch_mod
from engine.animation.character import Character
from engine.assets import character_models
from engine.builtins.physics import PhysicsState, RigidBody
from engine.components import Transform
from engine.keys import check_key
from engine.math import quat
from engine.physics.bodies import MASS_RANGE
from engine.plugins import hookimpl
from engine.schedule import step
from plugins import ragdoll_modes
from plugins.ragdoll_modes import State

MODES = ("kinematic", "powered", "limp")


@dataclass
class Ragdoll:
    """mass (kg, shared by the capsules' volumes); `mode`: kinematic (the animation moves
    the bodies until a hit), powered (motors drive the bodies toward the animation) or
    limp (from the start; `limp: true` says the same); `on_hit`: a moving body's touch
    makes a kinematic ragdoll limp; `key` makes it limp; `joints` overrides the default
    limits by bone, degrees: `{Bone07: {swing: 90, twist: [-45, 45]}}` for a ball joint,
    `{Bone15: {limits: [0, 150]}}` for a hinge; `walk`: while animated or powered, the
    character moves forward (its facing, +Z) at its walk clip's stride speed;
    `damping`: once limp, each joint's relative spin decays at this rate (1/s; equal and
    opposite angular impulses on the two bodies, so it only takes energy). Powered:
    `frequency` (Hz) of the motors, `hold` (N) the pelvis spring's force limit, a hit of
    `limp_impulse` N s or more or a tracking error over `limp_error` m makes him limp;
    `get_up` (default: on when powered) once limp and at rest. `hits`: scripted
    `[{t: SECONDS, bone: NAME, impulse: [X, Y, Z]}]` (N s, world frame); `push` (N s):
    a click's push in the window."""

    mass: float = 70.0
    limp: bool = False
    on_hit: bool = True
    key: str | None = "R"
    joints: dict[str, dict[str, Any]] = field(default_factory=dict)
    walk: bool = False
    damping: float = 2.0   # 1/s: each joint's relative spin decays at this rate once limp (muscle tone)
    mode: str | None = None
    frequency: float = 8.0       # Hz: the joint motors' natural frequency
    hold: float = 2000.0         # N: the pelvis spring's force limit (his weight and 19 m/s^2 more)
    limp_impulse: float = 80.0   # N s: a hit this strong floors him
    limp_error: float = 0.3      # m: so does a tracking error this large
    get_up: bool | None = None
    hits: list[dict[str, Any]] = field(default_factory=list)
    push: float = 30.0           # N s: a click on a body part

    def __post_init__(self) -> None:
        if not MASS_RANGE[0] <= self.mass <= MASS_RANGE[1]:
            raise ValueError(f"mass must lie in [{MASS_RANGE[0]:g}, {MASS_RANGE[1]:g}] kg (got {self.mass})")
        if not (np.isfinite(self.damping) and self.damping >= 0):
            raise ValueError(f"damping must be 0 1/s or more (got {self.damping})")
        if self.mode is None:
            self.mode = "limp" if self.limp else "kinematic"
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)} (got {self.mode!r})")
        for name, lo in (("frequency", 0.1), ("hold", 0.0), ("limp_impulse", 0.0), ("limp_error", 0.01),
                         ("push", 0.0)):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value >= lo):
                raise ValueError(f"{name} must be a number, {lo:g} or more (got {value!r})")
        if self.get_up is None:
            self.get_up = self.mode == "powered"
        from plugins.ragdoll_hits import check_hits

        check_hits(self.hits)
        if self.key is not None:
            check_key(self.key)
        _check_joints(self.joints)


def _check_joints(joints: dict) -> None:
    """The `joints:` overrides' shapes and ranges (ValueError, one line)."""
    from engine.physics.cone_twist import check

    for bone, spec in joints.items():
        if not isinstance(spec, dict) or not spec or set(spec) - {"swing", "twist", "limits"}:
            raise ValueError(f"joints: {bone}: expected {{swing: DEG, twist: [LO, HI]}} or {{limits: [LO, HI]}}")
        if "limits" in spec and set(spec) != {"limits"}:
            raise ValueError(f"joints: {bone}: limits (a hinge's) go without swing and twist")
        try:
            if "limits" in spec:
                lo, hi = (float(v) for v in spec["limits"])
                if not (np.isfinite(lo) and np.isfinite(hi) and -180.0 < lo <= 0.0 <= hi < 180.0):
                    raise ValueError(f"hinge limits must satisfy -180 < lowest <= 0 <= highest < 180 degrees "
                                     f"(the bind pose is 0; got [{lo:g}, {hi:g}])")
            else:
                check(spec.get("swing"), spec.get("twist"))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"joints: {bone}: {exc}") from None


@hookimpl
def register_components(registry):
    registry.component("ragdoll", Ragdoll)


class Ragdolls(list):
    """The scene's ragdolls' states: the resource `app.resources[Ragdolls]` (`.ragdolls`)."""

    resource_name = "ragdolls"


def ragdolls(app) -> list[State]:
    return app.resources.get(Ragdolls, [])


def _live(app) -> list[State]:
    """The ragdolls whose bodies are all still simulated, their body indices read again
    (another body's removal renumbers them); a ragdoll one of whose bodies was removed
    stops being driven: its other bodies and joints go on, its pose stays as it was."""
    live = []
    get = app.world.store(RigidBody).get
    for st in ragdolls(app):
        try:
            index = list(map(_body_index, map(get, st.bodies)))
        except AttributeError:   # a body without its rigid_body (None)
            continue
        if not index or min(index) >= 0:
            if st.index is None or st.index.tolist() != index:   # kept while the same: its rows stay made
                st.index = np.array(index, dtype=int)
            live.append(st)
    return live


_body_index = attrgetter("index")


@hookimpl(tryfirst=True)
def scene_loaded(app):
    """Fit each ragdoll and create its capsules (before physics gathers the bodies)."""
    from engine.animation.local_to_world import world_matrices
    from engine.physics.bodies import shape_inertia
    from engine.physics.ragdoll_fit import fit

    states = []
    for entity, rd in app.world.query(Ragdoll):
        where = app.field(entity, "ragdoll")
        ch = app.world.try_get(entity, Character)
        if ch is None:
            raise app.scene.lines.error(where, "ragdoll: the entity has no character to fit it to")
        tr = app.world.try_get(entity, Transform) or Transform()
        if np.abs(np.asarray(tr.scale) - 1.0).max() > 1e-9:
            raise app.scene.lines.error(where, "ragdoll: the character's transform must have scale [1, 1, 1]")
        path = ch_mod.resolve_asset(ch.model, app.scene.path)
        try:
            model = character_models.model_for(str(path), character_models.clip_sources(ch, path, app.scene.path))
        except Exception:   # the character's own checks report it, at its own line
            return
        sk = model.skeleton
        bind = world_matrices(sk, sk.rest_t, sk.rest_r, sk.rest_s)
        table = body_table(sk, model.skins, bind)
        f = fit(sk, model.skins, model.primitives, bind, rd.mass, _overrides(app, entity, rd, table), table)
        name = app.world.name_of(entity) or f"entity{entity}"
        from engine.physics.ragdoll_pose import bodies_from_world

        x, q = bodies_from_world(f, bind, tr.matrix())
        bodies = []
        for k, bone in enumerate(f.bones):
            inertia = shape_inertia("capsule", float(f.mass[k]), radius=float(f.radius[k]), height=float(f.height[k]))
            bodies.append(app.world.create(f"{name}.{bone}", Transform(position=x[k], rotation=q[k]),
                                           RigidBody(mass=float(f.mass[k]), fixed=True, inertia=inertia)))
        from plugins.ragdoll_drive import gains

        states.append(State(entity, rd, f, bind, bodies, gains(f, bind, rd.frequency, rd.hold),
                            _hits(app, entity, rd, f, sk)))
    app.resources.insert(Ragdolls(states))


def _hits(app, entity: int, rd: Ragdoll, f, skeleton) -> list[dict]:
    """The scripted hits, each with the body its bone rides on; a bone the model lacks is
    one error line naming the nearest."""
    from plugins.ragdoll_hits import body_of_bone, bone_error, check_hits

    hits = check_hits(rd.hits)
    for h in hits:
        bad = bone_error(h["bone"], list(skeleton.keys))
        if bad:
            raise app.scene.lines.error(app.field(entity, "ragdoll", "hits", h["n"]), f"ragdoll: hits[{h['n']}]: {bad}")
        h["body"] = body_of_bone(f, skeleton, h["bone"])
    return hits


def body_table(skeleton, skins: list, bind) -> dict:
    """The Low Poly Guy's table (plugins/ragdoll_guy.py) for a skeleton with his joints,
    else one fitted from the skeleton (any character)."""
    from engine.physics.ragdoll_fit import skeleton_table
    from plugins.ragdoll_guy import GUY_BODIES

    keys = set(skeleton.keys)
    if all(b in keys and all(e is None or e in keys for e in ends) for b, (ends, _) in GUY_BODIES.items()):
        return GUY_BODIES
    return skeleton_table(skeleton, skins, bind)


def _overrides(app, entity: int, rd: Ragdoll, table: dict) -> dict[str, tuple]:
    """The scene's `joints` as joint kinds, checked against the body table's bones."""
    out = {}
    for bone, spec in rd.joints.items():
        where = app.field(entity, "ragdoll", "joints", bone)
        default = table.get(bone, (None, ("",)))[1]
        if default[0] not in ("ball", "hinge"):
            raise app.scene.lines.error(where, f"ragdoll: joints: '{bone}' is not a ragdoll joint (they are "
                                        + ", ".join(b for b, (_, k) in table.items() if k[0] != "root") + ")")
        if default[0] == "hinge":
            if "limits" not in spec:
                raise app.scene.lines.error(where, f"ragdoll: joints: {bone} is a hinge: give limits: [LO, HI]")
            out[bone] = ("hinge", *(float(v) for v in spec["limits"]))
        else:
            if "limits" in spec:
                raise app.scene.lines.error(where, f"ragdoll: joints: {bone} is a ball joint: give swing and twist")
            out[bone] = ("ball", float(spec.get("swing", default[1])), tuple(spec.get("twist", default[2])))
    return out


@hookimpl(specname="scene_loaded", trylast=True)
def _after_load(app):
    """The capsules' shapes and their never-colliding neighbours, into the physics; their
    first poses from the animation."""
    ps = app.resources.get(PhysicsState)
    if ps is None or not ragdolls(app):
        return
    from engine.physics.collide import CAPSULE

    c = ps.colliders
    for st in ragdolls(app):
        st.index = np.array([app.world.get(e, RigidBody).index for e in st.bodies], dtype=int)
        f = st.fit
        c.kind[st.index] = CAPSULE
        c.radius[st.index] = f.radius
        c.height[st.index] = f.height
        c.never = c.never | _neighbours(st)   # kept when the joints change (engine.builtins.physics_joints)
        c.skip = c.skip | c.never
        c.broad.resize(len(c.kind), c.skip)
        if ps.sleep is not None:
            ps.sleep.can_sleep[st.index] = False
        from plugins.ragdoll_modes import animated, place

        animated(app, st, None)
        place(ps, st)
        if st.spec.mode == "limp":
            st.pending.append(None)
        elif st.spec.mode == "powered":
            st.state = "powered"


def _neighbours(st: State) -> frozenset:
    """Body pairs that never collide: a body and its parent, and any two that overlap in
    the bind pose (the thighs and the pelvis, the upper arms and the chest)."""
    from engine.physics.ragdoll_pose import bodies_from_world
    from engine.physics.segments import closest

    f = st.fit
    x, q = bodies_from_world(f, st.bind, np.eye(4))
    half = quat.rotate(q, np.array([0.0, 1.0, 0.0])) * (0.5 * f.height)[:, None]
    pairs = set()
    for i in range(len(f.bones)):
        for j in range(i + 1, len(f.bones)):
            p, r = closest(x[i] - half[i], x[i] + half[i], x[j] - half[j], x[j] + half[j])
            if f.parent[i] == j or f.parent[j] == i or np.linalg.norm(p - r) < f.radius[i] + f.radius[j] + 0.01:
                a, b = int(st.index[i]), int(st.index[j])
                pairs.add((min(a, b), max(a, b)))
    return frozenset(pairs)


@step("update")
def stroll(app, dt):
    """`walk: true`: a kinematic or powered ragdoll character moves forward at its stride
    speed."""
    for st in ragdolls(app):
        if st.spec.walk and st.state in ("kinematic", "powered"):
            from engine.animation.locomotion import stride_speed

            ch = app.world.get(st.entity, Character)
            tr = app.world.get(st.entity, Transform)
            tr.position = tr.position + quat.rotate(tr.rotation, np.array([0.0, 0.0, 1.0])) * (
                stride_speed(ch) * ch.playback.speed * dt)


@step("simulate", tryfirst=True)
def drive(app, dt):
    """Before the physics step: each ragdoll's state's work (plugins/ragdoll_modes.py)."""
    ps = app.resources.get(PhysicsState)
    if ps is None:
        return
    for st in _live(app):
        ragdoll_modes.frame(app, ps, st, dt)


@step("post")
def pose_from_bodies(app, dt):
    """Powered and limp ragdolls: the skeleton's pose from the bodies (then world and
    palettes), and the tracking error."""
    ps = app.resources.get(PhysicsState)
    if ps is None:
        return
    for st in _live(app):
        ragdoll_modes.pose_from_bodies(app, ps, st)


@hookimpl
def input_event(app, event):
    """Its key makes a ragdoll limp; a middle click (or CTRL and a left click) on a body
    part pushes it `push` N s along the view ray."""
    if event.type == "key_press":
        for st in ragdolls(app):
            if st.spec.key is not None and event.key == st.spec.key and st.state != "limp":
                st.pending.append(None)
        return None
    if event.type != "mouse_press" or app.camera is None or not (
            event.button == "middle" or (event.button == "left" and "CTRL" in (event.modifiers or []))):
        return None
    from engine.builtins.picking import ray_at
    from plugins.ragdoll_hits import clicked_body

    origin, direction = ray_at(app, event)
    ps = app.resources.get(PhysicsState)
    best = None
    for st in _live(app):
        got = clicked_body(origin, direction, st.fit, ps.bodies.x[st.index], ps.bodies.q[st.index])
        if got is not None and (best is None or got[1] < best[1]):
            best = (st, got[0], got[1])
    if best is None:
        return None
    best[0].pending.append((best[1], best[0].spec.push * direction))
    return True


@hookimpl
def dump_entity(app, entity, name):
    for st in ragdolls(app):
        if st.entity == entity:
            return {"ragdoll": {"state": st.state, "tracking_error": st.tracking}}
    return None


@hookimpl
def dump_metrics(app):
    states = ragdolls(app)
    ps = app.resources.get(PhysicsState)
    if not states or ps is None:
        return None
    from engine.physics.ragdoll_join import limits_of_joint
    from engine.physics.ragdoll_pose import limit_error

    worst = [limit_error(*limits_of_joint(ps, st.joint), ps.bodies.q) for st in _live(app)
             if st.joint is not None and st.joint in ps.owners.specs]
    return {"ragdoll_limit_error": max(worst, default=0.0)}


@hookimpl
def suggested_seconds(app):
    """Long enough to see a ragdoll hit, fall and settle."""
    return 4.0 if ragdolls(app) else None
