"""Palette job: the skin matrix of each joint, M = (world transform of the joint) *
(inverse bind matrix), the bone matrix buffer the vertex shader blends (one compiled
loop, `pool_kernels.palette`, for one character or a batch)."""

from __future__ import annotations

import numpy as np

from engine.animation.skeleton import Skin


def palette(world: np.ndarray, skin: Skin, out: np.ndarray | None = None) -> np.ndarray:
    """(J, 4, 4) skin matrices from (N, 4, 4) world matrices, or (J, B, 4, 4) from a batch
    (N, B, 4, 4); written into `out` if given (any layout; (J, B, 3, 4) keeps only the top
    three rows)."""
    from engine.animation import pool_kernels as kern

    batch = world.ndim == 4
    if out is None:
        out = np.empty((len(skin.joints),) + world.shape[1:-2] + (4, 4), dtype=world.dtype)
    if not batch:
        world, view = world[:, None], out[:, None]
    else:
        view = out
    kern.palette(world, skin.joints, skin.inverse_bind, view)
    return out
