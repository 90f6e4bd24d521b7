"""glTF morph targets of a primitive: each target's POSITION and NORMAL deltas (zeros
where a target leaves one out), the mesh's default `weights` and the target names from
the mesh's `extras.targetNames` (three.js's convention), else `target_<m>`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.assets.gltf_reader import GltfReader


@dataclass
class MorphTargets:
    """One primitive's targets: (M, V, 3) position and normal deltas, (M,) default weights."""

    positions: np.ndarray
    normals: np.ndarray
    weights: np.ndarray
    names: list[str]


def read_targets(r: GltfReader, mesh: dict, prim: dict, where: str, n_vertices: int) -> MorphTargets | None:
    """The primitive's morph targets, or None when it has none."""
    targets = prim.get("targets")
    if not targets:
        return None
    if not isinstance(targets, list) or not all(isinstance(t, dict) for t in targets):
        raise r.error(f"{where}: 'targets' should be a list of objects")
    m = len(targets)
    deltas = {"POSITION": np.zeros((m, n_vertices, 3)), "NORMAL": np.zeros((m, n_vertices, 3))}
    for k, target in enumerate(targets):
        for attr, out in deltas.items():
            if attr in target:
                d = r.floats(target[attr], 3, f"{where} target {k} {attr}")
                if len(d) != n_vertices:
                    raise r.error(f"{where}: target {k} {attr} has {len(d)} values for {n_vertices} vertices")
                out[k] = d
    weights = np.asarray(mesh.get("weights", [0.0] * m), dtype=np.float64)
    if weights.shape != (m,) or not np.all(np.isfinite(weights)):
        raise r.error(f"{where}: the mesh's weights should be {m} finite numbers (one a target)")
    extras = mesh.get("extras")
    names = extras.get("targetNames") if isinstance(extras, dict) else None
    if not (isinstance(names, list) and len(names) == m and all(isinstance(x, str) for x in names)):
        names = [f"target_{k}" for k in range(m)]
    return MorphTargets(deltas["POSITION"], deltas["NORMAL"], weights, list(names))
