"""Linear blend skinning on the CPU, the same maths as shaders/skinned.vert: each vertex
is the weighted sum of its joints' skin matrices (every influence, K per vertex) applied
to the bind position. Dual-quaternion skinning is in engine/animation/dqs.py.

The job has ozz's shape: a mesh is prepared once (`prepare` checks its arrays and lays
them out component-major), the caller owns the output (`output`), and each frame
`skin(palette, mesh, out)` checks the palette and the output against the mesh once and
writes the positions into `out`:

    mesh = prepare(prim.positions, prim.joints, prim.weights)   # once per mesh
    out = output(mesh)                                         # (V, 3), the caller's
    skin(palette, mesh, out)                                   # each frame
    skin(palette, mesh, out, morph=offsets)                    # morphed: (V, 3) offsets added first

A morphed mesh is prepared once too: its weighted morph-target offsets
(`morph.position_offsets`) are added to the prepared bind positions inside the job.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SkinInput:
    """A mesh's bind positions, joints and weights in the component-major layout the
    skinning job reads (made once per mesh; each frame only the palette changes), and
    the number of joints a palette must have at least (its largest index + 1)."""

    positions: np.ndarray   # (3, V)
    joints: np.ndarray      # (K, V) intp
    weights: np.ndarray     # (K, V)
    joint_count: int


def prepare(positions: np.ndarray, joints: np.ndarray, weights: np.ndarray, dtype=np.float64) -> SkinInput:
    """The job's input from (V, 3) bind positions and (V, K) joints and weights, in
    `dtype` (float32 is faster); a shape that disagrees or a negative joint index is a
    ValueError here, once, not a wrong gather every frame."""
    positions, joints, weights = np.asarray(positions), np.asarray(joints), np.asarray(weights)
    if positions.ndim != 2 or positions.shape[1] != 3 or joints.ndim != 2 or weights.shape != joints.shape \
            or len(joints) != len(positions):
        raise ValueError(f"skinning: positions {positions.shape}, joints {joints.shape} and weights "
                         f"{weights.shape} must be (V, 3), (V, K) and (V, K)")
    if joints.size and joints.min() < 0:
        raise ValueError("skinning: a negative joint index")
    return SkinInput(np.ascontiguousarray(positions.T, dtype=dtype), np.ascontiguousarray(joints.T, dtype=np.intp),
                     np.ascontiguousarray(weights.T, dtype=dtype), int(joints.max()) + 1 if joints.size else 0)


def output(mesh: SkinInput) -> np.ndarray:
    """A (V, 3) array in the mesh's precision for the job to write into (the caller keeps
    it from frame to frame)."""
    return np.empty((mesh.positions.shape[1], 3), dtype=mesh.positions.dtype)


def check(palette: np.ndarray, mesh: SkinInput, out: np.ndarray) -> None:
    """The job's one check: a (J, 4, 4) or (J, 3, 4) palette with every joint the mesh
    names, and an output of (V, 3) in the mesh's precision (ValueError otherwise)."""
    if palette.ndim != 3 or palette.shape[1:] not in ((4, 4), (3, 4)) or len(palette) < mesh.joint_count:
        raise ValueError(f"skinning: a palette {palette.shape} for a mesh on {mesh.joint_count} joints "
                         f"(expected (J >= {mesh.joint_count}, 4, 4))")
    if out.shape != (mesh.positions.shape[1], 3) or out.dtype != mesh.positions.dtype:
        raise ValueError(f"skinning: the output is {out.shape} {out.dtype}, the mesh needs "
                         f"({mesh.positions.shape[1]}, 3) {mesh.positions.dtype}")


def bind_positions(mesh: SkinInput, morph: np.ndarray | None) -> np.ndarray:
    """The (3, V) positions to skin: the prepared bind positions, plus `morph` (V, 3 offsets,
    the weighted morph-target deltas of engine/animation/morph.py) where given; a ValueError
    for offsets of another shape."""
    if morph is None:
        return mesh.positions
    if morph.shape != (mesh.positions.shape[1], 3):
        raise ValueError(f"skinning: morph offsets {morph.shape} for a mesh of {mesh.positions.shape[1]} vertices "
                         f"(expected ({mesh.positions.shape[1]}, 3))")
    return mesh.positions + morph.T.astype(mesh.positions.dtype, copy=False)


def skin(palette: np.ndarray, mesh: SkinInput, out: np.ndarray, morph: np.ndarray | None = None) -> np.ndarray:
    """Skinned positions written into `out` (V, 3), which is returned: the K influences'
    3x4 matrices are gathered in one call, blended by their weights (M = sum_k w_k
    P[j_k]) and applied once, in the precision the mesh was prepared in. `morph`, (V, 3),
    is the weighted sum of the mesh's morph-target deltas, added before skinning (so a
    morphed mesh is prepared once, not each frame)."""
    check(palette, mesh, out)
    pt = bind_positions(mesh, morph)
    dtype = mesh.positions.dtype
    k, v = mesh.joints.shape
    p = np.ascontiguousarray(palette[:, :3, :].reshape(len(palette), 12).T, dtype=dtype)  # (12, J)
    gathered = np.take(p, mesh.joints.reshape(-1), axis=1).reshape(12, k, v)
    m = np.einsum("ckv,kv->cv", gathered, mesh.weights)
    o = out.T   # (3, V), a view: the rows below land in the caller's array
    np.multiply(m[0:12:4], pt[0], out=o)
    o += m[1:12:4] * pt[1]
    o += m[2:12:4] * pt[2]
    o += m[3:12:4]
    return out
