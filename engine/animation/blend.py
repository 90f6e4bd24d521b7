"""Blending job: a weighted mix of two local poses (lerp for translation and scale,
slerp for rotation), the piece cross-fades and layered edits are made of."""

from __future__ import annotations

import numpy as np

from engine.math import quat


def blend(a, b, weight):
    """Pose a (weight 0) to pose b (weight 1); poses are joint-major (T, R, S) arrays;
    weight is a scalar, or one per batch column ((B,) for (N, B, dim) poses)."""
    w = np.asarray(weight, dtype=np.float64)
    wv = w[..., None]
    T = a[0] + (b[0] - a[0]) * wv
    S = a[2] + (b[2] - a[2]) * wv
    R = quat.slerp(a[1], b[1], np.broadcast_to(w, a[1].shape[:-1]))
    return T, R, S
