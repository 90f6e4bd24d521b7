"""Sampling job: a clip at a time (or one time per character) into local poses, starting
from the rest pose. Pose arrays are joint-major: (N, dim), or (N, B, dim) for B characters.
LINEAR lerps translation and scale and slerps rotation; STEP holds; CUBICSPLINE is glTF's
Hermite form (rotations renormalised). Times outside the keys clamp to the ends.

A clip is compiled once: its channels grouped by key times (one search per group), the
rotations put on one hemisphere with their slerp angles precomputed, and everything packed
into three flat arrays (`PackedClip`) that one compiled loop samples
(`pool_kernels.sample_clip`), for one character or a pool of many.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.animation.clip import Clip
from engine.animation.skeleton import Skeleton
from engine.math import quat


@dataclass
class Track:
    """Channels of one path and interpolation that share key times: values (C, K, dim),
    or (C, K, 3, dim) for CUBICSPLINE. LINEAR rotations are stored with each key on the
    hemisphere of the one before (q and -q are one rotation), with the angle between
    neighbours and 1 / its sine precomputed, so slerp at run time is a few array products."""

    path: str
    interpolation: str
    times: np.ndarray
    nodes: np.ndarray
    values: np.ndarray
    theta: np.ndarray | None = None      # (C, K-1, 1) for LINEAR rotation
    inv_sin: np.ndarray | None = None    # (C, K-1, 1)


@dataclass
class PackedClip:
    """A clip's tracks in the flat layout the compiled sampler reads: `meta` (tracks, 8)
    int64 rows (first key, key count, interpolation, slot, first channel, channel count,
    first value, first slerp angle; see pool_kernels), `nodes` (channels,) int64, and
    `data` float64 holding every track's key times, values and (theta, 1 / sin theta)."""

    meta: np.ndarray
    nodes: np.ndarray
    data: np.ndarray


@dataclass
class CompiledClip:
    name: str
    duration: float
    tracks: list[Track]
    dtype: type = np.float64
    packed: PackedClip | None = None


def compile_clip(clip: Clip, dtype=np.float64) -> CompiledClip:
    """Group a clip's channels by (path, interpolation, key times). `dtype` float32 halves
    the memory traffic of large batches (crowds); float64 is the default."""
    groups: dict[tuple, list] = {}
    for ch in clip.channels:
        key = (ch.path, ch.interpolation, ch.times.tobytes())
        groups.setdefault(key, []).append(ch)
    tracks = []
    for (path, interp, _), chans in groups.items():
        values = np.stack([c.values for c in chans]).astype(np.float64)
        track = Track(path, interp, chans[0].times, np.array([c.node for c in chans]), values)
        if path == "rotation" and interp != "CUBICSPLINE":
            track.values = values = quat.normalize(values)
        if path == "rotation" and interp == "LINEAR" and values.shape[1] > 1:
            for k in range(1, values.shape[1]):  # short path: each key on its predecessor's side
                flip = np.sum(values[:, k] * values[:, k - 1], axis=-1) < 0
                values[flip, k] *= -1.0
            d = np.clip(np.sum(values[:, 1:] * values[:, :-1], axis=-1, keepdims=True), -1.0, 1.0)
            # nearly equal keys: a tiny angle makes slerp's weights tend to lerp's, no branch
            track.theta = np.maximum(np.arccos(d), 1e-7)
            track.inv_sin = 1.0 / np.sin(track.theta)
        if dtype != np.float64:
            track.values = track.values.astype(dtype)
            if track.theta is not None:
                track.theta, track.inv_sin = track.theta.astype(dtype), track.inv_sin.astype(dtype)
        tracks.append(track)
    return CompiledClip(clip.name, clip.duration, tracks, dtype, pack(tracks))


SLOT = {"translation": 0, "rotation": 1, "scale": 2}
INTERPOLATION = {"LINEAR": 0, "STEP": 1, "CUBICSPLINE": 2}


def pack(tracks: list[Track], rest: tuple | None = None, fills: list[tuple[int, np.ndarray]] = ()) -> PackedClip:
    """The tracks as one PackedClip, plus, for each (slot, nodes) in `fills`, a track of
    one key holding those nodes at the `rest` pose (T, R, S) (nodes other clips move)."""
    meta, nodes, data = [], [], []
    size = chans = 0

    def add(times, interp, slot, track_nodes, values, angles) -> None:
        nonlocal size, chans
        row = [size, len(times), interp, slot, chans, len(track_nodes), size + len(times), 0]
        parts = [np.asarray(times, np.float64), np.asarray(values, np.float64).reshape(-1)]
        row[7] = row[6] + parts[1].size
        if angles is not None:
            parts.append(np.stack(angles, axis=-1).reshape(-1))
        meta.append(row)
        nodes.append(np.asarray(track_nodes, np.int64))
        data.extend(parts)
        size += sum(x.size for x in parts)
        chans += len(track_nodes)

    for tr in tracks:
        angles = None if tr.theta is None else (tr.theta.astype(np.float64), tr.inv_sin.astype(np.float64))
        add(tr.times, INTERPOLATION[tr.interpolation], SLOT[tr.path], tr.nodes, tr.values, angles)
    for slot, fill in fills:
        add([0.0], INTERPOLATION["STEP"], slot, fill, rest[slot][fill][:, None], None)
    return PackedClip(np.array(meta, dtype=np.int64).reshape(-1, 8),
                      np.concatenate(nodes) if nodes else np.zeros(0, np.int64),
                      np.concatenate(data) if data else np.zeros(0))


def rest_pose(skeleton: Skeleton, batch: int | None = None, dtype=np.float64):
    """(T, R, S) holding the rest pose: (N, 3 / 4 / 3), or (N, batch, ...) for a batch."""
    rest = (skeleton.rest_t, skeleton.rest_r, skeleton.rest_s)
    if batch is None:
        return tuple(a.astype(dtype, copy=True) for a in rest)
    return tuple(np.repeat(a.astype(dtype, copy=False)[:, None], batch, axis=1) for a in rest)


def sample(clip: CompiledClip, skeleton: Skeleton, times, pose=None):
    """Local pose (T, R, S) of `clip` at `times`, clamped to the keys: a scalar time gives
    (N, dim) arrays, an array of B times (N, B, dim) (one column per character). Written
    into `pose` if given (the rest pose where the clip has no channel otherwise)."""
    from engine.animation import pool_kernels as kern

    t = np.asarray(times, dtype=np.float64)
    flat = t.reshape(-1)
    if pose is None:
        pose = rest_pose(skeleton, None if t.ndim == 0 else len(flat), clip.dtype)
    cols = (pose if t.ndim else tuple(a[:, None] for a in pose))
    kern.sample_clip(clip.packed.meta, clip.packed.nodes, clip.packed.data, clip.duration, flat,
                     np.zeros(len(flat), dtype=np.bool_), np.arange(len(flat), dtype=np.int64), *cols)
    return pose
