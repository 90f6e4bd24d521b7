"""Bones for drawing and picking: joint positions in the world and (parent, child) pairs."""

from __future__ import annotations

import numpy as np


def bone_segments(ch, model: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions of every joint of character `ch` (model matrix `model`) and the
    (parent, child) index pairs between them, for bone drawing."""
    pts = (model @ ch.world)[:, :3, 3]
    parents = ch.asset.skeleton.parents
    pairs = np.array([(p, i) for i, p in enumerate(parents) if p >= 0], dtype=np.int64).reshape(-1, 2)
    return pts, pairs
