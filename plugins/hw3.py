"""hw3: the guy reaches for a target with CCD inverse kinematics (joint limits, damping,
priority list, as the seed), FABRIK or damped least squares; the target is picked and
dragged with the mouse (SPACE toggles pick mode and freezes the camera; SHIFT drags along
the floor); when it is out of reach he turns and walks to it (seek and arrive), his walk
synced to his speed, stops within reach and then reaches. Reaching blends in and out."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from engine.animation.character import Character
from engine.animation.ik import ccd
from engine.animation.ik.chain import Chain
from engine.animation.ik.solvers import SOLVERS
from engine.animation.locomotion import stride_speed, sync_walk
from engine.animation.steering import Steering, step
from engine.components import Transform
from engine.core.system import log
from engine.math import small as sm
from engine.math.quat import about_y
from engine.plugins import hookimpl

SEED_CHAIN = ["Bone01", "Bone02", "Bone03", "Bone06", "Bone07", "Bone08", "Bone09"]
SEED_PRIORITY = ["Bone08", "Bone07", "Bone06", "Bone01", "Bone02", "Bone03", "Bone09"]
SEED_LIMITS = {"Bone01": 0.1, "Bone02": 0.1, "Bone03": 0.1, "Bone06": 0.2, "Bone07": 0.3, "Bone08": 0.6,
               "Bone09": 0.1}


@dataclass
class Reach:
    """IK reaching for the entity named `target`: the chain (base to end effector, a
    parent path), the CCD priority list, half-angle limits from the rest pose (radians;
    see engine/animation/ik/chain.py), damping, passes per frame, solver, and how long
    the reach takes to blend in or out (s)."""

    target: str = "target"
    chain: list[str] = field(default_factory=lambda: list(SEED_CHAIN))
    priority: list[str] = field(default_factory=lambda: list(SEED_PRIORITY))
    limits: dict[str, float] = field(default_factory=lambda: dict(SEED_LIMITS))
    damping: float = 0.5
    iterations: int = 8
    tolerance: float = 5e-5
    solver: Literal["ccd", "fabrik", "dls"] = "ccd"
    blend_time: float = 0.4
    walk_clip: str = "walk"
    idle_clip: str = "idle"
    run_clip: str = "run"       # blended in when the steering goes faster than a walk ('': walk only)
    state: Any = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if not 0 < self.damping <= 1 or not math.isfinite(self.damping):
            raise ValueError(f"damping must lie in (0, 1], got {self.damping}")
        if self.iterations < 1:
            raise ValueError("iterations must be at least 1")
        for name, value in self.limits.items():
            if not value >= 0 or not math.isfinite(value):
                raise ValueError(f"limits: {name} must be a finite angle of 0 or more, got {value}")
        if self.blend_time < 0:
            raise ValueError("blend_time must be 0 or more")


@dataclass
class _State:
    chain: Chain
    joints: list[int]           # skeleton indices of the chain
    base_path: list[int]        # skeleton indices from the root down to the chain's parent
    target: int                 # entity
    weight: float = 0.0
    iterations: int = 0
    last_target: tuple | None = None
    warned: bool = False
    arm_reach: float = 0.6
    shoulder: int = 0
    unit_speed: float = 1.0
    walk: int = 0
    idle: int | None = None
    run: Any = None             # the RunBlend (engine/animation/run_blend.py), or None


@hookimpl
def register_components(registry):
    registry.component("reach", Reach)
    registry.component("steering", Steering)


@hookimpl
def scene_loaded(app):
    for entity, reach, ch in app.world.query(Reach, Character):
        where = app.field(entity, "reach")
        err = app.scene.lines.error
        sk = ch.asset.skeleton
        missing = [j for j in reach.chain if j not in sk.keys and j not in sk.names]
        if missing:
            raise err(where + ("chain",), f"reach.chain: no joint '{missing[0]}' in {ch.model}")
        joints = [sk.index(j) for j in reach.chain]
        for a, b in zip(joints, joints[1:], strict=False):
            if sk.parents[b] != a:
                raise err(where + ("chain",), f"reach.chain: {sk.keys[b]}'s parent is not {sk.keys[a]} "
                                              f"(a chain must be a parent path)")
        outside = [p for p in reach.priority if p not in reach.chain]
        if outside:
            raise err(where + ("priority",), f"reach.priority: '{outside[0]}' is not in the chain")
        target = app.world.find(reach.target)
        if target is None or not app.world.has(target, Transform):
            raise err(where + ("target",), f"reach.target: no entity '{reach.target}' with a transform")
        limits = [reach.limits.get(j, math.pi / 2) for j in reach.chain]
        chain = Chain(list(reach.chain), [sk.rest_t[j] for j in joints], [sk.rest_r[j] for j in joints],
                      [sk.rest_r[j] for j in joints], limits,
                      priority=[reach.chain.index(p) for p in reach.priority])
        path, p = [], int(sk.parents[joints[0]])
        while p >= 0:
            path.append(p)
            p = int(sk.parents[p])
        st = _State(chain, joints, path[::-1], target)
        # the arm: the chain's joints below the last of the base's limited torso joints
        st.shoulder = joints[max(0, len(joints) - 4)]
        st.arm_reach = sum(float(np.linalg.norm(sk.rest_t[j])) for j in joints[len(joints) - 3:])
        if app.world.has(entity, Steering):
            try:
                st.unit_speed = stride_speed(ch, reach.walk_clip)
                st.walk = ch.clip_index(reach.walk_clip)
                st.idle = ch.clip_index(reach.idle_clip) if reach.idle_clip else None
            except KeyError as exc:
                raise err(where, f"reach: {exc.args[0]}") from None
            from engine.animation import run_blend

            try:
                st.run = run_blend.attach(ch.pool, st.walk, reach.run_clip, st.idle)
            except ValueError as exc:
                raise err(where + ("run_clip",), f"reach.run_clip: {exc}") from None
        reach.state = st


def _effector(app, entity, ch: Character, st: _State) -> np.ndarray:
    """The end effector's world position, as drawn this frame."""
    return (app.world.get(entity, Transform).matrix() @ ch.world[st.joints[-1]])[:3, 3]


def _target(app, st: _State):
    p = app.world.get(st.target, Transform).position
    if not np.all(np.isfinite(p)):
        return None
    return p


@hookimpl
def fixed_update(app, dt):
    for entity, reach, ch in app.world.query(Reach, Character):
        st: _State = reach.state
        target = _target(app, st)
        tr = app.world.get(entity, Transform)
        steer = app.world.try_get(entity, Steering)
        if target is None:
            if not st.warned:
                log.warning("reach: target '%s' is at NaN; holding the last pose", reach.target)
                st.warned = True
            if steer is not None:
                steer.speed = 0.0
            continue
        st.warned = False
        reachable = _reachable(st, ch, tr, target)
        if steer is not None:
            heading = 2 * math.atan2(tr.rotation[1], tr.rotation[3])
            x, z = float(tr.position[0]), float(tr.position[2])
            dx, dz = target[0] - x, target[2] - z
            dist = math.hypot(dx, dz)
            face = math.atan2(dx, dz) if dist > 1e-6 else heading
            if reachable and not steer.moving:
                gx, gz = x, z
            else:
                k = max(0.0, dist - steer.stand_off) / max(dist, 1e-9)
                gx, gz = x + dx * k, z + dz * k
            x, z, heading = step(steer, x, z, heading, gx, gz, face, dt)
            tr.position = np.array([x, tr.position[1], z])
            tr.rotation = about_y(heading)
            unit = st.unit_speed if st.run is None else st.run.unit_speed(ch.index, steer.speed)
            sync_walk(ch, steer.speed, st.walk, st.idle, unit)
        # reach while standing (a walker out of reach walks first, arms swinging)
        still = steer is None or (steer.speed < 0.05 and not steer.moving)
        want = 1.0 if still else 0.0
        rate = dt / reach.blend_time if reach.blend_time > 0 else 1.0
        st.weight = min(want, st.weight + rate) if want >= st.weight else max(want, st.weight - rate)


def _reachable(st: _State, ch: Character, tr: Transform, target) -> bool:
    shoulder = (tr.matrix() @ ch.world[st.shoulder])[:3, 3]
    return float(np.linalg.norm(target - shoulder)) <= st.arm_reach


@hookimpl
def edit_pose(app, pool):
    """Every reaching member of the pool: one chain alone through its solver, or, where
    several CCD chains of one shape reach at once, all of them together (one ccd.solve_many call)."""
    solving = []
    for entity, reach, ch in app.world.query(Reach, Character):
        if ch.pool is pool and reach.state is not None:
            pose = ch.pose
            clip_rot, aimed_now = _prepare(app, entity, reach, pose)
            if clip_rot is not None:
                solving.append((reach, pose, clip_rot, aimed_now))
    aimed = [r for r, _, _, ok in solving if ok]  # a NaN target: hold the last solution
    if not _solve_together(aimed):
        for reach in aimed:
            st = reach.state
            st.iterations = SOLVERS[reach.solver](st.chain, st.last_target, reach.iterations, reach.damping,
                                                  reach.tolerance)
    for reach, pose, clip_rot, _ in solving:
        st = reach.state
        w = st.weight * st.weight * (3 - 2 * st.weight)
        R = pose[1]
        for k, j in enumerate(st.joints):
            R[j] = sm.slerp(clip_rot[k], st.chain.rotations[k], w)


def _prepare(app, entity: int, reach: Reach, pose) -> tuple[list | None, bool]:
    """Set the chain's base, offsets and target from this pose. Returns the clip's chain
    rotations when the chain is to be blended in (else None), and whether its target
    is finite (to solve for)."""
    st: _State = reach.state
    T, R, S = pose
    chain = st.chain
    clip_rot = [tuple(R[j].tolist()) for j in st.joints]
    # the chain's base: the parent of its first joint, in model space, from this pose
    bp, br = (0.0, 0.0, 0.0), sm.IDENTITY
    for j in st.base_path:
        bp = sm.add(bp, sm.rotate(br, tuple(T[j].tolist())))
        br = sm.qmul(br, tuple(R[j].tolist()))
    chain.base_pos, chain.base_rot = bp, br
    chain.offsets = [tuple(T[j].tolist()) for j in st.joints]
    target = _target(app, st)
    if target is not None:
        model = app.world.get(entity, Transform).matrix()
        local = np.linalg.solve(model, np.append(target, 1.0))[:3]
        st.last_target = tuple(local.tolist())
    if st.weight <= 0.0:
        chain.rotations = list(clip_rot)  # not reaching: follow the clip, ready to blend in
        st.iterations = 0
        return None, False
    return clip_rot, target is not None


def _solve_together(reaches: list[Reach]) -> bool:
    """Solve several CCD chains of one shape (joints, limits, offsets, priority,
    damping, passes) in one ccd.solve_many call: every pass on all of them (no early stop at
    the tolerance). False (nothing done) when they are fewer than two or differ."""
    live = [r for r in reaches if r.state.last_target is not None]
    if len(live) < 2 or len(live) != len(reaches) or any(r.solver != "ccd" for r in live):
        return False
    first = live[0].state.chain
    same = all(r.state.chain.offsets == first.offsets and r.state.chain.max_angle == first.max_angle
               and r.state.chain.priority == first.priority and r.damping == live[0].damping
               and r.iterations == live[0].iterations and r.state.joints == live[0].state.joints for r in live)
    if not same:
        return False
    rot = np.array([r.state.chain.rotations for r in live])
    ccd.solve_many(np.array(first.offsets), np.array(first.rest), np.array(first.max_angle), first.priority,
                    rot, np.array([r.state.chain.base_pos for r in live]),
                    np.array([r.state.chain.base_rot for r in live]),
                    np.array([r.state.last_target for r in live]), live[0].damping, live[0].iterations)
    for r, q in zip(live, rot, strict=True):
        r.state.chain.rotations = [tuple(x) for x in q.tolist()]
        r.state.iterations = r.iterations
    return True


@hookimpl
def dump_metrics(app):
    for entity, reach, ch in app.world.query(Reach, Character):
        st: _State = reach.state
        target = _target(app, st)
        effector = _effector(app, entity, ch, st)
        err = float(np.linalg.norm(effector - target)) if target is not None else float("nan")
        steer = app.world.try_get(entity, Steering)
        out = {"ik_error": err if math.isfinite(err) else -1.0, "ik_iterations": st.iterations,
               "reach_weight": st.weight, "limit_error": st.chain.limit_error()}
        if steer is not None:
            out["speed"] = steer.speed
        if st.run is not None:
            out["run_share"] = float(st.run.u[ch.index])
        return out
    return None


@hookimpl
def debug_draw(app, lines):
    for entity, reach, ch in app.world.query(Reach, Character):
        st: _State = reach.state
        target = _target(app, st)
        if target is None or st.weight <= 0:
            continue
        lines.line(_effector(app, entity, ch, st), target, (0.2, 0.9, 0.3), on_top=True)
