"""Palette job: the skin matrix of each joint, M = (world transform of the joint) *
(inverse bind matrix), the bone matrix buffer the vertex shader blends."""

from __future__ import annotations

import numpy as np

from engine.assets.model import Skin


def palette(world: np.ndarray, skin: Skin) -> np.ndarray:
    """(B, J, 4, 4) skin matrices from (B, N, 4, 4) world matrices."""
    return world[:, skin.joints] @ skin.inverse_bind
