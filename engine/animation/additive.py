"""Additive clips, as three.js's `AnimationUtils.makeClipAdditive(clip, 0)`: every key
made relative to the track's first key (translation and scale minus it; rotation the
first key's conjugate times the key), so the clip sampled at a time is the difference
from its first frame, applied on top of a pose by the blending job (mode 'additive').
CUBICSPLINE keys shift their values and keep their tangents, as three.js does."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from engine.animation.sampling import CompiledClip, Track, pack
from engine.math import quat


def make_additive(clip: CompiledClip) -> CompiledClip:
    """A new compiled clip holding `clip`'s differences from its first frame."""
    tracks = [_relative(tr) for tr in clip.tracks]
    return replace(clip, name=f"{clip.name} (additive)", tracks=tracks, packed=pack(tracks))


def _relative(tr: Track) -> Track:
    cubic = tr.interpolation == "CUBICSPLINE"
    values = tr.values.astype(np.float64, copy=True)
    keys = values[:, :, 1] if cubic else values            # (C, K, dim) views of the key values
    ref = keys[:, :1].copy()                                # (C, 1, dim): the first key
    if tr.path == "rotation":
        inv = quat.conj(quat.normalize(ref))
        keys[...] = quat.mul(np.broadcast_to(inv, keys.shape), keys)
    else:
        keys -= ref
    return replace(tr, values=values.astype(tr.values.dtype))
