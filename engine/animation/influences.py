"""Skin influences per vertex: glTF's JOINTS_n / WEIGHTS_n sets merged into one (V, K)
table, heaviest first, and the 8 (two attribute sets of 4) the vertex shaders read.

The CPU keeps every influence; the GPU keeps the 8 heaviest, renormalised, so the two
agree exactly wherever a vertex has 8 influences or fewer. Heaviest first also makes a
vertex's first influence its main one, which dual-quaternion skinning takes the sign of
every other joint's rotation from."""

from __future__ import annotations

import numpy as np

GPU_INFLUENCES = 8


def order_influences(joints: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(V, K) joints (uint16) and weights (float32), each row sorted by weight, heaviest
    first (ties keep file order), unused entries weigh 0 on joint 0, and K trimmed to the
    largest count per vertex (at least 4, the width every loader and writer assumes)."""
    weights = np.asarray(weights, dtype=np.float64)
    order = np.argsort(-weights, axis=1, kind="stable")
    w = np.take_along_axis(weights, order, axis=1)
    j = np.take_along_axis(np.asarray(joints, dtype=np.int64), order, axis=1)
    j = np.where(w > 0, j, 0)
    k = max(4, int(np.count_nonzero(w > 0, axis=1).max(initial=0)))
    if k > w.shape[1]:
        pad = k - w.shape[1]
        w = np.pad(w, ((0, 0), (0, pad)))
        j = np.pad(j, ((0, 0), (0, pad)))
    return j[:, :k].astype(np.uint16), w[:, :k].astype(np.float32)


def gpu_influences(joints: np.ndarray, weights: np.ndarray) -> dict[str, np.ndarray]:
    """Vertex attributes for the skinned shaders: `joints` / `weights` (4 each) and, when
    a vertex has more than 4 influences, `joints1` / `weights1` too; past 8, the 8
    heaviest, renormalised to sum 1."""
    order = np.argsort(-np.asarray(weights, dtype=np.float64), axis=1, kind="stable")[:, :GPU_INFLUENCES]
    w = np.take_along_axis(np.asarray(weights, dtype=np.float64), order, axis=1)
    j = np.take_along_axis(np.asarray(joints, dtype=np.int64), order, axis=1)
    used = int(np.count_nonzero(w > 0, axis=1).max(initial=0))
    width = 4 if used <= 4 else GPU_INFLUENCES
    w = np.pad(w, ((0, 0), (0, width - w.shape[1])))[:, :width]
    j = np.pad(j, ((0, 0), (0, width - j.shape[1])))[:, :width]
    total = w.sum(axis=1, keepdims=True)
    w = (w / np.where(total > 0, total, 1)).astype(np.float32)
    j = j.astype(np.uint32)
    attrs = {"joints": np.ascontiguousarray(j[:, :4]), "weights": np.ascontiguousarray(w[:, :4])}
    if width > 4:
        attrs["joints1"] = np.ascontiguousarray(j[:, 4:])
        attrs["weights1"] = np.ascontiguousarray(w[:, 4:])
    return attrs
