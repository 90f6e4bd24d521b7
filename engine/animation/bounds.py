"""Bounds that follow the skinned pose: a sphere per pool member around its joints'
world positions, grown by how far the mesh reaches past its joints in the bind pose
(so an arm raised by a clip or IK stays inside). Used for view culling and picking."""

from __future__ import annotations

import numpy as np

from engine.math.quat import to_matrix


def _margin(asset) -> float:
    """The farthest any skinned vertex lies from the joint that weighs most on it (bind
    pose), computed once per model (kept on it)."""
    cached = asset.__dict__.get("_bounds_margin")
    if cached is not None:
        return cached
    far = 0.0
    for prim in asset.primitives:
        if prim.skin is None or prim.joints is None:
            continue
        skin = asset.skins[prim.skin]
        bind = np.linalg.inv(skin.inverse_bind)[:, :3, 3]       # joint positions at bind
        main = prim.joints[np.arange(len(prim.joints)), np.argmax(prim.weights, axis=1)]
        far = max(far, float(np.linalg.norm(prim.positions - bind[main], axis=1).max()))
    asset.__dict__["_bounds_margin"] = far
    return far


def model_matrices(positions: np.ndarray, rotations: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """(B, 4, 4) model matrices from (B, 3) positions, (B, 4) quaternions, (B, 3) scales."""
    m = np.zeros((len(positions), 4, 4))
    m[:, :3, :3] = to_matrix(rotations) * scales[:, None, :]
    m[:, :3, 3] = positions
    m[:, 3, 3] = 1.0
    return m


def member_spheres(pool, models: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World (B, 3) centres and (B,) radii of every member's current skinned pose."""
    return member_spheres_of(pool, np.arange(pool.count), models)


def member_sphere(pool, i: int, model: np.ndarray) -> tuple[np.ndarray, float]:
    """World centre and radius of member i's current skinned pose (model matrix `model`)."""
    c, r = member_spheres_of(pool, np.array([i]), model[None])
    return c[0], float(r[0])


def member_spheres_of(pool, members: np.ndarray, models: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`member_spheres` for some members only (`models` theirs, in the same order)."""
    joints = pool.joint_positions()[members]
    world = np.einsum("bij,bnj->bni", models[:, :3, :3], joints) + models[:, None, :3, 3]
    lo, hi = world.min(axis=1), world.max(axis=1)
    scale = np.linalg.norm(models[:, :3, 0], axis=1)
    return (lo + hi) / 2, np.linalg.norm(hi - lo, axis=1) / 2 + _margin(pool.asset) * scale
