"""A recorded run (engine/run/record.py) as one glTF binary for any viewer: a node per
entity named after it (its shape as a mesh with its material, or a camera), a character's
model nodes beneath it named `ENTITY.JOINT` with its skinned meshes as root nodes
(`ENTITY.MESH.mesh`), and one clip, `run`, with a key per recorded frame at its time.

Entity nodes key translation and rotation every frame (scale where it changes, 0 while
the entity does not exist); model nodes key what changes; morph weights are keyed on
the mesh nodes where the character plays them. Every node carries `extras.entity` (and
`extras.joint`), since a viewer may rename nodes (three.js drops the dots)."""

from __future__ import annotations

import math

import numpy as np

from engine.assets.gltf_write import Builder, floats, material, pack_glb, primitive
from engine.assets.model import Primitive
from engine.run.record import Look, Recording, Track

ANIMATION = "run"
STILL = 1e-9  # a model node's channel that never moves further than this is not keyed (float noise)


class _Doc:
    """The glTF arrays being filled, with meshes, materials and inverse binds shared."""

    def __init__(self) -> None:
        self.b = Builder()
        self.nodes: list[dict] = []
        self.roots: list[int] = []
        self.meshes: list[dict] = []
        self.materials: list[dict] = []
        self.skins: list[dict] = []
        self.cameras: list[dict] = []
        self.node_of: dict[tuple[str, str | None], int] = {}
        self.morphs: list[tuple[int, str, int]] = []   # (mesh node, entity, primitive index)
        self._shared: dict[tuple, int] = {}
        self._geometry: list[dict] = []

    def node(self, name: str, parent: int | None, extras: dict, **fields) -> int:
        self.nodes.append({"name": name, **fields, "extras": extras})
        i = len(self.nodes) - 1
        if parent is None:
            self.roots.append(i)
        else:
            self.nodes[parent].setdefault("children", []).append(i)
        return i

    def shared(self, key: tuple, make) -> int:
        """The index `make()` gave for `key` the first time (a mesh, material, accessor)."""
        if key not in self._shared:
            self._shared[key] = make()
        return self._shared[key]

    def material(self, rgba: tuple) -> int:
        def make() -> int:
            self.materials.append(material(rgba))
            return len(self.materials) - 1
        return self.shared(("material", rgba), make)

    def mesh(self, key: tuple, name: str, p: Primitive, rgba: tuple) -> int:
        """A mesh of `p` in colour `rgba`; meshes of one geometry (`key`) share its arrays."""
        def geometry() -> int:
            prim = primitive(self.b, p, -1)
            targets = _targets(self.b, p)
            if targets:
                prim["targets"] = targets
            self._geometry.append(prim)
            return len(self._geometry) - 1

        def make() -> int:
            prim = {**self._geometry[self.shared(("geometry",) + key, geometry)], "material": self.material(rgba)}
            mesh = {"name": name, "primitives": [prim]}
            if "targets" in prim:   # the defaults, and the names three.js and Blender show
                mesh["weights"] = floats(p.morph_weights)
                mesh["extras"] = {"targetNames": list(p.morph_names)}
            self.meshes.append(mesh)
            return len(self.meshes) - 1
        return self.shared(("mesh", key, rgba), make)


def _targets(b: Builder, p: Primitive) -> list[dict]:
    """A primitive's morph targets, (M, V, 3) POSITION and NORMAL deltas where the model
    has them (`Primitive.morph_positions`, `morph_normals`)."""
    positions = getattr(p, "morph_positions", None)
    if positions is None:
        return []
    normals = getattr(p, "morph_normals", None)
    out = []
    for m in range(len(positions)):
        target = {"POSITION": b.add(np.asarray(positions[m], dtype=np.float32), 34962, minmax=True)}
        if normals is not None and np.any(normals[m]):
            target["NORMAL"] = b.add(np.asarray(normals[m], dtype=np.float32), 34962)
        out.append(target)
    return out


def _shape_primitive(shape: tuple) -> Primitive:
    from engine.graphics import primitives

    kind, size, radius, height = shape
    if kind == "box":
        p, n, i = primitives.box(size)
    elif kind == "sphere":
        p, n, i = primitives.sphere(radius)
    else:
        p, n, i = primitives.capsule(radius, height)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    return Primitive(name=kind, node=0, positions=p, normals=n, indices=i)


def _character(doc: _Doc, name: str, entity_node: int, look: Look) -> None:
    model = look.model
    sk = model.skeleton
    idx: list[int] = []
    for i, key in enumerate(sk.keys):
        parent = entity_node if sk.parents[i] < 0 else idx[sk.parents[i]]
        idx.append(doc.node(f"{name}.{key}", parent, {"entity": name, "joint": key}))
        doc.node_of[name, key] = idx[-1]
    skins = []
    for k, s in enumerate(model.skins):
        ibm = doc.shared(("ibm", look.model_path, k),
                         lambda s=s: doc.b.add(np.asarray(s.inverse_bind).transpose(0, 2, 1).reshape(-1, 16)))
        doc.skins.append({"name": f"{name}.{s.name}", "joints": [idx[int(j)] for j in s.joints],
                          "inverseBindMatrices": ibm})
        skins.append(len(doc.skins) - 1)
    for pi, p in enumerate(model.primitives):
        rgb = np.asarray(p.color[:3], dtype=np.float64) * (look.tint if look.tint is not None else 1.0)
        rgba = (*(float(c) for c in rgb), float(p.color[3]))
        mesh = doc.mesh((look.model_path, pi), p.name, p, rgba)
        extras = {"entity": name, "mesh": p.name, "primitive": pi}
        if p.skin is not None:  # glTF: a skinned mesh's own node is a root with no transform
            node = doc.node(f"{name}.{p.name}.mesh", None, extras, mesh=mesh, skin=skins[p.skin])
        else:
            node = doc.node(f"{name}.{p.name}.mesh", idx[p.node], extras, mesh=mesh)
        if "targets" in doc.meshes[mesh]["primitives"][0]:
            doc.morphs.append((node, name, pi))


def _entities(doc: _Doc, rec: Recording) -> None:
    for name, look in rec.looks.items():
        fields: dict = {}
        if look.shape is not None:
            kind = look.shape
            fields["mesh"] = doc.mesh(("shape", kind), kind[0], _shape_primitive(kind), look.color)
        elif look.camera is not None:
            c = look.camera
            doc.cameras.append({"type": "perspective", "perspective": {
                "yfov": math.radians(c["fov_deg"]), "znear": c["near"], "zfar": c["far"],
                "aspectRatio": c["aspect"]}})
            fields["camera"] = len(doc.cameras) - 1
        e = doc.node(name, None, {"entity": name}, **fields)
        doc.node_of[name, None] = e
        if look.model is not None:
            _character(doc, name, e, look)


def _filled(track: Track, frames: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(F, [N,] 3), (F, [N,] 4), (F, [N,] 3) keys and (F,) presence, a missing frame
    holding the nearest present one; rotations kept in one hemisphere so keys interpolate
    the short way."""
    present = np.zeros(frames, dtype=bool)
    present[:len(track.present)] = track.present
    have = np.flatnonzero(present)
    nearest = have[np.clip(np.searchsorted(have, np.arange(frames)), 0, len(have) - 1)]
    pick = {int(k): n for n, k in enumerate(np.flatnonzero(track.present))}
    rows = [pick[int(k)] for k in nearest]
    dense = [np.array([x for x in v if x is not None])[rows] for v in (track.t, track.r, track.s)]
    t, r, s = dense
    r = r / np.linalg.norm(r, axis=-1, keepdims=True)
    turns = np.sum(r[1:] * r[:-1], axis=-1) < 0
    flips = np.concatenate([np.zeros((1,) + turns.shape[1:], dtype=int), np.cumsum(turns, axis=0)]) % 2
    r = np.where(flips[..., None] == 1, -r, r)
    return t, r, s, present


def _key_node(rest: dict, key, node: int, t, r, s, entity: bool) -> None:
    """A node's rest TRS from its first key, and a channel for each path that moves (an
    entity's translation and rotation always: a key per frame)."""
    for path, values, identity in (("translation", t, (0, 0, 0)), ("rotation", r, (0, 0, 0, 1)),
                                   ("scale", s, (1, 1, 1))):
        if np.any(values[0] != identity):
            rest[path] = floats(values[0])
        if (entity and path != "scale") or np.any(np.abs(values - values[0]) > STILL):
            key(node, path, values)


def _animation(doc: _Doc, rec: Recording) -> dict:
    frames = len(rec.times)
    b = doc.b
    times = b.add(np.asarray(rec.times, dtype=np.float32), minmax=True)
    samplers: list[dict] = []
    channels: list[dict] = []

    def key(node: int, path: str, values: np.ndarray) -> None:
        samplers.append({"input": times, "output": b.add(values), "interpolation": "LINEAR"})
        channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})

    for (name, _), track in rec.tracks.items():
        node = doc.node_of.get((name, None))
        if node is not None:
            t, r, s, present = _filled(track, frames)
            _key_node(doc.nodes[node], key, node, t, r, np.where(present[:, None], s, 0.0), entity=True)
            if not present[0]:   # not there yet: hidden
                doc.nodes[node]["scale"] = [0.0, 0.0, 0.0]
    for name, track in rec.skeletons.items():
        t, r, s, _ = _filled(track, frames)
        for j, joint in enumerate(rec.looks[name].model.skeleton.keys):
            node = doc.node_of[name, joint]
            _key_node(doc.nodes[node], key, node, t[:, j], r[:, j], s[:, j], entity=False)
    for node, entity, prim in doc.morphs:
        weights = rec.tracks[entity, None].weights.get(prim)
        if weights and len(weights) == frames:
            key(node, "weights", np.asarray(weights, dtype=np.float32).reshape(-1))
    return {"name": ANIMATION, "samplers": samplers, "channels": channels,
            "extras": {"frames": frames, "dt": (rec.times[1] - rec.times[0]) if frames > 1 else None}}


def run_glb(rec: Recording, generator: str = "engine export") -> bytes:
    """The recording as GLB bytes (deterministic: the same run gives the same bytes)."""
    doc = _Doc()
    _entities(doc, rec)
    animation = _animation(doc, rec)
    gltf = {"asset": {"version": "2.0", "generator": generator}, "scene": 0,
            "scenes": [{"name": "run", "nodes": doc.roots}], "nodes": doc.nodes}
    for name, value in (("meshes", doc.meshes), ("materials", doc.materials), ("skins", doc.skins),
                        ("cameras", doc.cameras)):
        if value:
            gltf[name] = value
    if animation["channels"]:
        gltf["animations"] = [animation]
    gltf.update({"buffers": [{"byteLength": len(doc.b.blob)}], "bufferViews": doc.b.views,
                 "accessors": doc.b.accessors})
    return pack_glb(gltf, doc.b.blob)
