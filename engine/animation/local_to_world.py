"""Local-to-world job: world transforms of every node from local (T, R, S), one depth
level at a time over all nodes and characters at once.

Transforms stay quaternion-vector pairs with a uniform scale, as in the seed:
(q1, v1, s1) o (q2, v2, s2) = (q1 q2, v1 + s1 q1 v2, s1 s2). A skeleton with a truly
non-uniform scale anywhere (which a QV pair cannot carry through a rotation) is composed
as 4x4 matrices instead; `world_matrices` returns the same thing either way.
"""

from __future__ import annotations

import numpy as np

from engine.assets.model import Skeleton
from engine.math import quat

UNIFORM_TOLERANCE = 1e-5


def is_uniform(S: np.ndarray) -> bool:
    """True when every scale is uniform within a relative 1e-5."""
    m = np.abs(S).max(axis=-1, keepdims=True)
    spread = np.abs(S - S.mean(axis=-1, keepdims=True))
    return bool(np.all(spread <= UNIFORM_TOLERANCE * np.maximum(m, 1e-30)))


def world_qvs(skeleton: Skeleton, T, R, S, levels=None):
    """World (t, q, s) with s uniform (B, N, 1), composed level by level."""
    levels = levels if levels is not None else skeleton.levels()
    parents = skeleton.parents
    s_local = S.mean(axis=-1, keepdims=True)
    wt, wq, ws = T.copy(), R.copy(), s_local.copy()
    for lvl in levels[1:]:  # level 0 are the roots: world = local
        p = parents[lvl]
        has = p >= 0
        nodes, pp = lvl[has], p[has]
        wq[:, nodes] = quat.mul(wq[:, pp], R[:, nodes])
        wt[:, nodes] = wt[:, pp] + ws[:, pp] * quat.rotate(wq[:, pp], T[:, nodes])
        ws[:, nodes] = ws[:, pp] * s_local[:, nodes]
    return wt, wq, ws


def local_matrices(T, R, S) -> np.ndarray:
    m = np.zeros(T.shape[:-1] + (4, 4))
    m[..., :3, :3] = quat.to_matrix(R) * S[..., None, :]
    m[..., :3, 3] = T
    m[..., 3, 3] = 1.0
    return m


def qvs_to_matrices(t, q, s) -> np.ndarray:
    m = np.zeros(t.shape[:-1] + (4, 4))
    m[..., :3, :3] = quat.to_matrix(q) * s[..., None]
    m[..., :3, 3] = t
    m[..., 3, 3] = 1.0
    return m


def world_matrices(skeleton: Skeleton, T, R, S, levels=None) -> np.ndarray:
    """(B, N, 4, 4) world matrices of every node."""
    if is_uniform(S):
        return qvs_to_matrices(*world_qvs(skeleton, T, R, S, levels))
    levels = levels if levels is not None else skeleton.levels()
    local = local_matrices(T, R, S)
    world = local.copy()
    for lvl in levels:
        p = skeleton.parents[lvl]
        has = p >= 0
        world[:, lvl[has]] = world[:, p[has]] @ local[:, lvl[has]]
    return world
