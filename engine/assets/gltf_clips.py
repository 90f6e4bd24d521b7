"""glTF animations into Clips: translation, rotation and scale channels, and `weights`
channels (morph target weights, one value per target a key) as the clip's `morphs`; each
sampler's interpolation (LINEAR, STEP, CUBICSPLINE) and keys checked."""

from __future__ import annotations

import numpy as np

from engine.assets.gltf_reader import GltfReader
from engine.assets.model import Channel, Clip

PATH_DIM = {"translation": 3, "rotation": 4, "scale": 3}


def read_clip(r: GltfReader, i: int, a: dict, order: dict[int, int]) -> Clip:
    where = f"animation {i}"
    samplers = r.get(a, "samplers", list, where)
    channels: list[Channel] = []
    morphs: list[Channel] = []
    for ci, ch in enumerate(r.get(a, "channels", list, where)):
        cw = f"{where} channel {ci}"
        target = r.get(ch, "target", dict, cw)
        path = target.get("path")
        if path not in PATH_DIM and path != "weights":
            raise r.error(f"{cw}: unknown target path {path!r}")
        node = target.get("node")
        if node is None:
            continue
        if not isinstance(node, int) or node not in order:
            raise r.error(f"{cw}: target node {node!r} out of range")
        si = ch.get("sampler")
        if not isinstance(si, int) or not 0 <= si < len(samplers):
            raise r.error(f"{cw}: sampler {si!r} out of range")
        s = samplers[si]
        interp = s.get("interpolation", "LINEAR")
        if interp not in ("LINEAR", "STEP", "CUBICSPLINE"):
            raise r.error(f"{cw}: unknown interpolation {interp!r}")
        times = r.floats(r.get(s, "input", int, f"{where} sampler {si}"), 1, f"{cw} input")[:, 0]
        dim = PATH_DIM[path] if path in PATH_DIM else _target_count(r, node, cw)
        values = r.floats(r.get(s, "output", int, f"{where} sampler {si}"), 1 if path == "weights" else dim,
                          f"{cw} output")
        if path == "weights" and len(values) % dim == 0:
            values = values.reshape(-1, dim)
        if len(times) == 0:
            raise r.error(f"{cw}: no keyframes")
        if np.any(np.diff(times) <= 0):
            raise r.error(f"{cw}: key times are not strictly increasing")
        per = 3 if interp == "CUBICSPLINE" else 1
        if len(values) != per * len(times):
            raise r.error(f"{cw}: {len(values)} output values for {len(times)} keys")
        if per == 3:
            values = values.reshape(len(times), 3, dim)
        elif path == "rotation" and np.any(np.linalg.norm(values, axis=-1) < 1e-12):
            k = int(np.flatnonzero(np.linalg.norm(values, axis=-1) < 1e-12)[0])
            raise r.error(f"{cw}: rotation key {k} is a zero quaternion (no rotation has length 0)")
        (morphs if path == "weights" else channels).append(Channel(order[node], path, interp, times, values))
    name = str(a.get("name") or f"animation_{i}")
    extras = a.get("extras") if isinstance(a.get("extras"), dict) else {}
    return Clip(name, channels, extras, morphs)


def _target_count(r: GltfReader, node: int, where: str) -> int:
    """How many morph targets the mesh on `node` has (a weights channel's values per key)."""
    n = r.item("nodes", node, where)
    if "mesh" not in n:
        raise r.error(f"{where}: animates the weights of node {node}, which has no mesh")
    prims = r.item("meshes", n["mesh"], where).get("primitives", [])
    count = len(prims[0].get("targets", [])) if prims else 0
    if count == 0:
        raise r.error(f"{where}: animates the weights of mesh {n['mesh']}, which has no morph targets")
    return count
