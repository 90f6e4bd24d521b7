"""Root motion: a character with `root_motion: true` is moved by its clip's root
translation and yaw instead of sliding back at each loop. The root is the top-most joint
a clip translates, under parents the clips leave at rest.

Each step the root's sampled travel since the last step (across a loop's end: to the
clip's last key, then from its first) is split into pieces; each piece's horizontal
translation, turned into the model's floor plane and out of the root's own heading at
the piece's start, moves the entity (rotated and scaled as the entity is), and its yaw
(the turn of the root's model-space rotation about the up axis) turns the entity. The
root is then put back over the entity: its horizontal offset removed and its yaw since
the clip's first key taken out, so the skeleton stays over the entity facing its way, and
a looping clip goes on from where (and the way) its last loop ended."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.animation.local_to_world import world_matrices
from engine.animation.playback import local_time
from engine.animation.track_sample import sample_track
from engine.math import quat


@dataclass
class RootEnds:
    """A clip's root at its first and last key: local translations and model-space yaws."""

    first: np.ndarray
    last: np.ndarray
    yaw_first: float
    yaw_last: float


@dataclass
class RootTrack:
    """The root joint, its parent's model-space rotation at rest (3x3, its inverse and
    quaternion), and per clip the root's ends (None: the clip does not translate it)."""

    node: int
    parent: np.ndarray
    parent_inv: np.ndarray
    parent_q: np.ndarray
    ends: list[RootEnds | None]


@dataclass
class RootState:
    """One member's last sampled root translation, yaw and clip time."""

    clip: int = -1
    time: float = 0.0
    last: np.ndarray = field(default_factory=lambda: np.zeros(3))
    yaw: float = 0.0


def yaw(parent_q: np.ndarray, local: np.ndarray) -> float:
    """The heading of a joint's model-space rotation (parent_q * local): its twist about +y."""
    q = quat.mul(parent_q, np.asarray(local, dtype=np.float64))
    return float(2.0 * np.arctan2(q[1], q[3]))


def _wrap(a: float) -> float:
    return float((a + np.pi) % (2 * np.pi) - np.pi)


def root_track(asset, compiled) -> RootTrack | None:
    """The model's root-motion joint and the ends of each clip's root translation and yaw."""
    sk = asset.skeleton
    depth = sk.depth()
    moved = {int(n) for c in compiled for tr in c.tracks if tr.path == "translation" for n in tr.nodes}
    if not moved:
        return None
    node = min(moved, key=lambda n: (depth[n], n))
    p = int(sk.parents[node])
    parent = np.eye(3)
    if p >= 0:
        rest = world_matrices(sk, sk.rest_t[:, None], sk.rest_r[:, None], sk.rest_s[:, None])[:, 0]
        parent = rest[p, :3, :3]
    parent_q = quat.normalize(quat.from_matrix(parent / np.linalg.norm(parent[:, 0])))
    ends = []
    for c in compiled:
        tr = _track(c, "translation", node)
        if tr is None:
            ends.append(None)
            continue
        ends_t = _at_ends(tr, node)
        rot = _track(c, "rotation", node)
        ends_r = _at_ends(rot, node) if rot is not None else (sk.rest_r[node], sk.rest_r[node])
        ends.append(RootEnds(ends_t[0], ends_t[1], yaw(parent_q, ends_r[0]), yaw(parent_q, ends_r[1])))
    return RootTrack(node, parent, np.linalg.inv(parent), parent_q, ends)


def _track(clip, path: str, node: int):
    return next((t for t in clip.tracks if t.path == path and node in t.nodes.tolist()), None)


def _at_ends(tr, node: int) -> tuple[np.ndarray, np.ndarray]:
    v = sample_track(tr, np.array([tr.times[0], tr.times[-1]]))[tr.nodes.tolist().index(node)]
    return v[0].astype(np.float64), v[1].astype(np.float64)


def step(track: RootTrack, state: RootState, pb, durations: list[float], T_root: np.ndarray,
         R_root: np.ndarray, transform) -> None:
    """Move and turn `transform` by the root's travel since the last step, and put the root
    (`T_root`, `R_root`: its local translation and rotation, edited in place) back over
    the entity, facing the way the entity does."""
    now = np.asarray(T_root, dtype=np.float64).copy()
    heading = yaw(track.parent_q, R_root)
    ends = track.ends[pb.clip] if not pb.rest else None
    t = local_time(pb.time, durations[pb.clip], pb.loop)
    if ends is not None and state.clip == pb.clip:
        pieces = [(state.last, now, state.yaw, heading)]
        if pb.loop and t < state.time - 1e-9 and pb.speed > 0:   # the loop ended since the last step
            pieces = [(state.last, ends.last, state.yaw, ends.yaw_last), (ends.first, now, ends.yaw_first, heading)]
        for a, b, ya, yb in pieces:
            move = track.parent @ (b - a)
            move[1] = 0.0
            move = quat.rotate(quat.about_y(-_wrap(ya - ends.yaw_first)), move)   # out of the root's own heading
            transform.position = transform.position + quat.rotate(transform.rotation, move * transform.scale)
            transform.rotation = quat.normalize(quat.mul(transform.rotation, quat.about_y(_wrap(yb - ya))))
    state.clip, state.time, state.last, state.yaw = pb.clip, t, now, heading
    if ends is not None:
        offset = track.parent @ now
        offset[1] = 0.0
        T_root[...] = now - track.parent_inv @ offset
        turn = quat.mul(quat.mul(quat.conj(track.parent_q), quat.about_y(-_wrap(heading - ends.yaw_first))),
                        track.parent_q)
        R_root[...] = quat.normalize(quat.mul(turn, np.asarray(R_root, dtype=np.float64)))
