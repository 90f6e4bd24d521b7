"""Local-to-world job: world transforms of every node from the local quaternion-vector
pose (T, R, S), over all nodes (and characters) at once.

`world_qvs` composes quaternion-vector pairs with a uniform scale level by level, as the
seed does: (q1, v1, s1) o (q2, v2, s2) = (q1 q2, v1 + s1 q1 v2, s1 s2), for callers that
want world rotations as quaternions; the tests hold the matrix path to it.
`world_matrices`, the per-frame path to the palette, turns each local QV pair into its
4x4 once and composes by pointer jumping (log2(depth) batched matrix products for one
character) or, for a large batch, component-major by levels (`world_affine_soa`): the
same transforms, far fewer numpy calls, and exact for non-uniform scales as well (which
a QV pair cannot carry through a rotation).
"""

from __future__ import annotations

import numpy as np

from engine.assets.model import Skeleton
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


BATCH_SOA = 32  # from this many characters on, compose in component-major form


def world_matrices(skeleton: Skeleton, T, R, S, levels=None) -> np.ndarray:
    """World matrices of every node: (N, 4, 4), or (N, B, 4, 4) for a batch."""
    levels = levels if levels is not None else skeleton.levels()
    if T.ndim == 3 and T.shape[1] >= BATCH_SOA:
        rot, tra = world_affine_soa(skeleton, T, R, S, levels)
        return affine_to_matrices(rot, tra)
    world = local_matrices(T, R, S)
    for nodes, ancestors in skeleton.jumps():  # few numpy calls: log2(depth) steps, not depth
        world[nodes] = world[ancestors] @ world[nodes]
    return world


def world_affine_soa(skeleton: Skeleton, T, R, S, levels=None):
    """World rotation-scale (3, 3, N, B) and translation (3, N, B) of a batch, laid out
    component-major so each level is two einsums over contiguous arrays (numpy's stacked
    4x4 matmul costs ~10x more per character)."""
    levels = levels if levels is not None else skeleton.levels()
    rot = quat.to_matrix_soa(R.transpose(2, 0, 1)) * S.transpose(2, 0, 1)[None]
    tra = np.ascontiguousarray(T.transpose(2, 0, 1))
    parents = skeleton.parents
    for lvl in levels[1:]:
        p = parents[lvl]
        rp = rot[:, :, p]
        tra[:, lvl] = np.einsum("abkn,bkn->akn", rp, tra[:, lvl]) + tra[:, p]
        rot[:, :, lvl] = np.einsum("abkn,bckn->ackn", rp, rot[:, :, lvl])
    return rot, tra


def affine_to_matrices(rot: np.ndarray, tra: np.ndarray) -> np.ndarray:
    """(3, 3, N, B) + (3, N, B) component-major affines -> (N, B, 4, 4) matrices."""
    n, b = tra.shape[1:]
    m = np.zeros((n, b, 4, 4))
    m[..., :3, :3] = rot.transpose(2, 3, 0, 1)
    m[..., :3, 3] = tra.transpose(1, 2, 0)
    m[..., 3, 3] = 1.0
    return m
