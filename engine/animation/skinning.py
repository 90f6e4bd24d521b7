"""Linear blend skinning on the CPU, the same maths as shaders/skinned.vert: each vertex
is the weighted sum of its joints' skin matrices (every influence, K per vertex) applied
to the bind position. Dual-quaternion skinning is in engine/animation/dqs.py."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SkinInput:
    """A mesh's bind positions, joints and weights in the component-major layout the
    skinning job reads (made once per mesh; each frame only the palette changes)."""

    positions: np.ndarray   # (3, V)
    joints: np.ndarray      # (K, V) intp
    weights: np.ndarray     # (K, V)


def prepare(positions: np.ndarray, joints: np.ndarray, weights: np.ndarray, dtype=np.float64) -> SkinInput:
    return SkinInput(np.ascontiguousarray(positions.T, dtype=dtype), np.ascontiguousarray(joints.T, dtype=np.intp),
                     np.ascontiguousarray(weights.T, dtype=dtype))


def skin(palette: np.ndarray, mesh: SkinInput, morph: np.ndarray | None = None) -> np.ndarray:
    """(V, 3) skinned positions: the K influences' 3x4 matrices are gathered in one call,
    blended by their weights (M = sum_k w_k P[j_k]) and applied once, in the precision
    the mesh was prepared in (float32 is faster). `morph`, (V, 3), is the weighted sum of
    the mesh's morph-target deltas (engine/animation/morph.py), added before skinning."""
    dtype = mesh.positions.dtype
    k, v = mesh.joints.shape
    p = np.ascontiguousarray(palette[:, :3, :].reshape(len(palette), 12).T, dtype=dtype)  # (12, J)
    gathered = np.take(p, mesh.joints.reshape(-1), axis=1).reshape(12, k, v)
    m = np.einsum("ckv,kv->cv", gathered, mesh.weights)
    pt = mesh.positions if morph is None else mesh.positions + morph.T.astype(dtype)
    out = m[0:12:4] * pt[0]
    out += m[1:12:4] * pt[1]
    out += m[2:12:4] * pt[2]
    out += m[3:12:4]
    return out.T


def skin_positions(palette: np.ndarray, positions: np.ndarray, joints: np.ndarray,
                   weights: np.ndarray) -> np.ndarray:
    """(V, 3) skinned positions from a (J, 4, 4) palette, (V, K) joints and weights."""
    return skin(palette, prepare(positions, joints, weights, np.result_type(palette, positions)))


def skin_normals(palette: np.ndarray, normals: np.ndarray, joints: np.ndarray,
                 weights: np.ndarray) -> np.ndarray:
    """Blended rotation of normals (renormalised); exact for rigid and uniform-scale skins."""
    rot = palette[:, :3, :3]
    out = np.zeros((len(normals), 3))
    for k in range(joints.shape[1]):
        out += weights[:, k:k + 1] * np.einsum("vij,vj->vi", rot[joints[:, k]], normals)
    n = np.linalg.norm(out, axis=1, keepdims=True)
    return out / np.where(n > 0, n, 1)
