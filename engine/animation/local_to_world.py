"""Local-to-world job: world transforms of every node from the local quaternion-vector
pose (T, R, S), over all nodes (and characters) at once.

`world_matrices` is the job: each local pair turned into its matrix and composed with
its parent's, parents first, by one compiled loop (`pool_kernels.world_matrices`) for one
character or a batch, exact for non-uniform scales as well (which a QV pair cannot carry
through a rotation). It is the one local-to-world: `world_transforms` reads world
positions and quaternions off its matrices for callers that want rotations as
quaternions (retargeting).
"""

from __future__ import annotations

import numpy as np

from engine.animation.skeleton import Skeleton
from engine.math import quat


def world_transforms(skeleton: Skeleton, T, R, S) -> tuple[np.ndarray, np.ndarray]:
    """World positions (N, [F,] 3) and rotations (N, [F,] 4) of every node, read off
    `world_matrices` (the rotation is the world matrix's with its columns' scale divided
    out), for callers that work on world rotations as quaternions (retargeting). Over
    frames (N, F, ...), each node's quaternions keep to the hemisphere of the frame before
    (q and -q are one rotation), so keys made from them interpolate the short way."""
    world = world_matrices(skeleton, T, R, S)
    basis = world[..., :3, :3]
    q = quat.from_matrix(basis / np.linalg.norm(basis, axis=-2, keepdims=True))
    if q.ndim == 3 and q.shape[1] > 1:
        flips = np.where(np.einsum("nfc,nfc->nf", q[:, 1:], q[:, :-1]) < 0, -1.0, 1.0)
        q[:, 1:] *= np.cumprod(flips, axis=1)[..., None]
    return world[..., :3, 3].copy(), q


def local_matrices(T, R, S) -> np.ndarray:
    """4x4 matrices of local (T, R, S) transforms."""
    m = np.zeros(T.shape[:-1] + (4, 4))
    m[..., :3, :3] = quat.to_matrix(R) * S[..., None, :]
    m[..., :3, 3] = T
    m[..., 3, 3] = 1.0
    return m


def overflowing_node(world: np.ndarray) -> int | None:
    """The first node whose world matrix (N, 4, 4) or (N, B, 4, 4) holds a NaN or an
    infinity (finite inputs too large to compose), else None."""
    bad = np.flatnonzero(~np.isfinite(world.reshape(len(world), -1)).all(axis=1))
    return int(bad[0]) if bad.size else None


def world_matrices(skeleton: Skeleton, T, R, S, out: np.ndarray | None = None) -> np.ndarray:
    """World matrices of every node: (N, 4, 4) from (N, dim) poses, or (N, B, 4, 4) for a
    batch (N, B, dim); written into `out` if given (float64 by default)."""
    from engine.animation import pool_kernels as kern

    batch = T.ndim == 3
    if out is None:
        out = np.empty(T.shape[:-1] + (4, 4))
    if len(skeleton.parents) != len(T) or out.shape != T.shape[:-1] + (4, 4):
        raise ValueError(f"a pose of {len(T)} nodes for a skeleton of {len(skeleton.parents)}, out {out.shape}")
    cols = (T, R, S, out) if batch else (T[:, None], R[:, None], S[:, None], out[:, None])
    kern.world_matrices(skeleton.order(), skeleton.parents, *cols)
    return out
