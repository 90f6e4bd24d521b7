"""glTF meshes into Primitives: triangle-list primitives with positions, normals (flat
when absent), UVs, skin influences (every JOINTS_n/WEIGHTS_n set) and base colour."""

from __future__ import annotations

import base64

import numpy as np

from engine.animation.influences import order_influences
from engine.assets.gltf_morph import read_targets
from engine.assets.gltf_reader import GltfReader
from engine.assets.model import Primitive, Skin
from engine.errors import EngineError


def _material(r: GltfReader, index: int | None) -> tuple[tuple, np.ndarray | None]:
    if index is None:
        return (0.8, 0.8, 0.8, 1.0), None
    m = r.item("materials", index, "primitive material")
    pbr = m.get("pbrMetallicRoughness", {})
    color = tuple(float(x) for x in pbr.get("baseColorFactor", [1, 1, 1, 1]))
    if len(color) != 4:
        raise r.error(f"material {index}: baseColorFactor should be 4 numbers")
    tex = None
    info = pbr.get("baseColorTexture")
    if isinstance(info, dict) and "index" in info:
        tex = _texture(r, info["index"])
    return color, tex


def _texture(r: GltfReader, index: int) -> np.ndarray | None:
    t = r.item("textures", index, "baseColorTexture")
    if "source" not in t:
        return None
    img = r.item("images", t["source"], f"texture {index}")
    if "bufferView" in img:
        data, off, length, _ = r.view(img["bufferView"], f"image {t['source']}")
        blob = data[off: off + length]
    elif "uri" in img:
        uri = img["uri"]
        if uri.startswith("data:"):
            blob = base64.b64decode(uri.split(",", 1)[1])
        else:
            from urllib.parse import unquote

            try:
                blob = (r.path.parent / unquote(uri)).read_bytes()
            except OSError:
                raise r.error(f"image {t['source']}: cannot read '{uri}'") from None
    else:
        return None
    from engine.assets.image import decode_image

    return decode_image(blob, f"{r.file}: image {t['source']}")


def read_primitives(r: GltfReader, nodes: list, order: dict[int, int], skins: list[Skin]) -> list[Primitive]:
    out: list[Primitive] = []
    for file_i in range(len(nodes)):  # file order, as the pose contract asks
        n = nodes[file_i]
        if "mesh" not in n:
            continue
        mesh = r.item("meshes", n["mesh"], f"node {file_i}")
        skin_i = n.get("skin")
        if skin_i is not None and not (isinstance(skin_i, int) and 0 <= skin_i < len(skins)):
            raise r.error(f"node {file_i}: skin {skin_i!r} out of range")
        for pi, p in enumerate(r.get(mesh, "primitives", list, f"mesh {n['mesh']}")):
            where = f"mesh {n['mesh']} primitive {pi}"
            if p.get("mode", 4) != 4:
                continue  # only triangle lists are drawn
            attrs = r.get(p, "attributes", dict, where)
            if "POSITION" not in attrs:
                raise r.error(f"{where}: no POSITION attribute")
            pos = r.floats(attrs["POSITION"], 3, f"{where} POSITION")
            if "indices" in p:
                idx = r.accessor(p["indices"], f"{where} indices").reshape(-1).astype(np.int64)
                if len(idx) and (idx.min() < 0 or idx.max() >= len(pos)):
                    raise r.error(f"{where}: an index points past the {len(pos)} vertices")
            else:
                idx = np.arange(len(pos))
            idx = idx[: len(idx) - len(idx) % 3].astype(np.uint32)
            nrm = (r.floats(attrs["NORMAL"], 3, f"{where} NORMAL") if "NORMAL" in attrs
                   else flat_normals(pos, idx))
            uvs = r.floats(attrs["TEXCOORD_0"], 2, f"{where} TEXCOORD_0") if "TEXCOORD_0" in attrs else None
            joints = weights = None
            if skin_i is not None and "JOINTS_0" in attrs and "WEIGHTS_0" in attrs:
                joints, weights = _influences(r, attrs, where, len(pos), len(skins[skin_i].joints))
            color, tex = _material(r, p.get("material"))
            name = str(mesh.get("name") or f"mesh_{n['mesh']}")
            prim = Primitive(name=name, node=order[file_i], positions=pos, normals=nrm,
                             indices=idx, uvs=uvs, joints=joints,
                             weights=weights,
                             skin=skin_i if joints is not None else None, color=color,
                             texture=tex)
            targets = read_targets(r, mesh, p, where, len(pos))
            if targets is not None:
                prim.morph_positions, prim.morph_normals = targets.positions, targets.normals
                prim.morph_weights, prim.morph_names = targets.weights, targets.names
            out.append(prim)
    return out


def _influences(r: GltfReader, attrs: dict, where: str, n_vertices: int,
                n_joints: int) -> tuple[np.ndarray, np.ndarray]:
    """Every JOINTS_n / WEIGHTS_n pair of a primitive as one (V, K) table, heaviest first
    (engine.animation.influences), weights normalised over all the sets together."""
    joint_sets, weight_sets = [], []
    n = 0
    while f"JOINTS_{n}" in attrs or f"WEIGHTS_{n}" in attrs:
        if f"JOINTS_{n}" not in attrs or f"WEIGHTS_{n}" not in attrs:
            missing = "WEIGHTS" if f"JOINTS_{n}" in attrs else "JOINTS"
            raise r.error(f"{where}: JOINTS_{n} / WEIGHTS_{n} come in pairs ({missing}_{n} is missing)")
        j = r.accessor(attrs[f"JOINTS_{n}"], f"{where} JOINTS_{n}")
        w = r.floats(attrs[f"WEIGHTS_{n}"], 4, f"{where} WEIGHTS_{n}")
        if j.shape[1] != 4 or len(j) != n_vertices or len(w) != n_vertices:
            raise r.error(f"{where}: JOINTS_{n} / WEIGHTS_{n} do not match the vertices")
        joint_sets.append(j.astype(np.int64))
        weight_sets.append(w)
        n += 1
    joints = np.concatenate(joint_sets, axis=1)
    weights = normalise_weights(np.concatenate(weight_sets, axis=1), r.file, where)
    used = weights > 0
    if np.any(joints[used] >= n_joints) or np.any(joints < 0):
        raise r.error(f"{where}: a joint index is beyond the skin's {n_joints} joints")
    return order_influences(joints, weights)


def normalise_weights(weights: np.ndarray, file: str, where: str) -> np.ndarray:
    """Weights divided by their sum; a vertex whose weights sum to zero is an error."""
    if np.any(weights < 0):
        raise EngineError(f"{where}: negative skin weights", file)
    total = weights.sum(axis=1, keepdims=True)
    bad = np.flatnonzero(total[:, 0] <= 1e-12)
    if len(bad):
        raise EngineError(f"{where}: the weights of vertex {bad[0]} sum to zero "
                          f"({len(bad)} such vertices)", file)
    return weights / total


def flat_normals(pos: np.ndarray, idx: np.ndarray) -> np.ndarray:
    n = np.zeros_like(pos)
    tri = idx.reshape(-1, 3)
    fn = np.cross(pos[tri[:, 1]] - pos[tri[:, 0]], pos[tri[:, 2]] - pos[tri[:, 0]])
    for k in range(3):
        np.add.at(n, tri[:, k], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.where(length > 0, length, 1)
