"""glTF 2.0 binary (.glb) writer for a `Model`: nodes, one skin per Skin, one mesh per
primitive, LINEAR / STEP / CUBICSPLINE clips with their extras. Output is deterministic
(the same model gives the same bytes) and passes the Khronos glTF Validator with no
warning (tests/test_export.py): skin joints with no common root get one
(`skeleton_root`), skinned mesh nodes are roots with no transform."""

from __future__ import annotations

import json
import struct

import numpy as np

from engine.assets.model import Model, Primitive

_TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}
_CT = {np.dtype(np.float32): 5126, np.dtype(np.uint16): 5123, np.dtype(np.uint32): 5125}


class Builder:
    """The binary chunk being written and its buffer views and accessors."""

    def __init__(self) -> None:
        self.blob = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def add(self, array: np.ndarray, target: int | None = None, minmax: bool = False) -> int:
        a = np.ascontiguousarray(array)
        if a.dtype == np.float64:
            a = a.astype(np.float32)
        width = 1 if a.ndim == 1 else int(np.prod(a.shape[1:]))
        flat = a.reshape(len(a), width)
        while len(self.blob) % 4:
            self.blob.append(0)
        view = {"buffer": 0, "byteOffset": len(self.blob), "byteLength": a.nbytes}
        if target is not None:
            view["target"] = target
        self.blob += a.tobytes()
        self.views.append(view)
        acc = {"bufferView": len(self.views) - 1, "componentType": _CT[a.dtype], "count": len(a),
               "type": _TYPES[width]}
        if minmax:
            acc["min"] = [float(x) for x in flat.min(axis=0)]
            acc["max"] = [float(x) for x in flat.max(axis=0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1


def floats(values) -> list[float]:
    """Plain Python floats of any array (for the JSON chunk)."""
    return [float(x) for x in np.asarray(values, dtype=np.float64).reshape(-1)]


def _top(parents: np.ndarray, node: int) -> int:
    """The root of the tree `node` is in."""
    while parents[node] >= 0:
        node = int(parents[node])
    return int(node)


def to_glb(model: Model, generator: str = "engine") -> bytes:
    """The model as GLB bytes."""
    sk = model.skeleton
    b = Builder()
    nodes: list[dict] = []
    for i in range(len(sk)):
        n: dict = {}
        if sk.names[i]:
            n["name"] = sk.names[i]
        if np.any(sk.rest_t[i] != 0):
            n["translation"] = floats(sk.rest_t[i])
        if np.any(sk.rest_r[i] != [0, 0, 0, 1]):
            n["rotation"] = floats(sk.rest_r[i])
        if np.any(sk.rest_s[i] != 1):
            n["scale"] = floats(sk.rest_s[i])
        children = [int(c) for c in np.flatnonzero(sk.parents == i)]
        if children:
            n["children"] = children
        nodes.append(n)
    skins = []
    for s in model.skins:
        ibm = b.add(np.asarray(s.inverse_bind).transpose(0, 2, 1).reshape(-1, 16))
        skins.append({"name": s.name, "joints": [int(j) for j in s.joints], "inverseBindMatrices": ibm})
    meshes, materials = [], []
    for p in model.primitives:
        materials.append(material(p.color))
        meshes.append({"name": p.name, "primitives": [primitive(b, p, len(materials) - 1)]})
        node = {"name": p.name, "mesh": len(meshes) - 1}
        if p.skin is not None:
            node["skin"] = p.skin
            nodes.append(node)
        else:
            nodes[p.node].setdefault("children", [])
            nodes.append(node)
            nodes[p.node]["children"].append(len(nodes) - 1)
    animations = []
    for clip in model.clips:
        samplers, channels = [], []
        time_cache: dict[bytes, int] = {}
        for ch in clip.channels:
            key = ch.times.tobytes()
            if key not in time_cache:
                time_cache[key] = b.add(ch.times.astype(np.float32), minmax=True)
            values = ch.values.reshape(-1, ch.values.shape[-1])
            samplers.append({"input": time_cache[key], "output": b.add(values),
                             "interpolation": ch.interpolation})
            channels.append({"sampler": len(samplers) - 1, "target": {"node": int(ch.node), "path": ch.path}})
        anim = {"name": clip.name, "samplers": samplers, "channels": channels}
        if clip.extras:
            anim["extras"] = clip.extras
        animations.append(anim)
    roots = [i for i in range(len(sk)) if sk.parents[i] < 0]
    if any(len({_top(sk.parents, j) for j in s.joints}) > 1 for s in model.skins):
        nodes.append({"name": "skeleton_root", "children": roots})  # glTF: a skin's joints share a root
        roots = [len(nodes) - 1]
    roots += [i for i in range(len(sk), len(nodes)) if "skin" in nodes[i]]
    doc = {"asset": {"version": "2.0", "generator": generator}, "scene": 0, "scenes": [{"nodes": roots}],
           "nodes": nodes, "buffers": [{"byteLength": len(b.blob)}], "bufferViews": b.views,
           "accessors": b.accessors}
    for key, value in (("skins", skins), ("meshes", meshes), ("materials", materials),
                       ("animations", animations)):
        if value:
            doc[key] = value
    return pack_glb(doc, b.blob)

def material(color) -> dict:
    """A plain PBR material of an RGBA colour (blended where alpha is below 1)."""
    out = {"pbrMetallicRoughness": {"baseColorFactor": floats(color), "metallicFactor": 0.0, "roughnessFactor": 0.8}}
    if float(color[3]) < 1.0:
        out["alphaMode"] = "BLEND"
    return out


def primitive(b: Builder, p: Primitive, material_index: int) -> dict:
    """A mesh primitive's JSON, its arrays added to `b`: positions, normals, UVs, and the
    skin influences in sets of 4 (JOINTS_n / WEIGHTS_n) as the Khronos validator wants
    them: a joint named twice in a vertex merged into one influence of the summed weight
    (the same skinning), an unused influence on joint 0."""
    attrs = {"POSITION": b.add(p.positions, 34962, minmax=True), "NORMAL": b.add(p.normals, 34962)}
    if p.uvs is not None:
        attrs["TEXCOORD_0"] = b.add(p.uvs, 34962)
    if p.joints is not None:
        width = -(-p.joints.shape[1] // 4) * 4
        pad = ((0, 0), (0, width - p.joints.shape[1]))
        joints, weights = np.pad(p.joints.astype(np.uint16), pad), np.pad(p.weights.astype(np.float32), pad)
        for k in range(1, width):  # a joint named twice in a vertex: one influence of the summed weight
            for m in range(k):
                same = (joints[:, k] == joints[:, m]) & (weights[:, m] > 0)
                weights[same, m] += weights[same, k]
                weights[same, k] = 0
        joints[weights == 0] = 0  # glTF: no joint is named with weight 0
        for n in range(width // 4):
            attrs[f"JOINTS_{n}"] = b.add(joints[:, 4 * n:4 * n + 4], 34962)
            attrs[f"WEIGHTS_{n}"] = b.add(weights[:, 4 * n:4 * n + 4], 34962)
    return {"attributes": attrs, "indices": b.add(p.indices.astype(np.uint32), 34963), "material": material_index}


def pack_glb(doc: dict, blob: bytes | bytearray) -> bytes:
    """The GLB container: header, JSON chunk (space padded), binary chunk (zero padded)."""
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    blob = bytes(blob) + b"\0" * (-len(blob) % 4)
    total = 12 + 8 + len(text) + 8 + len(blob)
    return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<II", len(text), 0x4E4F534A) + text
            + struct.pack("<II", len(blob), 0x004E4942) + blob)


def generate_main(argv: list[str], default_out: str, build, generator: str) -> int:
    """The command line of a committed model's generator: write `build()` as GLB to the
    path given (or `default_out`)."""
    from engine.core.output import write_atomic

    out = argv[0] if argv else default_out
    write_atomic(out, to_glb(build(), generator=generator))
    print(f"wrote {out}")
    return 0
