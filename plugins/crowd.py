"""crowd: `count` characters of one model wandering a floor area, all in one pool.

Each member picks random goals from the crowd's seeded generator, walks to them with
seek and arrive (speed, acceleration and turn-rate limits), is pushed away from the
neighbours the spatial grid finds within `separation`, is never let closer than `gap`
to another, and waits a while at each goal. Its walk clock follows its own speed (the
clip's stride), it fades to idle when it stops, and the members start at different
phases. Everything is arrays over the members: no per-member Python in a step."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from engine.animation.character import Character
from engine.animation.locomotion import STOP_SPEED, stride_speed
from engine.animation.pool_playback import sync_walk_members
from engine.animation.steering_batch import keep_apart, min_distance, separation, steer
from engine.components import Transform
from engine.geom.grid import close_pairs
from engine.plugins import hookimpl

ARRIVE_RADIUS = 0.35   # m: this close to its goal, a member stops
GIVE_UP = 40.0         # s: a member that has not arrived by then picks another goal
SKIN = 0.4             # m: neighbour pairs are found this much farther out ...
REBUILD = 4            # ... and kept for this many steps (members move 2 x 0.09 m apart at most)


MAX_COUNT = 100_000  # members: past this the pool and its broadphase are the wrong tool
MAX_AREA = 1e6  # metres a side


@dataclass
class CrowdSpec:
    """The scene's `crowd:` section: how many members, of which model, on a floor area
    [x, z] (m) centred on the origin, from which seed; their limits (m/s, m/s^2, rad/s,
    m); the separation radius and the gap they keep (m); idle seconds at a goal [lo, hi];
    whether `--dump-state` lists every member's joints; and the pool's pose precision
    (float32 halves the kernels' memory traffic; float64 matches the single-character
    path to 1e-9)."""

    count: int = 200
    model: str = "assets/lowpoly_guy.glb"
    area: tuple[float, float] = field(default_factory=lambda: np.array([30.0, 30.0]))
    seed: int = 1
    max_speed: float = 1.3
    max_accel: float = 1.0
    max_turn_rate: float = 2.5
    slow_radius: float = 1.5
    separation: float = 1.2
    push: float = 1.0
    gap: float = 0.6
    pause: tuple[float, float] = field(default_factory=lambda: np.array([0.5, 4.0]))
    walk_clip: str = "walk"
    idle_clip: str = "idle"
    run_clip: str = ""          # e.g. "run": blended in above a walk's speed (engine/animation/run_blend.py)
    dump_joints: bool = False
    precision: Literal["float32", "float64"] = "float32"

    def __post_init__(self) -> None:
        if self.seed < 0:
            raise ValueError("seed must be 0 or more")
        if not 1 <= self.count <= MAX_COUNT:
            raise ValueError(f"count must be 1 to {MAX_COUNT}")
        for name in ("max_speed", "max_accel", "max_turn_rate", "slow_radius", "gap"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be above 0")
        if np.any(np.asarray(self.area) < self.gap) or np.any(np.asarray(self.area) > MAX_AREA):
            raise ValueError(f"area must be two sizes from the gap ({self.gap:g} m) to {MAX_AREA:g} m")
        if self.separation < self.gap:
            raise ValueError("separation must be at least the gap")
        if not 0 <= self.pause[0] <= self.pause[1]:
            raise ValueError("pause must be [lo, hi] seconds with 0 <= lo <= hi")


@dataclass
class CrowdState:
    """The crowd's arrays: a resource (`app.resources[CrowdState]`, `.crowd`)."""

    resource_name = "crowd"
    spec: CrowdSpec
    rng: Any
    entities: np.ndarray
    pos: np.ndarray               # (B, 3): the members' Transform.position are its rows
    rot: np.ndarray               # (B, 4): ... and Transform.rotation
    heading: np.ndarray
    speed: np.ndarray
    goal: np.ndarray              # (B, 2) x, z
    moving: np.ndarray
    wait: np.ndarray
    timer: np.ndarray
    pool: Any = None
    slots: np.ndarray | None = None   # each member's column in the pool
    walk: int = 0
    idle: int = 0
    unit_speed: float = 1.0
    run: Any = None               # the pool's RunBlend, with a run_clip
    by_entity: dict[int, int] = field(default_factory=dict)
    min_distance: float = math.inf
    pairs: tuple = ()
    pairs_age: int = REBUILD


@hookimpl
def register_components(registry):
    registry.section("crowd", CrowdSpec)


def _places(spec: CrowdSpec, rng) -> np.ndarray:
    """Start positions: a jittered grid over the area, at least `gap` apart."""
    ax, az = (float(v) for v in spec.area)
    cols = max(1, math.ceil(math.sqrt(spec.count * ax / az)))
    rows = math.ceil(spec.count / cols)
    step = min(ax / cols, az / rows)
    if step < spec.gap:
        raise ValueError(f"{spec.count} members do not fit {ax:g} x {az:g} m at gap {spec.gap:g} m")
    k = np.arange(spec.count)
    jitter = rng.uniform(-0.5, 0.5, (spec.count, 2)) * (step - spec.gap)
    x = (k % cols - (cols - 1) / 2) * step + jitter[:, 0]
    z = (k // cols - (rows - 1) / 2) * step + jitter[:, 1]
    return np.stack([x, z], axis=1)


@hookimpl(tryfirst=True)
def scene_loaded(app):
    """Create the members before the animation builtin pools the characters."""
    spec: CrowdSpec | None = app.sections.get("crowd")
    if spec is None:
        return
    rng = np.random.default_rng(spec.seed)
    try:
        xz = _places(spec, rng)
    except ValueError as exc:
        raise app.scene.lines.error(("crowd",), f"crowd: {exc}") from None
    n = spec.count
    heading = rng.uniform(-math.pi, math.pi, n)
    tints = 0.55 + 0.45 * rng.uniform(0.0, 1.0, (n, 3))
    pos = np.zeros((n, 3))
    pos[:, 0], pos[:, 2] = xz[:, 0], xz[:, 1]
    rot = np.zeros((n, 4))
    rot[:, 1], rot[:, 3] = np.sin(heading / 2), np.cos(heading / 2)
    scale = np.ones((n, 3))
    digits = max(4, len(str(n - 1)))
    entities = np.zeros(n, dtype=np.int64)
    for i in range(n):
        tr = Transform()
        # views: the crowd writes its arrays in place, and the state check sums them whole
        tr.position, tr.rotation, tr.scale = pos[i], rot[i], scale[i]
        ch = Character(model=spec.model, clip=spec.idle_clip, dump_joints=spec.dump_joints, tint=tints[i],
                       precision=spec.precision)
        entities[i] = app.world.create(f"guy{i:0{digits}d}", tr, ch)
    wait = rng.uniform(0.0, float(spec.pause[1]), n)
    app.resources.insert(CrowdState(spec, rng, entities, pos, rot, heading, np.zeros(n), xz.copy(),
                                    np.zeros(n, dtype=bool), wait, np.zeros(n),
                                    by_entity={int(e): i for i, e in enumerate(entities)}))


@hookimpl(specname="scene_loaded", trylast=True)
def bind_pool(app):
    """After the pools are built: the members' columns, clips and start phases."""
    st: CrowdState | None = app.resources.get(CrowdState)
    if st is None:
        return
    chars = [app.world.get(int(e), Character) for e in st.entities]
    st.pool = chars[0].pool
    st.slots = np.array([ch.index for ch in chars], dtype=np.int64)
    where = ("crowd",)
    try:
        st.walk, st.idle = chars[0].clip_index(st.spec.walk_clip), chars[0].clip_index(st.spec.idle_clip)
        st.unit_speed = stride_speed(chars[0], st.spec.walk_clip)
    except KeyError as exc:
        raise app.scene.lines.error(where, f"crowd: {exc.args[0]}") from None
    if st.spec.run_clip:
        from engine.animation import run_blend

        try:
            st.run = run_blend.attach(st.pool, st.walk, st.spec.run_clip, st.idle, required=True)
        except (KeyError, ValueError) as exc:
            raise app.scene.lines.error(where, f"crowd: run_clip: {exc.args[0]}") from None
    pb = st.pool.playback
    pb.time[st.slots] = st.rng.uniform(0.0, st.pool.clips[st.idle].duration, len(st.slots))


@hookimpl
def fixed_update(app, dt):
    st: CrowdState | None = app.resources.get(CrowdState)
    if st is None:
        return
    spec, n = st.spec, len(st.entities)
    half = np.asarray(spec.area, dtype=float) / 2
    st.wait -= dt
    start = np.flatnonzero(~st.moving & (st.wait <= 0.0))
    if len(start):
        st.goal[start] = st.rng.uniform(-half, half, (len(start), 2))
        st.moving[start], st.timer[start] = True, 0.0
    x, z = st.pos[:, 0], st.pos[:, 2]
    if st.pairs_age >= REBUILD:  # a neighbour list: the grid every few steps, with a margin
        with np.errstate(invalid="ignore"):  # a member made non-finite elsewhere: the state check names it
            st.pairs, st.pairs_age = close_pairs(x, z, spec.separation + SKIN), 0
    st.pairs_age += 1
    i, j = st.pairs
    px, pz = separation(x, z, i, j, spec.separation, spec.push)
    x, z, st.heading, st.speed = steer(x, z, st.heading, st.speed, st.moving, st.goal[:, 0], st.goal[:, 1],
                                       px, pz, spec.max_speed, spec.max_accel, spec.max_turn_rate,
                                       spec.slow_radius, dt)
    x, z = keep_apart(x, z, i, j, spec.gap)
    st.timer += dt
    dist = np.hypot(st.goal[:, 0] - x, st.goal[:, 1] - z)
    done = np.flatnonzero(st.moving & ((dist < ARRIVE_RADIUS) | (st.timer > GIVE_UP)))
    if len(done):
        st.moving[done] = False
        st.wait[done] = st.rng.uniform(float(spec.pause[0]), float(spec.pause[1]), len(done))
    st.pos[:, 0], st.pos[:, 2] = x, z
    st.rot[:, 1], st.rot[:, 3] = np.sin(st.heading / 2), np.cos(st.heading / 2)
    unit = st.unit_speed if st.run is None else st.run.unit_speeds(st.slots, st.speed)
    sync_walk_members(st.pool.playback, st.slots, st.speed, st.walk, st.idle, unit, STOP_SPEED)
    st.min_distance = min_distance(x, z, i, j, spec.separation) if n > 1 else math.inf


@hookimpl
def dump_entity(app, entity, name):
    st: CrowdState | None = app.resources.get(CrowdState)
    if st is None:
        return None
    k = st.by_entity.get(entity)
    if k is None:
        return None
    pb, s = st.pool.playback, st.slots[k]
    out = {"clip": st.pool.clips[int(pb.clip[s])].name, "clip_time": float(pb.time[s]), "speed": float(st.speed[k])}
    if st.run is not None:
        out["run_share"] = float(st.run.u[s])
    return out


@hookimpl
def dump_metrics(app):
    st: CrowdState | None = app.resources.get(CrowdState)
    if st is None:
        return None
    near = st.min_distance if math.isfinite(st.min_distance) else -1.0
    return {"crowd_moving": int(st.moving.sum()), "crowd_min_distance": near}
