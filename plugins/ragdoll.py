"""ragdoll: a `ragdoll:` component on a character, which goes limp when hit.

At load the character gets one capsule body per body bone (engine.physics.ragdoll_fit:
lengths from the skeleton, radii from the skinned mesh), entities named `NAME.BONE`.
Until it goes limp each body is kinematic: a fixed body (inverse mass 0) placed every
frame where the animation puts its bone, so moving bodies bounce off the animated guy.
It goes limp when a moving body would touch one of its capsules within the frame (its
path this frame against the capsules), when its key is pressed, or from the start
(`limp: true`): the bodies get their masses and the animation's velocities (finite
differences of the last two animated poses), and the joints and limits
(engine.physics.ragdoll_pose) join the physics before that frame's step, so the ball's
impulse is shared with the bodies it hits. From then on the skeleton's pose is written
from the bodies after each step, so the skinned mesh, `--dump-state`'s `joints` and
everything that reads the pose follow them. `ragdoll_limit_error` in the dump metrics
is the largest joint-limit violation (radians) this frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from engine.animation import character as ch_mod
from engine.animation.character import Character
from engine.assets import character_models
from engine.builtins.physics import PhysicsState
from engine.components import Transform
from engine.keys import check_key
from engine.math import quat
from engine.physics.bodies import MASS_RANGE
from engine.plugins import hookimpl
from engine.schedule import step

HIT_MARGIN = 0.01   # m: a body this close to a capsule (along its path this frame) counts as a hit


@dataclass
class Ragdoll:
    """mass (kg, shared by the capsules' volumes); `limp` from the start; `on_hit`: a
    moving body's touch makes it limp; `key` makes it limp; `joints` overrides the
    default limits by bone, degrees: `{Bone07: {swing: 90, twist: [-45, 45]}}` for a ball
    joint, `{Bone15: {limits: [0, 150]}}` for a hinge; `walk`: while animated, the
    character moves forward (its facing, +Z) at its walk clip's stride speed;
    `damping`: once limp, each joint's relative spin decays at this rate (1/s; equal and
    opposite angular impulses on the two bodies, so it only takes energy)."""

    mass: float = 70.0
    limp: bool = False
    on_hit: bool = True
    key: str | None = "R"
    joints: dict[str, dict[str, Any]] = field(default_factory=dict)
    walk: bool = False
    damping: float = 2.0   # 1/s: each joint's relative spin decays at this rate once limp (muscle tone)

    def __post_init__(self) -> None:
        if not MASS_RANGE[0] <= self.mass <= MASS_RANGE[1]:
            raise ValueError(f"mass must lie in [{MASS_RANGE[0]:g}, {MASS_RANGE[1]:g}] kg (got {self.mass})")
        if not (np.isfinite(self.damping) and self.damping >= 0):
            raise ValueError(f"damping must be 0 1/s or more (got {self.damping})")
        if self.key is not None:
            check_key(self.key)
        from engine.physics.cone_twist import check

        for bone, spec in self.joints.items():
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


@dataclass
class _State:
    entity: int
    spec: Ragdoll
    fit: Any                      # engine.physics.ragdoll_fit.Fit
    bind: np.ndarray              # (N, 4, 4) the skeleton's model-space bind pose
    bodies: list[int]             # the capsules' entities
    index: np.ndarray = None      # (K,) their physics body indices
    prev: tuple | None = None     # the last animated body poses (x, q)
    velocity: tuple | None = None  # ... and their finite-difference velocities (v, w)
    limp_at: int | None = None    # the frame it went limp
    pending: bool = False         # its key was pressed
    frozen: tuple | None = None   # the local (T, R) when it went limp
    joint: int | None = None      # its joints' id in the physics resource, once limp


@hookimpl
def register_components(registry):
    registry.component("ragdoll", Ragdoll)


class Ragdolls(list):
    """The scene's ragdolls' states: the resource `app.resources[Ragdolls]` (`.ragdolls`)."""

    resource_name = "ragdolls"


def ragdolls(app) -> list[_State]:
    return app.resources.get(Ragdolls, [])


def _live(app) -> list[_State]:
    """The ragdolls whose bodies are all still simulated, their body indices read again
    (another body's removal renumbers them); a ragdoll one of whose bodies was removed
    stops being driven: its other bodies and joints go on, its pose stays as it was."""
    from engine.builtins.physics import RigidBody

    live = []
    for st in ragdolls(app):
        rbs = [app.world.try_get(e, RigidBody) for e in st.bodies]
        if all(rb is not None and rb.index >= 0 for rb in rbs):
            st.index = np.array([rb.index for rb in rbs], dtype=int)
            live.append(st)
    return live


@hookimpl(tryfirst=True)
def scene_loaded(app):
    """Fit each ragdoll and create its capsules (before physics gathers the bodies)."""
    from engine.animation.local_to_world import world_matrices
    from engine.builtins.physics import RigidBody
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
        states.append(_State(entity, rd, f, bind, bodies))
    app.resources.insert(Ragdolls(states))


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
    from engine.builtins.physics import RigidBody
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
        _place(app, ps, st, None)
        if st.spec.limp:
            st.pending = True


def _neighbours(st: _State) -> frozenset:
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


def _place(app, ps, st: _State, dt: float | None) -> None:
    """Kinematic: the capsules where the animation has the bones now, and their
    velocities since the last frame."""
    from engine.physics.ragdoll_pose import bodies_from_world

    ch = app.world.get(st.entity, Character)
    x, q = bodies_from_world(st.fit, ch.world, app.world.get(st.entity, Transform).matrix())
    if st.prev is None or dt is None:
        v, w = np.zeros_like(x), np.zeros_like(x)
    else:
        v = (x - st.prev[0]) / dt
        dq = quat.mul(q, quat.conj(st.prev[1]))
        dq *= np.where(dq[:, 3:] < 0, -1.0, 1.0)
        s = np.linalg.norm(dq[:, :3], axis=1)
        angle = 2.0 * np.arctan2(s, dq[:, 3])
        w = dq[:, :3] * (angle / np.maximum(s, 1e-300) / dt)[:, None]
    st.prev, st.velocity = (x, q), (v, w)
    b = ps.bodies
    b.x[st.index], b.q[st.index] = x, q
    b.v[st.index], b.w[st.index] = 0.0, 0.0


@step("update")
def stroll(app, dt):
    """`walk: true`: an animated ragdoll character moves forward at its stride speed."""
    from engine.animation.locomotion import stride_speed

    for st in ragdolls(app):
        if st.spec.walk and st.limp_at is None:
            ch = app.world.get(st.entity, Character)
            tr = app.world.get(st.entity, Transform)
            tr.position = tr.position + quat.rotate(tr.rotation, np.array([0.0, 0.0, 1.0])) * (
                stride_speed(ch) * ch.playback.speed * dt)


@step("simulate", tryfirst=True)
def kinematic_or_limp(app, dt):
    """Before the physics step: animated ragdolls follow their bones, and go limp when
    hit (or asked)."""
    ps = app.resources.get(PhysicsState)
    if ps is None:
        return
    for st in _live(app):
        if st.limp_at is not None:
            if st.spec.damping > 0:
                from engine.physics.ragdoll_join import damp

                damp(ps.bodies, st.index[st.fit.parent >= 0], st.index[st.fit.parent[st.fit.parent >= 0]],
                     1.0 - np.exp(-st.spec.damping * dt))
            continue
        _place(app, ps, st, dt)
        if st.pending or (st.spec.on_hit and _hit(ps, st, dt)):
            _go_limp(app, ps, st)


def _hit(ps, st: _State, dt: float) -> bool:
    """Whether a moving body outside the ragdoll would touch one of its capsules this
    frame: its path (a segment) against each capsule's, by bounding radius."""
    from engine.physics.collide import BOX, CAPSULE, SPHERE
    from engine.physics.segments import closest

    b, c = ps.bodies, ps.colliders
    mine = np.zeros(len(b), dtype=bool)
    mine[st.index] = True
    movers = np.flatnonzero((b.inv_mass > 0) & ~mine & (c.kind >= 0))
    if not len(movers):
        return False
    f = st.fit
    x, q = b.x[st.index], b.q[st.index]
    half = quat.rotate(q, np.array([0.0, 1.0, 0.0])) * (0.5 * f.height)[:, None]
    centre = x.mean(axis=0)
    reach = float(np.max(np.linalg.norm(x - centre, axis=1) + 0.5 * f.height + f.radius))
    for k in movers.tolist():
        size = {SPHERE: c.radius[k], CAPSULE: c.radius[k] + 0.5 * c.height[k],
                BOX: float(np.linalg.norm(c.half[k]))}[int(c.kind[k])]
        path = np.stack([b.x[k], b.x[k] + dt * b.v[k] + 0.5 * dt * dt * ps.params.gravity])
        if np.linalg.norm(0.5 * (path[0] + path[1]) - centre) > reach + size + np.linalg.norm(path[1] - path[0]):
            continue
        for i in range(len(f.bones)):
            p, r = closest(path[0], path[1], x[i] - half[i], x[i] + half[i])
            if np.linalg.norm(p - r) < size + f.radius[i] + HIT_MARGIN:
                return True
    return False


def _go_limp(app, ps, st: _State) -> None:
    """The bodies take their masses and the animation's velocities; the joints and
    limits join the physics."""
    from engine.physics.ragdoll_join import join

    b = ps.bodies
    k = st.index
    b.mass[k] = st.fit.mass
    b.inv_mass[k] = 1.0 / st.fit.mass
    if ps.sleep is not None:
        ps.sleep.inv_mass[k] = b.inv_mass[k]
    b.v[k], b.w[k] = st.velocity
    st.joint = join(ps, st.fit, st.bind, k)
    pool = app.world.get(st.entity, Character).pool
    i = app.world.get(st.entity, Character).index
    st.frozen = (pool.T[:, i].copy(), pool.R[:, i].copy())
    st.limp_at = app.frame
    st.pending = False


@step("post")
def pose_from_bodies(app, dt):
    """Limp ragdolls: the skeleton's pose from the bodies (then world and palettes)."""
    ps = app.resources.get(PhysicsState)
    if ps is None:
        return
    from engine.physics.ragdoll_pose import local_pose_from_bodies

    for st in _live(app):
        if st.limp_at is None:
            continue
        ch = app.world.get(st.entity, Character)
        pool, i = ch.pool, ch.index
        b = ps.bodies
        lt, lr = local_pose_from_bodies(st.fit, pool.skeleton, b.x[st.index], b.q[st.index],
                                        app.world.get(st.entity, Transform).matrix(), st.frozen[0], st.frozen[1],
                                        pool.S[:, i])
        pool.T[:, i], pool.R[:, i] = lt, lr
        pool.finish()


@hookimpl
def input_event(app, event):
    if event.type != "key_press":
        return
    for st in ragdolls(app):
        if st.spec.key is not None and event.key == st.spec.key and st.limp_at is None:
            st.pending = True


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
