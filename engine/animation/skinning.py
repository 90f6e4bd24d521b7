"""Skinning job on the CPU, the same maths as shaders/skinned.vert: each vertex is the
weighted sum of its 4 joints' skin matrices applied to the bind position."""

from __future__ import annotations

import numpy as np


def skin_positions(palette: np.ndarray, positions: np.ndarray, joints: np.ndarray,
                   weights: np.ndarray) -> np.ndarray:
    """(V, 3) skinned positions from a (J, 4, 4) palette, 4 joints and weights per vertex."""
    rot = palette[:, :3, :3]
    tra = palette[:, :3, 3]
    out = np.zeros((len(positions), 3), dtype=np.result_type(palette, positions))
    for k in range(4):
        j = joints[:, k]
        w = weights[:, k:k + 1]
        out += w * (np.einsum("vij,vj->vi", rot[j], positions) + tra[j])
    return out


def skin_normals(palette: np.ndarray, normals: np.ndarray, joints: np.ndarray,
                 weights: np.ndarray) -> np.ndarray:
    """Blended rotation of normals (renormalised); exact for rigid and uniform-scale skins."""
    rot = palette[:, :3, :3]
    out = np.zeros((len(normals), 3))
    for k in range(4):
        out += weights[:, k:k + 1] * np.einsum("vij,vj->vi", rot[joints[:, k]], normals)
    n = np.linalg.norm(out, axis=1, keepdims=True)
    return out / np.where(n > 0, n, 1)
