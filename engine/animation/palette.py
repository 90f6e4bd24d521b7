"""Palette job: the skin matrix of each joint, M = (world transform of the joint) *
(inverse bind matrix), the bone matrix buffer the vertex shader blends."""

from __future__ import annotations

import numpy as np

from engine.assets.model import Skin


def palette(world: np.ndarray, skin: Skin) -> np.ndarray:
    """(J, 4, 4) skin matrices from (N, 4, 4) world matrices, or (J, B, 4, 4) from a batch."""
    w = world[skin.joints]
    if w.ndim == 4:
        return w @ skin.inverse_bind[:, None]
    return w @ skin.inverse_bind


def palette_soa(rot: np.ndarray, tra: np.ndarray, skin: Skin):
    """Skin matrices of a batch in component-major form: (3, 3, J, B) and (3, J, B)."""
    ib = skin.inverse_bind.astype(rot.dtype, copy=False)
    r = rot[:, :, skin.joints]
    t = tra[:, skin.joints]
    prot = np.einsum("abjn,bcj->acjn", r, ib[:, :3, :3].transpose(1, 2, 0))
    ptra = np.einsum("abjn,bj->ajn", r, ib[:, :3, 3].T) + t
    return prot, ptra
