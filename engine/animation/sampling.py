"""Sampling job: a clip at a time (or one time per character) into local poses, starting
from the rest pose. Pose arrays are joint-major: (N, dim), or (N, B, dim) for B characters.
LINEAR lerps translation and scale and slerps rotation; STEP holds; CUBICSPLINE is glTF's
Hermite form (rotations renormalised). Times outside the keys clamp to the ends.

Channels sharing one key-time array are sampled together, so the cost is one search per
group and a few array operations, whatever the joint count or number of characters.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass, field

import numpy as np

from engine.assets.model import Clip, Skeleton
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
    keys: list[float] = field(default_factory=list)  # times as Python floats, for one-time lookups

    def __post_init__(self) -> None:
        self.keys = self.times.tolist()


@dataclass
class CompiledClip:
    name: str
    duration: float
    tracks: list[Track]
    dtype: type = np.float64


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
    return CompiledClip(clip.name, clip.duration, tracks, dtype)


_SLOT = {"translation": 0, "rotation": 1, "scale": 2}


def rest_pose(skeleton: Skeleton, batch: int | None = None, dtype=np.float64):
    """(T, R, S) holding the rest pose: (N, 3 / 4 / 3), or (N, batch, ...) for a batch."""
    rest = (skeleton.rest_t, skeleton.rest_r, skeleton.rest_s)
    if batch is None:
        return tuple(a.astype(dtype, copy=True) for a in rest)
    return tuple(np.repeat(a.astype(dtype, copy=False)[:, None], batch, axis=1) for a in rest)


def sample(clip: CompiledClip, skeleton: Skeleton, times, pose=None):
    """Local pose (T, R, S) of `clip` at `times`, clamped to the keys: a scalar time gives
    (N, dim) arrays, an array of B times (N, B, dim) (one column per character)."""
    t = np.asarray(times, dtype=np.float64)
    if pose is None:
        pose = rest_pose(skeleton, None if t.ndim == 0 else len(t), clip.dtype)
    for tr in clip.tracks:
        pose[_SLOT[tr.path]][tr.nodes] = sample_track(tr, t)
    return pose


def sample_track(tr: Track, t: np.ndarray) -> np.ndarray:
    """(C, *t.shape, dim) values of one track at times t."""
    keys = tr.times
    n = len(keys)
    if t.ndim == 0 and n > 1 and tr.interpolation == "LINEAR":
        return _sample_linear_scalar(tr, float(t))
    if n == 1:
        v = tr.values[:, 0, 1] if tr.interpolation == "CUBICSPLINE" else tr.values[:, 0]
        return np.repeat(v[:, None], t.size, axis=1).reshape(v.shape[:1] + t.shape + v.shape[1:])
    tc = np.minimum(np.maximum(t, keys[0]), keys[-1])
    i = np.minimum(np.searchsorted(keys, tc, side="right") - 1, n - 2)
    if tr.interpolation == "STEP":
        return tr.values[:, np.where(tc >= keys[-1], n - 1, i)]
    t0 = keys[i]
    dt = keys[i + 1] - t0
    u = ((tc - t0) / dt)[..., None]
    if tr.interpolation == "LINEAR":
        a, b = tr.values[:, i], tr.values[:, i + 1]
        if tr.path == "rotation":  # slerp with the precomputed angle: exact at u = 0 and 1
            theta, inv = tr.theta[:, i], tr.inv_sin[:, i]
            return np.sin((1.0 - u) * theta) * inv * a + np.sin(u * theta) * inv * b
        return a + (b - a) * u
    return _cubic(tr, i, u, dt)


def _sample_linear_scalar(tr: Track, t: float) -> np.ndarray:
    """One time (a single character): Python scalars for the search and weights."""
    keys = tr.keys
    n = len(keys)
    tc = min(max(t, keys[0]), keys[-1])
    i = min(bisect_right(keys, tc) - 1, n - 2)
    t0 = keys[i]
    u = (tc - t0) / (keys[i + 1] - t0)
    a, b = tr.values[:, i], tr.values[:, i + 1]
    if tr.path == "rotation":
        theta, inv = tr.theta[:, i], tr.inv_sin[:, i]
        return np.sin((1.0 - u) * theta) * inv * a + np.sin(u * theta) * inv * b
    return a + (b - a) * u


def _cubic(tr: Track, i, u, dt) -> np.ndarray:
    # CUBICSPLINE: p(u) = h00 v0 + h10 dt b0 + h01 v1 + h11 dt a1 (glTF appendix C)
    v0, b0 = tr.values[:, i, 1], tr.values[:, i, 2]
    v1, a1 = tr.values[:, i + 1, 1], tr.values[:, i + 1, 0]
    u2, u3 = u * u, u * u * u
    d = dt[..., None]
    p = ((2 * u3 - 3 * u2 + 1) * v0 + (u3 - 2 * u2 + u) * d * b0 + (-2 * u3 + 3 * u2) * v1
         + (u3 - u2) * d * a1)
    if tr.path == "rotation":
        p = quat.normalize(p)
    return p
