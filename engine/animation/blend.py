"""Blending job: a weighted mix of two local poses (lerp for translation and scale,
slerp for rotation), the piece cross-fades and layered edits are made of."""

from __future__ import annotations

import numpy as np

from engine.math import quat


def blend(a, b, weight):
    """Pose a (weight 0) to pose b (weight 1); poses are (T, R, S) arrays; weight may be
    a scalar or one per batch entry."""
    w = np.asarray(weight, dtype=np.float64)
    wv = w.reshape(w.shape + (1,) * (a[0].ndim - w.ndim)) if w.ndim else w
    T = a[0] + (b[0] - a[0]) * wv
    S = a[2] + (b[2] - a[2]) * wv
    wr = np.broadcast_to(w.reshape(w.shape + (1,) * (a[1].ndim - 1 - w.ndim)) if w.ndim else w,
                         a[1].shape[:-1])
    R = quat.slerp(a[1], b[1], wr)
    return T, R, S
