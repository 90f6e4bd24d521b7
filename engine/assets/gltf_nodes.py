"""glTF nodes into a Skeleton (breadth-first order, parents first; TRS or matrix
per node) and skins into Skin (joints as skeleton indices, inverse bind matrices)."""

from __future__ import annotations

import numpy as np

from engine.assets.gltf_reader import GltfReader
from engine.assets.model import Skeleton, Skin
from engine.math import quat


def node_trs(r: GltfReader, n: dict, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    where = f"node {i}"
    if "matrix" in n:
        m = n["matrix"]
        if not isinstance(m, list) or len(m) != 16 or not all(isinstance(x, int | float) for x in m):
            raise r.error(f"{where}: matrix should be 16 numbers")
        mat = np.asarray(m, dtype=np.float64).reshape(4, 4).T
        if not np.all(np.isfinite(mat)):
            raise r.error(f"{where}: matrix holds NaN or infinite values")
        t = mat[:3, 3].copy()
        basis = mat[:3, :3]
        s = np.linalg.norm(basis, axis=0)
        if np.linalg.det(basis) < 0:
            s[0] = -s[0]
        if np.any(np.abs(s) < 1e-12):
            raise r.error(f"{where}: matrix has a zero scale")
        q = quat.from_matrix(basis / s)
        return t, q, s
    t = np.asarray(n.get("translation", [0, 0, 0]), dtype=np.float64)
    q = np.asarray(n.get("rotation", [0, 0, 0, 1]), dtype=np.float64)
    s = np.asarray(n.get("scale", [1, 1, 1]), dtype=np.float64)
    if t.shape != (3,) or q.shape != (4,) or s.shape != (3,):
        raise r.error(f"{where}: translation, rotation or scale has the wrong length")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q)) and np.all(np.isfinite(s))):
        raise r.error(f"{where}: TRS holds NaN or infinite values")
    nq = np.linalg.norm(q)
    if nq < 1e-12:
        raise r.error(f"{where}: rotation quaternion has zero length")
    return t, q / nq, s


def read_skeleton(r: GltfReader, nodes: list) -> tuple[Skeleton, dict[int, int]]:
    parent = [-1] * len(nodes)
    for i, n in enumerate(nodes):
        if not isinstance(n, dict):
            raise r.error(f"node {i}: not an object")
        for c in n.get("children", []):
            if not isinstance(c, int) or not 0 <= c < len(nodes):
                raise r.error(f"node {i}: child {c!r} out of range")
            if parent[c] != -1 or c == i:
                raise r.error(f"node {c}: has two parents (the node tree is not a tree)")
            parent[c] = i
    scenes = r.doc.get("scenes")
    if scenes:
        si = r.doc.get("scene", 0)
        roots = r.item("scenes", si, "scene").get("nodes", [])
    else:
        roots = [i for i, p in enumerate(parent) if p == -1]
    order: list[int] = []
    queue = list(roots)
    seen: set[int] = set()
    while queue:  # breadth first: parents before children
        i = queue.pop(0)
        if not isinstance(i, int) or not 0 <= i < len(nodes) or i in seen:
            raise r.error(f"scene: node {i!r} is out of range or listed twice")
        seen.add(i)
        order.append(i)
        queue.extend(nodes[i].get("children", []))
    # nodes outside the scene (skins may still name them): keep them as extra roots
    for i in range(len(nodes)):
        if i not in seen and parent[i] == -1:
            stack = [i]
            while stack:
                j = stack.pop(0)
                if j in seen:
                    raise r.error(f"node {j}: the node tree has a cycle")
                seen.add(j)
                order.append(j)
                stack.extend(nodes[j].get("children", []))
    if len(order) != len(nodes):
        raise r.error("the node tree has a cycle")
    where = {file_i: k for k, file_i in enumerate(order)}
    names = [str(nodes[i].get("name", "")) for i in order]
    counts: dict[str, int] = {}
    for nm in names:
        counts[nm] = counts.get(nm, 0) + 1
    keys = [nm if nm and counts[nm] == 1 else f"node_{fi}" for nm, fi in zip(names, order, strict=True)]
    trs = [node_trs(r, nodes[i], i) for i in order]
    sk = Skeleton(
        names=names, keys=keys,
        parents=np.array([where[parent[i]] if parent[i] >= 0 else -1 for i in order], dtype=np.int64),
        rest_t=np.array([t for t, _, _ in trs]).reshape(-1, 3),
        rest_r=np.array([q for _, q, _ in trs]).reshape(-1, 4),
        rest_s=np.array([s for _, _, s in trs]).reshape(-1, 3),
        file_index=np.array(order, dtype=np.int64),
    )
    return sk, where


def read_skin(r: GltfReader, i: int, s: dict, order: dict[int, int]) -> Skin:
    where = f"skin {i}"
    joints = r.get(s, "joints", list, where)
    if not joints:
        raise r.error(f"{where}: no joints")
    for j in joints:
        if not isinstance(j, int) or j not in order:
            raise r.error(f"{where}: joint node {j!r} out of range")
    if "inverseBindMatrices" in s:
        ibm = r.floats(s["inverseBindMatrices"], 16, f"{where} inverseBindMatrices")
        if len(ibm) < len(joints):
            raise r.error(f"{where}: {len(ibm)} inverse bind matrices for {len(joints)} joints")
        ibm = ibm[: len(joints)].reshape(-1, 4, 4).transpose(0, 2, 1)
    else:
        ibm = np.tile(np.eye(4), (len(joints), 1, 1))
    return Skin(str(s.get("name", f"skin_{i}")), np.array([order[j] for j in joints]), ibm)
