"""Sampling job: a clip at times T (one per character) into local poses, starting from the
rest pose. LINEAR lerps translation and scale and slerps rotation; STEP holds; CUBICSPLINE
is glTF's Hermite form (rotations renormalised). Times outside the keys clamp to the ends.

Channels sharing one key-time array are sampled together, so the cost is one search per
group and a few array operations, whatever the joint count or number of characters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.assets.model import Clip, Skeleton
from engine.math import quat


@dataclass
class Track:
    """Channels of one path and interpolation that share key times: values (K, C, dim),
    or (K, 3, C, dim) for CUBICSPLINE."""

    path: str
    interpolation: str
    times: np.ndarray
    nodes: np.ndarray
    values: np.ndarray


@dataclass
class CompiledClip:
    name: str
    duration: float
    tracks: list[Track]


def compile_clip(clip: Clip) -> CompiledClip:
    """Group a clip's channels by (path, interpolation, key times)."""
    groups: dict[tuple, list] = {}
    for ch in clip.channels:
        key = (ch.path, ch.interpolation, ch.times.tobytes())
        groups.setdefault(key, []).append(ch)
    tracks = []
    for (path, interp, _), chans in groups.items():
        axis = 2 if interp == "CUBICSPLINE" else 1
        values = np.stack([c.values for c in chans], axis=axis)
        if path == "rotation" and interp != "CUBICSPLINE":
            values = quat.normalize(values)
        tracks.append(Track(path, interp, chans[0].times, np.array([c.node for c in chans]), values))
    return CompiledClip(clip.name, clip.duration, tracks)


def rest_pose(skeleton: Skeleton, batch: int):
    """(T, R, S) arrays of shape (batch, N, 3 / 4 / 3) holding the rest pose."""
    return (np.broadcast_to(skeleton.rest_t, (batch, *skeleton.rest_t.shape)).copy(),
            np.broadcast_to(skeleton.rest_r, (batch, *skeleton.rest_r.shape)).copy(),
            np.broadcast_to(skeleton.rest_s, (batch, *skeleton.rest_s.shape)).copy())


def sample(clip: CompiledClip, skeleton: Skeleton, times, pose=None):
    """Local pose (T, R, S) of `clip` at `times` (scalar or (B,)), clamped to the keys."""
    t = np.atleast_1d(np.asarray(times, dtype=np.float64))
    T, R, S = pose if pose is not None else rest_pose(skeleton, len(t))
    out = {"translation": T, "rotation": R, "scale": S}
    for tr in clip.tracks:
        out[tr.path][:, tr.nodes] = sample_track(tr, t)
    return T, R, S


def sample_track(tr: Track, t: np.ndarray) -> np.ndarray:
    """(B, C, dim) values of one track at times t (B,)."""
    keys = tr.times
    if len(keys) == 1:
        v = tr.values[0, 1] if tr.interpolation == "CUBICSPLINE" else tr.values[0]
        return np.broadcast_to(v, (len(t), *v.shape)).copy()
    tc = np.clip(t, keys[0], keys[-1])
    i = np.clip(np.searchsorted(keys, tc, side="right") - 1, 0, len(keys) - 2)
    t0, t1 = keys[i], keys[i + 1]
    dt = t1 - t0
    u = ((tc - t0) / dt)[:, None, None]
    if tr.interpolation == "STEP":
        at_end = tc >= keys[-1]
        return np.where(at_end[:, None, None], tr.values[-1], tr.values[i])
    if tr.interpolation == "LINEAR":
        a, b = tr.values[i], tr.values[i + 1]
        if tr.path == "rotation":
            return quat.slerp(a, b, u[..., 0])
        return a + (b - a) * u
    # CUBICSPLINE: p(u) = h00 v0 + h10 dt b0 + h01 v1 + h11 dt a1 (glTF appendix C)
    v0, b0 = tr.values[i, 1], tr.values[i, 2]
    v1, a1 = tr.values[i + 1, 1], tr.values[i + 1, 0]
    u2, u3 = u * u, u * u * u
    d = dt[:, None, None]
    p = ((2 * u3 - 3 * u2 + 1) * v0 + (u3 - 2 * u2 + u) * d * b0 + (-2 * u3 + 3 * u2) * v1
         + (u3 - u2) * d * a1)
    if tr.path == "rotation":
        p = quat.normalize(p)
    return p
