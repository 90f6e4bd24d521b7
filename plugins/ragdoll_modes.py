"""A ragdoll's states and what each does every frame, before the physics step.

    kinematic   fixed bodies placed where the animation has the bones; a touch, a hit or
                the key makes him limp
    powered     dynamic, jointed bodies; motors and the pelvis spring (which
                also carries his weight) drive them toward the animation (plugins/ragdoll_drive.py);
                a hit under `limp_impulse` staggers him, one at or over it (or a tracking
                error over `limp_error`) makes him limp
    limp        dynamic, jointed, only the joints' damping; at rest for REST_TIME he
                gets up (`get_up`)
    getting_up  fixed bodies again, the pose from the get-up's keys (plugins/ragdoll_getup.py)
    animated    the idle clip for IDLE_TIME, then his clip again over its fade; then
                back to his mode (powered or kinematic)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from engine.animation.character import Character
from engine.components import Transform
from engine.math import quat
from engine.physics.ragdoll_join import damp
from engine.physics.ragdoll_pose import bodies_from_world, local_pose_from_bodies
from plugins.ragdoll_drive import hold_root, motors, rotvec, tracking_error
from plugins.ragdoll_getup import at_rest
from plugins.ragdoll_hits import due, touched

REST_TIME = 0.3   # s: limp and every body slower than 0.3 m/s and 2 rad/s this long: at rest
LIMP_MAX = 3.0    # s: he gets up after this long limp even if something still rocks him
IDLE_TIME = 0.4   # s: standing in idle after the get-up, before his own clip fades back in


@dataclass
class State:
    """One ragdoll's run-time state (the resource `app.resources.ragdolls` lists them)."""

    entity: int
    spec: Any                     # the Ragdoll component
    fit: Any                      # engine.physics.ragdoll_fit.Fit
    bind: np.ndarray              # (N, 4, 4) the skeleton's model-space bind pose
    bodies: list[int]             # the capsules' entities
    gains: Any = None             # plugins.ragdoll_drive.Gains
    hits: list[dict] = field(default_factory=list)   # scripted, sorted by time
    index: np.ndarray = None      # (K,) their physics body indices
    state: str = "kinematic"
    prev: tuple | None = None     # the last animated body poses (x, q); this and the three below are
                                  # not kept while limp (`animated`: nothing reads them then)
    before: np.ndarray | None = None   # the animated orientations a frame before this one's
    anim: tuple | None = None     # this frame's animated bodies (x, q, v, w)
    anim_local: tuple | None = None         # (T, R) this frame's animated local pose
    anim_world: tuple | None = None         # (model matrix, (N, 4, 4) model-space pose) of this frame's animation
    tracking_of: Any = 0.0        # the tracking error, or while limp what it is made from until read (tracking)
    limp_at: int | None = None    # the frame it last went limp
    pending: list = field(default_factory=list)   # (body, impulse) pushes for the next step; None: the key
    frozen: tuple | None = None   # the local (T, R) of the joints without a body, while limp
    joint: int | None = None      # its joints' id in the physics resource, while dynamic
    clock: float = 0.0            # s in the current state
    rest: float = 0.0             # s at rest while limp
    getup: Any = None             # plugins.ragdoll_getup.GetUp
    clip: int | None = None       # the clip he played when he went limp
    motors: list[int] = field(default_factory=list)   # its joint motors' ids, while powered
    pelvis_force: float = 0.0     # N: the pelvis spring's force last frame
    model: tuple | None = None    # (the transform's values, its model matrix): made once while they stay (_model)
    rows: tuple | None = None     # (index, its rows of the bodies' arrays, the joints' child and parent bodies) (_rows)

    @property
    def anim_joints(self) -> np.ndarray | None:
        """(N, 3) this frame's animated joints, world: made when read (the tracking error
        reads them; limp, only when it is read)."""
        return None if self.anim_world is None else _joints(*self.anim_world)

    @property
    def tracking(self) -> float:
        """m: the tracking error after the last step; a limp ragdoll's is made when first
        read (nothing but a dump of the state reads it then)."""
        t = self.tracking_of
        if isinstance(t, tuple):
            t = self.tracking_of = tracking_error(_joints(t[0], t[1]), _joints(*t[2]))
        return t

    @tracking.setter
    def tracking(self, value: float) -> None:
        self.tracking_of = value


def _joints(model: np.ndarray, world: np.ndarray) -> np.ndarray:
    """(N, 3) a model-space pose's joints in the world (a view of a new array)."""
    return (model @ world)[:, :3, 3]


def _model(app, st: State) -> np.ndarray:
    """The character's model matrix, made again only where its transform's values changed
    (the frame asks before and after the step; read only, never edited)."""
    tr = app.world.get(st.entity, Transform)
    f = np.asarray
    key = (f(tr.position, dtype=np.float64).tobytes(), f(tr.rotation, dtype=np.float64).tobytes(),
           f(tr.scale, dtype=np.float64).tobytes())
    if st.model is None or st.model[0] != key:
        st.model = (key, tr.matrix())
    return st.model[1]


def _rows(st: State) -> tuple:
    """(the bodies' rows: a slice where `index` runs on by one, as a ragdoll's bodies
    made together do, else the index; each joint's child and parent body), made again
    only when `index` is another array (plugins.ragdoll._live keeps it while the same)."""
    r = st.rows
    if r is None or r[0] is not st.index:
        k = st.index
        lo = int(k[0]) if len(k) else 0
        span = slice(lo, lo + len(k)) if np.array_equal(k, np.arange(lo, lo + len(k))) else k
        r = st.rows = (k, span, k[st.fit.child], k[st.fit.parent_of])
    return r


def animated(app, st: State, dt: float | None, bodies: bool = True) -> None:
    """This frame's animated joints and, with `bodies`, bodies (and their finite-difference
    velocities since the last frame) and local pose, from the character's pose now. Limp,
    nothing reads the bodies or the local pose (the tracking error reads the joints), so
    they are left as they were: the get-up starts them afresh."""
    ch = app.world.get(st.entity, Character)
    model = _model(app, st)
    st.anim_world = (model, ch.world.copy())   # the pool's pose changes before the step ends
    if not bodies:
        return
    x, q = bodies_from_world(st.fit, ch.world, model)
    if st.prev is None or dt is None:
        v, w = np.zeros_like(x), np.zeros_like(x)
    else:
        v = (x - st.prev[0]) / dt
        w = rotvec(quat.mul(q, quat.conj(st.prev[1]))) / dt
    st.before = q if st.prev is None else st.prev[1]
    st.prev = (x, q)
    st.anim = (x, q, v, w)
    st.anim_local = (ch.pool.T[:, ch.index].copy(), ch.pool.R[:, ch.index].copy())


def place(ps, st: State) -> None:
    """Kinematic: the capsules where the animation has the bones now."""
    b = ps.bodies
    b.x[st.index], b.q[st.index] = st.anim[0], st.anim[1]
    b.v[st.index], b.w[st.index] = 0.0, 0.0


def go_dynamic(ps, st: State, state: str) -> None:
    """The bodies take their masses and the animation's velocities; the joints and limits
    join the physics."""
    from engine.physics.ragdoll_join import join

    b, k = ps.bodies, st.index
    b.mass[k] = st.fit.mass
    _own_mass(ps, k, 1.0 / st.fit.mass)
    b.x[k], b.q[k] = st.anim[0], st.anim[1]
    b.v[k], b.w[k] = st.anim[2], st.anim[3]
    st.joint = join(ps, st.fit, st.bind, k)
    if state == "powered":
        from plugins.ragdoll_drive import attach_motors

        st.motors = attach_motors(ps, st, st.anim[1])
    enter(st, state)


def go_fixed(app, ps, st: State, state: str) -> None:
    """The bodies fixed again (the animation places them), the joints out of the physics."""
    unpower(app, ps, st)
    if st.joint is not None:
        ps.remove_joint(app, st.joint)
        st.joint = None
    b, k = ps.bodies, st.index
    _own_mass(ps, k, 0.0)
    b.v[k], b.w[k] = 0.0, 0.0
    enter(st, state)


def _own_mass(ps, k: np.ndarray, inv_mass) -> None:
    """The capsules' inverse masses set (0: kinematic), their island woken first where it
    sleeps (engine.physics.sleep.own_mass: a limp ragdoll lying still sleeps whole)."""
    if ps.sleep is None:
        ps.bodies.inv_mass[k] = inv_mass
        return
    from engine.physics.sleep import own_mass

    own_mass(ps.sleep, ps.bodies, ps.colliders, k, inv_mass)


def unpower(app, ps, st: State) -> None:
    """The joint motors out of the physics."""
    for k in st.motors:
        ps.remove_joint(app, k)
    st.motors = []


def enter(st: State, state: str) -> None:
    st.state, st.clock, st.rest = state, 0.0, 0.0


def go_limp(app, ps, st: State) -> None:
    """Limp from any state: dynamic if it was not, the joints without a body kept where
    they are now, the motors off."""
    if st.joint is None:
        go_dynamic(ps, st, "limp")
    unpower(app, ps, st)
    enter(st, "limp")
    st.frozen = st.anim_local
    st.limp_at = app.frame
    ch = app.world.get(st.entity, Character)
    st.clip = int(ch.playback.clip) if st.clip is None else st.clip


def push(ps, st: State, pushes: list) -> None:
    """Apply hits (body, impulse N s) at the bodies' centres."""
    b = ps.bodies
    if pushes and ps.sleep is not None:   # a sleeping ragdoll wakes whole first (asleep it is held fixed)
        from engine.physics.sleep import wake

        wake(ps.sleep, b, st.index[[int(body) for body, _ in pushes]])
    for body, impulse in pushes:
        k = int(st.index[body])
        b.v[k] += impulse * b.inv_mass[k]


def frame(app, ps, st: State, dt: float) -> None:
    """This frame's work for ragdoll `st`, before the physics step."""
    animated(app, st, dt, st.state != "limp")
    st.clock += dt
    pushes = [(h["body"], h["impulse"]) for h in due(st.hits, app.frame * dt, (app.frame + 1) * dt)]
    key = any(p is None for p in st.pending)
    pushes += [p for p in st.pending if p is not None]
    st.pending = []
    strong = any(np.linalg.norm(i) >= st.spec.limp_impulse for _, i in pushes)
    if st.state == "powered" and st.joint is None:
        go_dynamic(ps, st, "powered")
    s = st.state
    if s == "kinematic":
        place(ps, st)
        if key or pushes or (st.spec.on_hit and touched(ps, st.index, st.fit, dt)):
            go_limp(app, ps, st)
    elif s == "powered":
        if key or strong or st.tracking > st.spec.limp_error:
            go_limp(app, ps, st)
        else:
            _power(ps, st, dt)
    elif s == "limp":
        _limp(app, ps, st, dt)
    elif s in ("getting_up", "animated"):
        if key or strong:
            go_limp(app, ps, st)
        else:
            (_getting_up if s == "getting_up" else _standing)(app, ps, st, dt)
    if st.state in ("powered", "limp"):
        push(ps, st, pushes)


def _power(ps, st: State, dt: float) -> None:
    """The pelvis spring and the joint motors, toward this frame's animated pose."""
    x, q, v, w = st.anim
    st.pelvis_force = hold_root(ps.bodies, st.index, st.gains, x[0], v[0], q[0], w[0], ps.params.gravity, dt)
    motors(ps, st.motors, st.gains, q, st.before, dt)


def _limp(app, ps, st: State, dt: float) -> None:
    """Damping; once at rest (or limp LIMP_MAX), the get-up starts."""
    if st.spec.damping > 0:
        _, _, child, parent = _rows(st)
        damp(ps.bodies, child, parent, _share(st.spec.damping, dt))
    if not st.spec.get_up:
        return
    st.rest = st.rest + dt if at_rest(ps.bodies, st.index) else 0.0
    if st.rest >= REST_TIME or st.clock >= LIMP_MAX:
        _start_getting_up(app, ps, st)


@lru_cache(maxsize=8)
def _share(damping: float, dt: float) -> float:
    """The share of a joint's relative spin the damping takes in a frame (made once: the
    same damping and dt every frame)."""
    return 1.0 - np.exp(-damping * dt)


def _start_getting_up(app, ps, st: State) -> None:
    """Plan the get-up from the pose he lies in; the character moves to where he lies."""
    from plugins.ragdoll_getup import plan
    from plugins.ragdoll_guy import GET_UP_LAST, GUY_BODIES, GUY_GET_UP

    ch = app.world.get(st.entity, Character)
    tr = app.world.get(st.entity, Transform)
    sk = ch.asset.skeleton
    lying = _lying_pose(ps, st, ch, tr.matrix())
    table = GUY_GET_UP if set(st.fit.bones) == set(GUY_BODIES) else None
    st.getup = plan(sk, lying, tr.matrix(), _idle_start(ch), table, GET_UP_LAST)
    m = st.getup.model
    tr.position = m[:3, 3].copy()
    tr.rotation = quat.normalize(quat.from_matrix(m[:3, :3]))
    go_fixed(app, ps, st, "getting_up")
    _getting_up(app, ps, st, 0.0)


def _lying_pose(ps, st: State, ch, model: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The local pose the bodies lie in (the pool holds this frame's clip pose by now)."""
    b = ps.bodies
    return local_pose_from_bodies(st.fit, ch.asset.skeleton, b.x[st.index], b.q[st.index], model, st.frozen[0],
                                  st.frozen[1], ch.pool.S[:, ch.index])


def _idle_start(ch) -> tuple[np.ndarray, np.ndarray]:
    """The idle clip's first frame (the clip he plays when there is none named idle)."""
    from engine.animation.sampling import sample

    names = [c.name for c in ch.asset.clips]
    k = names.index("idle") if "idle" in names else int(ch.playback.clip)
    t, r, _ = sample(ch.compiled[k], ch.asset.skeleton, 0.0)
    return np.asarray(t, dtype=float), np.asarray(r, dtype=float)


def _getting_up(app, ps, st: State, dt: float) -> None:
    """The get-up's pose now, into the character's pose and the fixed bodies; at its end
    he stands in the idle clip."""
    from plugins.ragdoll_getup import pose_at

    ch = app.world.get(st.entity, Character)
    pool, i = ch.pool, ch.index
    g = st.getup
    g.elapsed += dt
    pool.T[:, i], pool.R[:, i] = pose_at(g, ch.asset.skeleton, pool.S[:, i], g.elapsed)
    pool.finish()
    st.prev = None
    animated(app, st, None)
    place(ps, st)
    if g.elapsed >= g.duration:
        _switch(ch, "idle", 0.0)
        enter(st, "animated")


def _standing(app, ps, st: State, dt: float) -> None:
    """Idle for IDLE_TIME, then his clip fades back in; then his mode again."""
    ch = app.world.get(st.entity, Character)
    place(ps, st)
    back = st.clip if st.clip is not None else int(ch.playback.clip)
    if st.clock >= IDLE_TIME and int(ch.playback.clip) != back:
        from engine.animation.playback import switch

        switch(ch.playback, back, ch.fade)
    if st.clock >= IDLE_TIME + ch.fade and int(ch.playback.clip) == back:
        st.clip = None
        if st.spec.mode == "powered":
            go_dynamic(ps, st, "powered")
        else:
            enter(st, "kinematic")


def _switch(ch, name: str, fade: float) -> None:
    from engine.animation.playback import switch

    names = [c.name for c in ch.asset.clips]
    if name in names:
        switch(ch.playback, names.index(name), fade)


def pose_from_bodies(app, ps, st: State) -> None:
    """Dynamic states: the skeleton's pose from the bodies (the joints without a body at
    the animation's pose when powered, where they were when limp), then the tracking
    error against this frame's animation."""
    if st.state not in ("powered", "limp"):
        st.tracking = 0.0
        return
    ch = app.world.get(st.entity, Character)
    pool, i = ch.pool, ch.index
    b = ps.bodies
    model = _model(app, st)
    keep = st.anim_local if st.state == "powered" else st.frozen
    rows = _rows(st)[1]
    lt, lr = local_pose_from_bodies(st.fit, pool.skeleton, b.x[rows], b.q[rows], model, keep[0], keep[1],
                                    pool.S[:, i])
    pool.T[:, i], pool.R[:, i] = lt, lr
    pool.finish()
    if st.state == "powered":   # the next frame reads it
        st.tracking = tracking_error(_joints(model, ch.world), st.anim_joints)
    else:
        st.tracking_of = (model, ch.world.copy(), st.anim_world)
