"""Root motion: a character with `root_motion: true` is moved by its clip's root
translation instead of sliding back at each loop. Each step the root joint's sampled
translation since the last step (across a loop's end: to the clip's last key, then from
its first) is turned into the model's horizontal plane and added to the entity's
position (rotated and scaled as the entity is); the root is then put back over the
entity (its horizontal offset removed), so the skeleton stays over the entity and a
looping clip goes on from where its last loop ended. The root is the top-most joint a
clip translates, under parents the clips leave at rest. Yaw is not taken over yet."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.animation.local_to_world import world_matrices
from engine.animation.playback import local_time
from engine.animation.track_sample import sample_track
from engine.math import quat


@dataclass
class RootTrack:
    """The root joint, its parent's model-space 3x3 at rest, and per clip the root's
    local translation at its first and last key (None: the clip does not translate it)."""

    node: int
    parent: np.ndarray
    ends: list[tuple[np.ndarray, np.ndarray] | None]


@dataclass
class RootState:
    """One member's last sampled root translation and clip time."""

    clip: int = -1
    time: float = 0.0
    last: np.ndarray = field(default_factory=lambda: np.zeros(3))


def root_track(asset, compiled) -> RootTrack | None:
    """The model's root-motion joint and the ends of each clip's root translation."""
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
    ends = []
    for c in compiled:
        tr = next((t for t in c.tracks if t.path == "translation" and node in t.nodes.tolist()), None)
        if tr is None:
            ends.append(None)
            continue
        k = tr.nodes.tolist().index(node)
        v = sample_track(tr, np.array([tr.times[0], tr.times[-1]]))[k]
        ends.append((v[0].astype(np.float64), v[1].astype(np.float64)))
    return RootTrack(node, parent, ends)


def step(track: RootTrack, state: RootState, pb, durations: list[float], T_root: np.ndarray,
         transform) -> None:
    """Move `transform` by the root's horizontal travel since the last step and put the
    root (`T_root`, its local translation, edited in place) back over the entity."""
    now = np.asarray(T_root, dtype=np.float64).copy()
    ends = track.ends[pb.clip] if not pb.rest else None
    t = local_time(pb.time, durations[pb.clip], pb.loop)
    if ends is not None and state.clip == pb.clip:
        delta = now - state.last
        if pb.loop and t < state.time - 1e-9 and pb.speed > 0:   # the loop ended since the last step
            delta = (ends[1] - state.last) + (now - ends[0])
        move = track.parent @ delta
        move[1] = 0.0
        transform.position = transform.position + quat.rotate(transform.rotation, move * transform.scale)
    state.clip, state.time, state.last = pb.clip, t, now
    if ends is not None:
        offset = track.parent @ now
        offset[1] = 0.0
        T_root[...] = now - np.linalg.solve(track.parent, offset)
