"""Retargeting: a clip on a source skeleton (a BVH capture, say) becomes a clip on a
target skeleton (the guy) through a joint map.

Each mapped bone copies the source bone's world-space rotation relative to the source's
rest pose, applied to the target bone's rest, with a fixed per-bone correction A for the
rest poses' difference (a T-pose onto an A-pose):

    G_target(t) = G_source(t) G_source_rest^-1 A G_target_rest

A turns the target's rest bone direction (towards its mapped children, averaged) onto the
source's by the shortest arc, so every bone points where the source's points and knees and
elbows bend by the source's angles; a bone with no length to measure (CMU's zero-length
Spine1 or Neck) or no mapped child takes its mapped parent's A. The root's A is a turn
about +Y only (hips' left-right lines matched), so facing and travel are the source's.
Feet take their shin's A (both skeletons stand flat-footed at rest). Unmapped target
joints keep their rest rotation relative to their parent. The root's position is the
source's times r = target leg length / source leg length (which also turns file units
into metres), raised so that over the frames where the source's feet are planted
(engine/animation/foot_contact.py) the target's lowest foot joint, from its rest height,
is on the floor at the GROUND_PERCENTILE; then any foot still below the floor is lifted,
and with `feet="lock"` each planted foot held, by the foot lock's two-bone leg IK
(engine/animation/retarget_feet.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from engine.animation.clip import Channel, Clip
from engine.animation.foot_contact import foot_joints, planted
from engine.animation.joint_maps import JointMap
from engine.animation.local_to_world import world_transforms
from engine.animation.sampling import compile_clip, rest_pose, sample
from engine.animation.skeleton import Skeleton
from engine.core.system import log
from engine.errors import EngineError
from engine.math import quat
from engine.math import small as sm

if TYPE_CHECKING:   # a loaded model (engine/assets): its skeleton, clips and path
    from engine.assets.model import Model

GROUND_PERCENTILE = 10.0


@dataclass
class Motion:
    """World transforms of a skeleton over a clip's frames: positions (N, F, 3) and
    rotations (N, F, 4), with the frame times (F,)."""

    times: np.ndarray
    positions: np.ndarray
    rotations: np.ndarray


@dataclass
class Retargeted:
    """A retargeted clip with what it was made from: both motions, the source index of
    each mapped target joint, the leg-length ratio and the legs as index triples."""

    clip: Clip
    source: Motion
    target: Motion
    mapped: dict[int, int]           # target joint -> source joint
    ratio: float
    legs: list[tuple[int, int, int]]  # target (hip, knee, ankle)
    contacts: np.ndarray              # (legs, F) the source's feet planted


def source_motion(model: Model, clip: Clip) -> Motion:
    """The source's world transforms at every key time of `clip`."""
    times = np.unique(np.concatenate([c.times for c in clip.channels])) if clip.channels else np.zeros(1)
    keyed = all(c.interpolation != "CUBICSPLINE" and len(c.times) == len(times) for c in clip.channels)
    if keyed:  # every channel keyed at every time (BVH): the keys are the pose, no sampling
        T, R, S = rest_pose(model.skeleton, len(times))
        for c in clip.channels:
            {"translation": T, "rotation": R, "scale": S}[c.path][c.node] = c.values
    else:
        T, R, S = sample(compile_clip(clip), model.skeleton, times)
    wt, wq = world_transforms(model.skeleton, T, R, S)
    return Motion(times, wt, wq)


def rest_world(sk: Skeleton) -> tuple[np.ndarray, np.ndarray]:
    """World positions (N, 3) and rotations (N, 4) of a skeleton's rest pose."""
    return world_transforms(sk, *rest_pose(sk))


def _pairs(source: Skeleton, target: Skeleton, jmap: JointMap, file: str) -> dict[int, int]:
    """target index -> source index for every map entry whose source joint exists."""
    out = {}
    missing = []
    for s, t in jmap.joints.items():
        if t not in target.names:
            raise EngineError(f"joint map {jmap.name}: the target has no joint {t!r}", file)
        if s in source.names:
            out[target.names.index(t)] = source.names.index(s)
        else:
            missing.append(s)
    if missing:
        log.warning("%s: joint map %s: no source joint %s; those target joints keep their rest",
                    file, jmap.name, ", ".join(missing))
    if not out:
        raise EngineError(f"joint map {jmap.name}: none of its source joints is in the source", file)
    return out


def _mapped_parent(sk: Skeleton, mapped: dict[int, int], j: int) -> int:
    p = int(sk.parents[j])
    while p >= 0 and p not in mapped:
        p = int(sk.parents[p])
    return p


def _legs(target: Skeleton, mapped: dict[int, int], jmap: JointMap) -> list[tuple[int, int, int]]:
    legs = []
    for leg in jmap.legs:
        if all(n in target.names for n in leg):
            idx = tuple(target.names.index(n) for n in leg)
            if all(i in mapped for i in idx):
                legs.append(idx)
    return legs


def _leg_ratio(src_rest, tgt_rest, mapped, legs, source: Skeleton, target: Skeleton) -> float:
    """Target leg length over source leg length (hip-knee plus knee-ankle, averaged over
    the legs); without mapped legs, the ratio of the skeletons' rest heights."""
    if legs:
        lt = np.mean([np.linalg.norm(tgt_rest[k] - tgt_rest[h]) + np.linalg.norm(tgt_rest[a] - tgt_rest[k])
                      for h, k, a in legs])
        ls = np.mean([np.linalg.norm(src_rest[mapped[k]] - src_rest[mapped[h]])
                      + np.linalg.norm(src_rest[mapped[a]] - src_rest[mapped[k]]) for h, k, a in legs])
    else:
        lt = np.ptp(tgt_rest[:, 1])
        ls = np.ptp(src_rest[:, 1])
    if not ls > 0:
        raise EngineError("cannot scale the motion: the source's legs have no length", source.names[0])
    return float(lt / ls)


def _alignments(source: Skeleton, target: Skeleton, mapped, legs, src_rest, tgt_rest) -> dict[int, tuple]:
    """The rest-pose correction A of every mapped target joint (see the module docstring)."""
    size_t = float(np.ptp(tgt_rest, axis=0).max()) or 1.0
    size_s = float(np.ptp(src_rest, axis=0).max()) or 1.0
    align: dict[int, tuple] = {}
    feet = {j for _, _, a in legs for j in foot_joints(target, a)}
    for t in sorted(mapped):  # parents first
        parent = _mapped_parent(target, mapped, t)
        if t in feet and parent in align:  # both stand flat-footed at rest: no correction
            align[t] = align[parent]
        elif parent < 0:
            align[t] = _root_yaw(mapped, legs, src_rest, tgt_rest)
            continue
        kids = [k for k in mapped if _mapped_parent(target, mapped, k) == t]
        dt = np.mean([tgt_rest[k] - tgt_rest[t] for k in kids], axis=0) if kids else np.zeros(3)
        ds = np.mean([src_rest[mapped[k]] - src_rest[mapped[t]] for k in kids], axis=0) if kids else np.zeros(3)
        if np.linalg.norm(dt) > 1e-6 * size_t and np.linalg.norm(ds) > 1e-6 * size_s:
            align[t] = sm.between(tuple(dt.tolist()), tuple(ds.tolist()))
        else:
            align[t] = align[parent] if parent in align else sm.IDENTITY
    return align


def _root_yaw(mapped, legs, src_rest, tgt_rest) -> tuple:
    """The turn about +Y taking the target's left-right hip line onto the source's."""
    if len(legs) < 2:
        return sm.IDENTITY
    (h0, _, _), (h1, _, _) = legs[:2]
    lt = tgt_rest[h0] - tgt_rest[h1]
    ls = src_rest[mapped[h0]] - src_rest[mapped[h1]]
    angle = math.atan2(lt[2], lt[0]) - math.atan2(ls[2], ls[0])
    return sm.axis_angle((0.0, 1.0, 0.0), angle)


def retarget(source: Model, clip: Clip, target: Model, jmap: JointMap, name: str,
             feet: str = "free") -> Retargeted:
    """`clip` of `source` as a clip of `target` named `name` (see the module docstring)."""
    if feet not in ("free", "lock"):
        raise ValueError(f"feet must be 'free' or 'lock', got {feet!r}")
    src, tgt = source.skeleton, target.skeleton
    mapped = _pairs(src, tgt, jmap, source.path)
    legs = _legs(tgt, mapped, jmap)
    src_t0, src_q0 = rest_world(src)
    tgt_t0, tgt_q0 = rest_world(tgt)
    motion = source_motion(source, clip)
    ratio = _leg_ratio(src_t0, tgt_t0, mapped, legs, src, tgt)
    align = _alignments(src, tgt, mapped, legs, src_t0, tgt_t0)
    t_idx = np.array(sorted(mapped))
    s_idx = np.array([mapped[t] for t in t_idx])
    delta = quat.mul(motion.rotations[s_idx], quat.conj(src_q0[s_idx])[:, None])
    goal = quat.mul(delta, quat.mul(np.array([align[t] for t in t_idx]), tgt_q0[t_idx])[:, None])
    frames = len(motion.times)
    world_q = np.repeat(tgt_q0[:, None], frames, axis=1)
    world_q[t_idx] = goal
    local_r = _locals(tgt, world_q, set(mapped))
    root = min(mapped, key=lambda j: (_mapped_parent(tgt, mapped, j) >= 0, j))
    pos = motion.positions[mapped[root]] * ratio
    T = np.repeat(tgt.rest_t[:, None], frames, axis=1)
    T[root] = _to_local(tgt, root, pos, tgt_t0, tgt_q0)
    S = np.repeat(tgt.rest_s[:, None], frames, axis=1)
    world_t, world_q2 = world_transforms(tgt, T, local_r, S)
    contacts = source_contacts(src, motion, mapped, legs)
    lift = _floor_lift(tgt, legs, contacts, world_t, tgt_t0)
    world_t[..., 1] += lift
    T[root] = _to_local(tgt, root, pos + [0.0, lift, 0.0], tgt_t0, tgt_q0)
    moved = Motion(motion.times, world_t, world_q2)
    if legs:
        from engine.animation.retarget_feet import fix_feet

        if fix_feet(moved, legs, contacts, tgt, tgt_t0, local_r, feet == "lock"):
            wt, wq = world_transforms(tgt, T, local_r, S)
            moved = Motion(motion.times, wt, wq)
    channels = [Channel(root, "translation", "LINEAR", motion.times, T[root])]
    channels += [Channel(j, "rotation", "LINEAR", motion.times, local_r[j]) for j in sorted(mapped)]
    clip_out = Clip(name, channels, {"retargeted_from": source.path.replace("\\", "/").rsplit("/", 1)[-1],
                                     "joint_map": jmap.name, "leg_ratio": ratio, "feet": feet})
    return Retargeted(clip_out, motion, moved, mapped, ratio, legs, contacts)


def _locals(sk: Skeleton, world_q: np.ndarray, mapped: set[int]) -> np.ndarray:
    """Local rotations (N, F, 4) from world rotations, level by level; unmapped joints
    keep their rest rotation relative to their (possibly moved) parent."""
    local = np.repeat(sk.rest_r[:, None], world_q.shape[1], axis=1)
    for lvl in sk.levels()[1:]:
        p = sk.parents[lvl]
        free = np.array([j not in mapped for j in lvl])
        if free.any():
            world_q[lvl[free]] = quat.mul(world_q[p[free]], local[lvl[free]])
        if (~free).any():
            local[lvl[~free]] = quat.mul(quat.conj(world_q[p[~free]]), world_q[lvl[~free]])
    roots = sk.levels()[0]
    local[roots] = world_q[roots]
    return local


def _to_local(sk: Skeleton, j: int, world_pos: np.ndarray, rest_t: np.ndarray, rest_q: np.ndarray) -> np.ndarray:
    """A joint's local translation for world positions (F, 3), under its parent's rest."""
    p = int(sk.parents[j])
    if p < 0:
        return world_pos.copy()
    return quat.rotate(quat.conj(rest_q[p]), world_pos - rest_t[p])


def _floor_lift(sk: Skeleton, legs, contacts: np.ndarray, world_t: np.ndarray, rest_t: np.ndarray) -> float:
    """How far to raise the root so that, over the frames where the source's feet are
    planted (all frames for a foot never planted), the target's lowest foot joint, from
    its own rest height, is on the floor at the GROUND_PERCENTILE (robust to a capture's
    glitches; the feet pass then lifts any foot still below)."""
    lows = []
    for (_, _, a), flags in zip(legs, contacts, strict=True):
        feet = foot_joints(sk, a)
        clearance = (world_t[feet, :, 1] - rest_t[feet, 1][:, None]).min(axis=0)
        lows.append(clearance[flags] if flags.any() else clearance)
    if not lows:
        return 0.0
    return float(-np.percentile(np.concatenate(lows), GROUND_PERCENTILE))


def source_contacts(source: Skeleton, motion: Motion, mapped: dict[int, int], legs) -> np.ndarray:
    """(legs, F) planted flags of the source's feet (engine/animation/foot_contact.py)."""
    pos = motion.positions
    if not legs:
        return np.zeros((0, pos.shape[1]), dtype=bool)
    length = np.mean([np.linalg.norm(pos[mapped[k], 0] - pos[mapped[h], 0])
                      + np.linalg.norm(pos[mapped[a], 0] - pos[mapped[k], 0]) for h, k, a in legs])
    return np.array([planted(source, pos, motion.times, mapped[a], length) for _, _, a in legs])
