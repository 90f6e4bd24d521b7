"""Blending job: a weighted mix of two local poses (lerp for translation and scale,
slerp for rotation), the piece cross-fades and layered edits are made of, on the same
compiled loop pools use (`pool_kernels.blend_into`)."""

from __future__ import annotations

import numpy as np


def blend(a, b, weight, out=None):
    """Pose a (weight 0) to pose b (weight 1); poses are joint-major (T, R, S) arrays;
    weight is a scalar, or one per batch column ((B,) for (N, B, dim) poses). Written
    into `out` if given (it may be b itself), else into copies of b."""
    from engine.animation import pool_kernels as kern

    if out is None:
        out = tuple(x.copy() for x in b)
    else:
        for o, x in zip(out, b, strict=True):
            if o is not x:
                o[...] = x
    batch = a[0].ndim == 3
    cols = out[0].shape[1] if batch else 1
    w = np.broadcast_to(np.asarray(weight, dtype=np.float64), (cols,)).copy()
    members = np.arange(cols, dtype=np.int64)
    for k in range(3):
        before, after = (a[k], out[k]) if batch else (a[k][:, None], out[k][:, None])
        kern.blend_into(before, after, members, w, k == 1)
    return out
