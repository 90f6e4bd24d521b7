"""Local-to-world job: world transforms of every node from the local quaternion-vector
pose (T, R, S), over all nodes (and characters) at once.

`world_matrices` is the job: each local pair turned into its matrix and composed with
its parent's, parents first, by one compiled loop (`pool_kernels.world_matrices`) for one
character or a batch, exact for non-uniform scales as well (which a QV pair cannot carry
through a rotation). `world_qvs` composes quaternion-vector pairs with a uniform scale
level by level, as the seed does, (q1, v1, s1) o (q2, v2, s2) = (q1 q2, v1 + s1 q1 v2,
s1 s2), for callers that want world rotations as quaternions (retargeting); the tests
hold the two to each other.
"""

from __future__ import annotations

import numpy as np

from engine.animation.skeleton import Skeleton
from engine.math import quat


def world_qvs(skeleton: Skeleton, T, R, S, levels=None):
    """World (t, q, s) of every node, s uniform (N, ..., 1), composed level by level."""
    parents = skeleton.parents
    s_local = S.mean(axis=-1, keepdims=True)
    wt, wq, ws = T.copy(), R.copy(), s_local.copy()
    for lvl in (levels if levels is not None else skeleton.levels())[1:]:  # level 0: roots
        p = parents[lvl]
        wq[lvl] = quat.mul(wq[p], R[lvl])
        wt[lvl] = wt[p] + ws[p] * quat.rotate(wq[p], T[lvl])
        ws[lvl] = ws[p] * s_local[lvl]
    return wt, wq, ws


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
