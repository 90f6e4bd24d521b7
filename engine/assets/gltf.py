"""glTF 2.0 reader (.gltf with external or base64 buffers, and .glb) into a `Model`.

Every index, offset and length is checked, so a broken file gives one EngineError that
names the file and the element (`accessor 3: reads past the end of bufferView 2`).
"""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path
from typing import Any

import numpy as np

from engine.animation.influences import order_influences
from engine.assets.model import Channel, Clip, Model, Primitive, Skeleton, Skin
from engine.errors import EngineError
from engine.math import quat

COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32,
             5126: np.float32}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
PATH_DIM = {"translation": 3, "rotation": 4, "scale": 3}


class _Reader:
    def __init__(self, path: Path):
        self.path = path
        self.file = str(path)
        raw = self._read_bytes(path)
        bin_chunk = None
        if raw[:4] == b"glTF":
            doc_bytes, bin_chunk = self._split_glb(raw)
        else:
            doc_bytes = raw
        try:
            self.doc = json.loads(doc_bytes.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            line = getattr(exc, "lineno", None)
            raise EngineError(f"malformed glTF JSON: {exc}", self.file, line) from None
        if not isinstance(self.doc, dict):
            raise self.error("the JSON document is not an object")
        version = str(self.get(self.doc, "asset", dict, "asset").get("version", ""))
        if not version.startswith("2"):
            raise self.error(f"glTF version {version or '?'} is not supported (2.0 only)")
        self.bin = bin_chunk
        self._buffers: dict[int, bytes] = {}

    # -- plumbing ----------------------------------------------------------------
    def error(self, message: str) -> EngineError:
        return EngineError(message, self.file)

    def _read_bytes(self, path: Path) -> bytes:
        try:
            return path.read_bytes()
        except FileNotFoundError:
            raise EngineError("model not found", str(path)) from None
        except OSError as exc:
            raise EngineError(f"cannot read model: {exc.strerror}", str(path)) from None

    def _split_glb(self, raw: bytes) -> tuple[bytes, bytes | None]:
        if len(raw) < 20:
            raise self.error("GLB file is truncated (no header)")
        _, version, length = struct.unpack_from("<4sII", raw, 0)
        if version != 2:
            raise self.error(f"GLB version {version} is not supported")
        if length > len(raw):
            raise self.error(f"GLB file is truncated ({len(raw)} of {length} bytes)")
        offset, json_chunk, bin_chunk = 12, None, None
        while offset + 8 <= length:
            clen, ctype = struct.unpack_from("<II", raw, offset)
            data = raw[offset + 8: offset + 8 + clen]
            if len(data) < clen:
                raise self.error("GLB chunk runs past the end of the file")
            if ctype == 0x4E4F534A and json_chunk is None:
                json_chunk = data
            elif ctype == 0x004E4942 and bin_chunk is None:
                bin_chunk = data
            offset += 8 + clen
        if json_chunk is None:
            raise self.error("GLB file has no JSON chunk")
        return json_chunk, bin_chunk

    def get(self, obj: dict, key: str, kind: type, where: str, default: Any = ...) -> Any:
        if key not in obj:
            if default is ...:
                raise self.error(f"{where}: missing '{key}'")
            return default
        value = obj[key]
        ok = isinstance(value, kind) and not (kind in (int, float) and isinstance(value, bool))
        if kind is float:
            ok = isinstance(value, int | float) and not isinstance(value, bool)
        if not ok:
            raise self.error(f"{where}: '{key}' should be {kind.__name__}")
        return value

    def item(self, collection: str, index: Any, where: str) -> dict:
        items = self.doc.get(collection, [])
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(items):
            raise self.error(f"{where}: {collection} index {index!r} out of range (0..{len(items) - 1})")
        obj = items[index]
        if not isinstance(obj, dict):
            raise self.error(f"{collection} {index}: not an object")
        return obj

    def buffer(self, index: int) -> bytes:
        if index in self._buffers:
            return self._buffers[index]
        b = self.item("buffers", index, f"buffer {index}")
        length = self.get(b, "byteLength", int, f"buffer {index}")
        uri = b.get("uri")
        if uri is None:
            if index != 0 or self.bin is None:
                raise self.error(f"buffer {index}: no uri and no GLB binary chunk")
            data = self.bin
        elif uri.startswith("data:"):
            try:
                data = base64.b64decode(uri.split(",", 1)[1], validate=False)
            except (IndexError, ValueError):
                raise self.error(f"buffer {index}: bad base64 data URI") from None
        else:
            from urllib.parse import unquote

            target = self.path.parent / unquote(uri)
            try:
                data = target.read_bytes()
            except OSError:
                raise self.error(f"buffer {index}: cannot read '{uri}'") from None
        if len(data) < length:
            raise self.error(f"buffer {index}: has {len(data)} bytes, byteLength says {length}")
        self._buffers[index] = data
        return data

    def view(self, index: int, where: str) -> tuple[bytes, int, int, int | None]:
        v = self.item("bufferViews", index, where)
        data = self.buffer(self.get(v, "buffer", int, f"bufferView {index}"))
        off = self.get(v, "byteOffset", int, f"bufferView {index}", 0)
        length = self.get(v, "byteLength", int, f"bufferView {index}")
        stride = v.get("byteStride")
        if off < 0 or length < 0 or off + length > len(data):
            raise self.error(f"bufferView {index}: bytes {off}..{off + length} lie outside its buffer "
                             f"({len(data)} bytes)")
        return data, off, length, stride

    def accessor(self, index: int, where: str = "") -> np.ndarray:
        """An accessor as a numpy array (count, width), normalised ints as floats."""
        label = f"accessor {index}"
        a = self.item("accessors", index, where or label)
        ctype = self.get(a, "componentType", int, label)
        if ctype not in COMPONENT:
            raise self.error(f"{label}: unknown componentType {ctype}")
        atype = self.get(a, "type", str, label)
        if atype not in WIDTH:
            raise self.error(f"{label}: unknown type '{atype}'")
        count = self.get(a, "count", int, label)
        if count < 0:
            raise self.error(f"{label}: negative count")
        dtype = np.dtype(COMPONENT[ctype]).newbyteorder("<")
        width = WIDTH[atype]
        elem = dtype.itemsize * width
        if "bufferView" in a:
            data, voff, vlen, stride = self.view(a["bufferView"], label)
            off = self.get(a, "byteOffset", int, label, 0)
            stride = stride or elem
            need = off + stride * (count - 1) + elem if count else 0
            if off < 0 or need > vlen:
                raise self.error(f"{label}: reads past the end of bufferView {a['bufferView']} "
                                 f"({need} > {vlen} bytes)")
            if stride == elem:
                out = np.frombuffer(data, dtype=dtype, count=count * width, offset=voff + off)
                out = out.reshape(count, width)
            else:
                rows = np.lib.stride_tricks.as_strided(
                    np.frombuffer(data, dtype=np.uint8, count=need, offset=voff + off),
                    shape=(count, elem), strides=(stride, 1))
                out = rows.copy().view(dtype).reshape(count, width)
        else:
            out = np.zeros((count, width), dtype=dtype)
        if "sparse" in a:
            out = self._sparse(out.copy(), a["sparse"], dtype, width, label)
        if a.get("normalized") and dtype.kind in "iu":
            info = np.iinfo(dtype)
            out = np.maximum(out.astype(np.float64) / info.max, -1.0)
        return out

    def _sparse(self, out, sparse, dtype, width, label):
        n = self.get(sparse, "count", int, f"{label}.sparse")
        idx_info = self.get(sparse, "indices", dict, f"{label}.sparse")
        val_info = self.get(sparse, "values", dict, f"{label}.sparse")
        ict = COMPONENT.get(idx_info.get("componentType"))
        if ict is None:
            raise self.error(f"{label}.sparse: bad indices componentType")
        data, voff, vlen, _ = self.view(idx_info.get("bufferView"), f"{label}.sparse")
        ioff = idx_info.get("byteOffset", 0)
        if ioff + n * np.dtype(ict).itemsize > vlen:
            raise self.error(f"{label}.sparse: indices read past their bufferView")
        indices = np.frombuffer(data, dtype=np.dtype(ict).newbyteorder("<"), count=n, offset=voff + ioff)
        data, voff, vlen, _ = self.view(val_info.get("bufferView"), f"{label}.sparse")
        voff2 = val_info.get("byteOffset", 0)
        if voff2 + n * width * dtype.itemsize > vlen:
            raise self.error(f"{label}.sparse: values read past their bufferView")
        values = np.frombuffer(data, dtype=dtype, count=n * width, offset=voff + voff2).reshape(n, width)
        if n and indices.max() >= len(out):
            raise self.error(f"{label}.sparse: index beyond the accessor's count")
        out[indices.astype(np.int64)] = values
        return out

    def floats(self, index: int, width: int, where: str) -> np.ndarray:
        a = self.accessor(index, where)
        if a.shape[1] != width:
            raise self.error(f"{where}: expected {width} components per element, got {a.shape[1]}")
        a = a.astype(np.float64)
        if not np.all(np.isfinite(a)):
            raise self.error(f"{where}: accessor {index} holds NaN or infinite values")
        return a


MALFORMED = (TypeError, ValueError, KeyError, IndexError, AttributeError, OverflowError, struct.error)


def load_gltf(path: str | Path) -> Model:
    """Read a glTF 2.0 file (the default scene's node trees) into a Model."""
    r = _Reader(Path(path))
    doc = r.doc
    stage = "nodes"
    try:  # the checks below name most problems; a value of the wrong JSON type lands here
        nodes = doc.get("nodes", [])
        if not isinstance(nodes, list):
            raise r.error("'nodes' should be a list")
        skeleton, order = _skeleton(r, nodes)
        stage = "skins"
        skins = [_skin(r, i, s, order) for i, s in enumerate(_list(r, doc, "skins"))]
        stage = "meshes"
        prims = _primitives(r, nodes, order, skins)
        stage = "animations"
        clips = [_clip(r, i, a, order) for i, a in enumerate(_list(r, doc, "animations"))]
    except MALFORMED as exc:
        raise r.error(f"malformed {stage}: {type(exc).__name__}: {exc}") from None
    return Model(str(path), skeleton, skins, prims, clips)


def _list(r: _Reader, doc: dict, key: str) -> list:
    value = doc.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise r.error(f"'{key}' should be a list of objects")
    return value


def _trs(r: _Reader, n: dict, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def _skeleton(r: _Reader, nodes: list) -> tuple[Skeleton, dict[int, int]]:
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
    trs = [_trs(r, nodes[i], i) for i in order]
    sk = Skeleton(
        names=names, keys=keys,
        parents=np.array([where[parent[i]] if parent[i] >= 0 else -1 for i in order], dtype=np.int64),
        rest_t=np.array([t for t, _, _ in trs]).reshape(-1, 3),
        rest_r=np.array([q for _, q, _ in trs]).reshape(-1, 4),
        rest_s=np.array([s for _, _, s in trs]).reshape(-1, 3),
        file_index=np.array(order, dtype=np.int64),
    )
    return sk, where


def _skin(r: _Reader, i: int, s: dict, order: dict[int, int]) -> Skin:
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


def _material(r: _Reader, index: int | None) -> tuple[tuple, np.ndarray | None]:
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


def _texture(r: _Reader, index: int) -> np.ndarray | None:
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


def _primitives(r: _Reader, nodes: list, order: dict[int, int], skins: list[Skin]) -> list[Primitive]:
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
                   else _flat_normals(pos, idx))
            uvs = r.floats(attrs["TEXCOORD_0"], 2, f"{where} TEXCOORD_0") if "TEXCOORD_0" in attrs else None
            joints = weights = None
            if skin_i is not None and "JOINTS_0" in attrs and "WEIGHTS_0" in attrs:
                joints, weights = _influences(r, attrs, where, len(pos), len(skins[skin_i].joints))
            color, tex = _material(r, p.get("material"))
            name = str(mesh.get("name") or f"mesh_{n['mesh']}")
            out.append(Primitive(name=name, node=order[file_i], positions=pos, normals=nrm,
                                 indices=idx, uvs=uvs, joints=joints,
                                 weights=weights,
                                 skin=skin_i if joints is not None else None, color=color,
                                 texture=tex))
    return out


def _influences(r: _Reader, attrs: dict, where: str, n_vertices: int,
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


def _flat_normals(pos: np.ndarray, idx: np.ndarray) -> np.ndarray:
    n = np.zeros_like(pos)
    tri = idx.reshape(-1, 3)
    fn = np.cross(pos[tri[:, 1]] - pos[tri[:, 0]], pos[tri[:, 2]] - pos[tri[:, 0]])
    for k in range(3):
        np.add.at(n, tri[:, k], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.where(length > 0, length, 1)


def _clip(r: _Reader, i: int, a: dict, order: dict[int, int]) -> Clip:
    where = f"animation {i}"
    samplers = r.get(a, "samplers", list, where)
    channels = []
    for ci, ch in enumerate(r.get(a, "channels", list, where)):
        cw = f"{where} channel {ci}"
        target = r.get(ch, "target", dict, cw)
        path = target.get("path")
        if path == "weights":
            continue  # morph targets are not animated here
        if path not in PATH_DIM:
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
        dim = PATH_DIM[path]
        values = r.floats(r.get(s, "output", int, f"{where} sampler {si}"), dim, f"{cw} output")
        if len(times) == 0:
            raise r.error(f"{cw}: no keyframes")
        if np.any(np.diff(times) <= 0):
            raise r.error(f"{cw}: key times are not strictly increasing")
        per = 3 if interp == "CUBICSPLINE" else 1
        if len(values) != per * len(times):
            raise r.error(f"{cw}: {len(values)} output values for {len(times)} keys")
        if per == 3:
            values = values.reshape(len(times), 3, dim)
        channels.append(Channel(order[node], path, interp, times, values))
    name = str(a.get("name") or f"animation_{i}")
    extras = a.get("extras") if isinstance(a.get("extras"), dict) else {}
    return Clip(name, channels, extras)

