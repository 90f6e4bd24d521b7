"""DirectX .x reader for the text format (`xof 0303txt`), the seed's export format:
Frame / FrameTransformMatrix hierarchy, Mesh with MeshNormals, MeshTextureCoords,
MeshMaterialList and SkinWeights, and AnimationSet / Animation / AnimationKey with matrix
keys (types 3 and 4) and rotation / scale / position keys (0 / 1 / 2).

Conversion to the engine's right-handed frame mirrors Z: points (x, y, -z), matrices
S M S with S = diag(1, 1, -1), triangle winding reversed. Files store matrices for row
vectors (translation in the last row), which read column-major as they are. Rotation keys
are quaternions written (w, x, y, z), and they are stored conjugated: the files' own data say
so. Where a clip starts at the bind pose, D3DXMatrixRotationQuaternion of the first key is the
transpose of the frame's FrameTransformMatrix rotation (to 1e-6, on every frame of the sample
files), so a key (w, x, y, z) is the rotation (-x, -y, -z, w) for column vectors in the file's
left-handed frame, and mirrored into ours (x, y, -z, w). Put another way: read for column
vectors, the usual matrix of the key's (x, y, z, w) is the file's row-vector matrix, laid out
as matrix keys and FrameTransformMatrix are. Scale keys are used as written; position keys
mirror Z.
Time is in ticks of `AnimTicksPerSecond` (4800 when absent, the DirectX default).
Vertices with more than 4 influences keep their 4 largest; vertices a skinned mesh leaves
unweighted, and weights naming a frame that does not exist, follow the mesh's own frame
(with a warning). A Material's TextureFilename is looked for beside the .x file, first as
written, then by its last path component (exporters often write absolute Windows paths);
one that cannot be found or decoded is a warning, and the material is drawn untextured.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from engine.assets.directx_parse import Parser, XObject
from engine.assets.model import Channel, Clip, Model, Primitive, Skeleton, Skin
from engine.core.system import log
from engine.errors import EngineError
from engine.math import quat

MIRROR = np.diag([1.0, 1.0, -1.0, 1.0])
DEFAULT_TICKS = 4800.0


class _Data:
    """Sequential reader over an object's numbers, with errors that name the object."""

    def __init__(self, obj: XObject, file: str):
        self.obj, self.file, self.k = obj, file, 0

    def where(self) -> str:
        """The object's kind and name (`SkinWeights`, `Mesh Body`), for its errors."""
        return f"{self.obj.kind} {self.obj.name}".strip()

    def take(self, n: int) -> list:
        if self.k + n > len(self.obj.data):
            raise EngineError(f"{self.where()}: too few values (truncated?)", self.file, self.obj.line)
        out = self.obj.data[self.k: self.k + n]
        self.k += n
        return out

    def count(self) -> int:
        v = self.take(1)[0]
        if not isinstance(v, float) or v < 0 or v != int(v):
            raise EngineError(f"{self.obj.kind}: expected a count, got {v!r}", self.file, self.obj.line)
        return int(v)

    def floats(self, n: int) -> np.ndarray:
        vals = self.take(n)
        if not all(isinstance(v, float) for v in vals):
            raise EngineError(f"{self.obj.kind}: expected numbers", self.file, self.obj.line)
        arr = np.array(vals, dtype=np.float64)
        if not np.all(np.isfinite(arr)):
            raise EngineError(f"{self.where()}: NaN or infinite values", self.file, self.obj.line)
        return arr

    def indices(self, n: int) -> np.ndarray:
        """n indices: whole numbers from 0 up (as int64; see `whole`)."""
        return self.whole(self.floats(n))

    def whole(self, arr: np.ndarray) -> np.ndarray:
        """Numbers read as indices, as int64: a fraction, a negative or one past 2^53 is an
        error here, before any cast."""
        if len(arr) and not np.all((arr >= 0) & (arr < 2.0 ** 53) & (arr == np.floor(arr))):
            raise EngineError(f"{self.where()}: an index is not a whole number from 0 up", self.file, self.obj.line)
        return arr.astype(np.int64)

    def string(self) -> str:
        v = self.take(1)[0]
        if not isinstance(v, str):
            raise EngineError(f"{self.obj.kind}: expected a string", self.file, self.obj.line)
        return v


def _matrix(values: np.ndarray) -> np.ndarray:
    """A right-handed, column-vector 4x4 from 16 file numbers (row-vector, left-handed)."""
    return MIRROR @ values.reshape(4, 4).T @ MIRROR


def _decompose(m: np.ndarray, file: str, line: int):
    t = m[:3, 3].copy()
    with np.errstate(over="ignore"):   # entries near 1e308: the scale is reported below, not warned about
        s = np.linalg.norm(m[:3, :3], axis=0)
    if not np.isfinite(s).all():
        raise EngineError("a transform matrix is too large (its scale overflows)", file, line)
    if np.any(s < 1e-12):
        raise EngineError("a transform matrix has a zero scale", file, line)
    if np.linalg.det(m[:3, :3]) < 0:
        s[0] = -s[0]
    return t, quat.from_matrix(m[:3, :3] / s), s


def load_x(path: str | Path) -> Model:
    """Read a text .x file into a Model."""
    file = str(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise EngineError("model not found", file) from None
    except OSError as exc:
        raise EngineError(f"cannot read model: {exc.strerror}", file) from None
    header = raw[:16]
    if not header.startswith(b"xof "):
        raise EngineError("not a DirectX .x file (no 'xof' header)", file, 1)
    if header[8:12] != b"txt ":
        fmt = header[8:12].decode("latin-1").strip()
        raise EngineError(f"only the text .x format is supported (this file is {fmt!r})", file, 1)
    text = raw[16:].decode("latin-1")
    objects = Parser(text, file).objects()
    try:  # the checks name most problems; values of the wrong kind land here
        return _Builder(file, objects).model()
    except (TypeError, ValueError, IndexError, KeyError, OverflowError, np.linalg.LinAlgError) as exc:
        raise EngineError(f"malformed .x data: {type(exc).__name__}: {exc}", file) from None


class _Builder:
    def __init__(self, file: str, objects: list[XObject]):
        self.file = file
        self.objects = objects
        self.names: list[str] = []
        self.parents: list[int] = []
        self.local: list[np.ndarray] = []
        self.meshes: list[tuple[XObject, int]] = []
        self.ticks = DEFAULT_TICKS
        self.textures: dict[str, np.ndarray | None] = {}
        for obj in objects:
            if obj.kind == "AnimTicksPerSecond":
                self.ticks = float(_Data(obj, file).floats(1)[0])
                if self.ticks <= 0:
                    raise EngineError("AnimTicksPerSecond must be above 0", file, obj.line)
        roots = [o for o in objects if o.kind == "Frame"]
        loose = [o for o in objects if o.kind == "Mesh"]
        queue = [(o, -1) for o in roots]
        while queue:  # breadth first: parents before children
            obj, parent = queue.pop(0)
            index = self._add_node(obj.name or f"frame_{len(self.names)}", parent, obj)
            for c in obj.children:
                if c.kind == "Frame":
                    queue.append((c, index))
                elif c.kind == "Mesh":
                    self.meshes.append((c, index))
        if loose:
            index = self._add_node("meshes", -1, None)
            self.meshes += [(m, index) for m in loose]
        if not self.names:
            raise EngineError("no Frame or Mesh in the file", file)

    def _add_node(self, name: str, parent: int, obj: XObject | None) -> int:
        m = np.eye(4)
        if obj is not None:
            for ftm in obj.find("FrameTransformMatrix"):
                m = _matrix(_Data(ftm, self.file).floats(16))
        self.names.append(name)
        self.parents.append(parent)
        self.local.append(m)
        return len(self.names) - 1

    def model(self) -> Model:
        n = len(self.names)
        trs = [_decompose(m, self.file, 0) for m in self.local]
        counts: dict[str, int] = {}
        for nm in self.names:
            counts[nm] = counts.get(nm, 0) + 1
        keys = [nm if counts[nm] == 1 else f"node_{i}" for i, nm in enumerate(self.names)]
        sk = Skeleton(names=list(self.names), keys=keys, parents=np.array(self.parents, dtype=np.int64),
                      rest_t=np.array([t for t, _, _ in trs]), rest_r=np.array([q for _, q, _ in trs]),
                      rest_s=np.array([s for _, _, s in trs]), file_index=np.arange(n))
        world = []
        for i in range(n):
            p = self.parents[i]
            world.append(self.local[i] if p < 0 else world[p] @ self.local[i])
        skins, prims = [], []
        for mesh, node in self.meshes:
            prims += self._mesh(mesh, node, world, skins)
        clips = [self._clip(o) for o in self.objects if o.kind == "AnimationSet"]
        return Model(self.file, sk, skins, prims, clips)

    def _mesh(self, mesh: XObject, node: int, world: list, skins: list) -> list[Primitive]:
        d = _Data(mesh, self.file)
        nv = d.count()
        pos = d.floats(nv * 3).reshape(nv, 3) * [1, 1, -1]
        faces = self._faces(d, nv, mesh)
        normals = None
        for mn in mesh.find("MeshNormals"):
            dn = _Data(mn, self.file)
            nn = dn.count()
            nrm = dn.floats(nn * 3).reshape(nn, 3) * [1, 1, -1]
            nfaces = self._faces(dn, nn, mn)
            if len(nfaces) != len(faces) or any(len(a) != len(b) for a, b in zip(nfaces, faces, strict=True)):
                raise EngineError("MeshNormals faces do not match the mesh's faces", self.file, mn.line)
            normals = (nrm, nfaces)
        uvs = None
        for mt in mesh.find("MeshTextureCoords"):
            dt = _Data(mt, self.file)
            nt = dt.count()
            if nt != nv:
                raise EngineError(f"MeshTextureCoords has {nt} coordinates for {nv} vertices", self.file, mt.line)
            uvs = dt.floats(nt * 2).reshape(nt, 2)
        face_mat = np.zeros(len(faces), dtype=np.int64)
        colors = [(0.8, 0.8, 0.8, 1.0)]
        textures: list[np.ndarray | None] = []
        for ml in mesh.find("MeshMaterialList"):
            dm = _Data(ml, self.file)
            nmat = dm.count()
            nfi = dm.count()
            idx = dm.indices(nfi)
            if nfi and idx.max() >= max(nmat, 1):
                raise EngineError("MeshMaterialList: a face names a material that does not exist",
                                  self.file, ml.line)
            if nfi == 1:
                idx = np.repeat(idx, len(faces))
            elif nfi != len(faces):
                raise EngineError(f"MeshMaterialList has {nfi} face indices for {len(faces)} faces",
                                  self.file, ml.line)
            face_mat = idx
            materials = [self._material(c) for c in ml.children if c.kind in ("Material", "ref")]
            colors = [c for c, _ in materials]
            textures = [t for _, t in materials]
            while len(colors) < max(nmat, 1):
                colors.append((0.8, 0.8, 0.8, 1.0))
        joints, weights, skin_index = self._skin(mesh, node, nv, world, skins)
        # one vertex per (position, normal) corner pair; triangles by fan
        corners_p, corners_n, tri_mat = [], [], []
        for fi, f in enumerate(faces):
            nf = normals[1][fi] if normals is not None else f
            for k in range(1, len(f) - 1):
                for a in (0, k + 1, k):  # reversed winding: the mirror flips handedness
                    corners_p.append(f[a])
                    corners_n.append(nf[a])
                tri_mat.append(face_mat[fi])
        cp = np.array(corners_p, dtype=np.int64)
        cn = np.array(corners_n, dtype=np.int64)
        pairs = np.stack([cp, cn], axis=1)
        uniq, inverse = np.unique(pairs, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        vp = pos[uniq[:, 0]]
        if normals is not None:
            vn = normals[0][uniq[:, 1]]
        else:
            from engine.assets.gltf_mesh import flat_normals

            vn = flat_normals(pos, cp.astype(np.uint32))[uniq[:, 0]]
        tri_mat = np.array(tri_mat, dtype=np.int64)
        prims = []
        for mi in np.unique(tri_mat) if len(tri_mat) else []:
            sel = np.repeat(tri_mat == mi, 3)
            prims.append(Primitive(
                name=(mesh.name or "mesh") + (f"_{mi}" if len(np.unique(tri_mat)) > 1 else ""),
                node=node, positions=vp, normals=vn, indices=inverse[sel].astype(np.uint32),
                uvs=None if uvs is None else uvs[uniq[:, 0]],
                joints=None if joints is None else joints[uniq[:, 0]],
                weights=None if weights is None else weights[uniq[:, 0]],
                skin=skin_index, color=colors[mi] if mi < len(colors) else colors[-1],
                texture=textures[mi] if mi < len(textures) else None))
        return prims

    def _faces(self, d: _Data, nv: int, obj: XObject) -> list[list[int]]:
        nf = d.count()
        sizes, values = [], []
        for _ in range(nf):   # the numbers face by face; checked and cast once, all together
            k = d.count()
            if k < 3:
                raise EngineError(f"{obj.kind}: a face with {k} vertices", self.file, obj.line)
            sizes.append(k)
            values.append(d.floats(k))
        flat = d.whole(np.concatenate(values)) if values else np.zeros(0, dtype=np.int64)
        if len(flat) and flat.max() >= nv:
            raise EngineError(f"{obj.kind}: a face index is beyond the {nv} vertices", self.file, obj.line)
        flat = flat.tolist()
        starts = np.cumsum([0] + sizes).tolist()
        return [flat[a:b] for a, b in zip(starts[:-1], starts[1:], strict=True)]

    def _material(self, m: XObject) -> tuple[tuple, np.ndarray | None]:
        """A material's face colour and texture; a reference { Name } finds the named one."""
        if m.kind != "Material":
            m = next((o for o in self.objects if o.kind == "Material" and o.name == m.name), None)
            if m is None:
                return (0.8, 0.8, 0.8, 1.0), None
        color = tuple(float(x) for x in m.data[:4]) if len(m.data) >= 4 else (0.8, 0.8, 0.8, 1.0)
        names = [_Data(t, self.file).string() for t in m.find("TextureFilename")]
        return color, self._texture(names[0], m.line) if names else None

    def _texture(self, name: str, line: int) -> np.ndarray | None:
        """The image a TextureFilename names (once per file), or None with a warning."""
        from engine.assets.image import decode_image

        if name in self.textures:
            return self.textures[name]
        here = Path(self.file).parent
        image = None
        for candidate in (here / name, here / name.replace("\\", "/").split("/")[-1]):
            if candidate.is_file():
                try:
                    image = decode_image(candidate.read_bytes(), str(candidate))
                except EngineError as exc:
                    log.warning("%s:%d: texture %r: %s; drawn untextured", self.file, line, name, exc.message)
                break
        else:
            log.warning("%s:%d: texture %r not found beside the model; drawn untextured", self.file, line, name)
        self.textures[name] = image
        return image

    def _skin(self, mesh: XObject, node: int, nv: int, world: list, skins: list):
        sw = mesh.find("SkinWeights")
        if not sw:
            return None, None, None
        influences: list[list[tuple[float, int]]] = [[] for _ in range(nv)]
        joint_nodes: list[int] = []
        ibms: list[np.ndarray] = []
        missing = []

        def joint_for(node_index: int, ibm: np.ndarray) -> int:
            joint_nodes.append(node_index)
            ibms.append(ibm)
            return len(joint_nodes) - 1

        self_joint = None
        for s in sw:
            d = _Data(s, self.file)
            bone = d.string()
            n = d.count()
            idx = d.indices(n)
            w = d.floats(n)
            offset = _matrix(d.floats(16))
            if n and idx.max() >= nv:
                raise EngineError(f"SkinWeights {bone}: a vertex index is beyond the {nv} vertices",
                                  self.file, s.line)
            if bone in self.names:
                j = joint_for(self.names.index(bone), offset)
            else:
                missing.append(bone)
                if self_joint is None:
                    self_joint = joint_for(node, np.linalg.inv(world[node]))
                j = self_joint
            for v, wt in zip(idx, w, strict=True):
                if wt > 0:
                    influences[v].append((float(wt), j))
        if missing:
            log.warning("%s: SkinWeights name frames that do not exist (%s); those vertices follow the "
                        "mesh's frame", self.file, ", ".join(missing))
        joints = np.zeros((nv, 4), dtype=np.uint16)
        weights = np.zeros((nv, 4), dtype=np.float32)
        unweighted = 0
        for v, infl in enumerate(influences):
            if not infl:
                unweighted += 1
                if self_joint is None:
                    self_joint = joint_for(node, np.linalg.inv(world[node]))
                infl = [(1.0, self_joint)]
            best = sorted(infl, reverse=True)[:4]
            total = sum(w for w, _ in best)
            for k, (w, j) in enumerate(best):
                joints[v, k] = j
                weights[v, k] = w / total
        if unweighted:
            log.warning("%s: mesh %s has %d vertices with no skin weights; they follow the mesh's frame",
                        self.file, mesh.name, unweighted)
        skins.append(Skin(mesh.name or f"skin_{len(skins)}", np.array(joint_nodes), np.array(ibms)))
        return joints, weights, len(skins) - 1

    def _clip(self, aset: XObject) -> Clip:
        channels = []
        for anim in aset.find("Animation"):
            refs = [c.name for c in anim.children if c.kind == "ref"]
            target = refs[0] if refs else None
            if target is None or target not in self.names:
                log.warning("%s: animation %s targets unknown frame %r; skipped", self.file, anim.name, target)
                continue
            node = self.names.index(target)
            for key in anim.find("AnimationKey"):
                channels += self._keys(key, node)
        return Clip(aset.name or "clip", channels, {"ticks_per_second": self.ticks})

    def _keys(self, key: XObject, node: int) -> list[Channel]:
        d = _Data(key, self.file)
        ktype = d.count()
        n = d.count()
        times, values = [], []
        width = {0: 4, 1: 3, 2: 3, 3: 16, 4: 16}.get(ktype)
        if width is None:
            raise EngineError(f"AnimationKey: unknown key type {ktype}", self.file, key.line)
        for _ in range(n):
            t = d.floats(1)[0]
            count = d.count()
            if count != width:
                raise EngineError(f"AnimationKey type {ktype}: {count} values per key, expected {width}",
                                  self.file, key.line)
            times.append(t)
            values.append(d.floats(width))
        if not times:
            return []
        with np.errstate(over="ignore"):   # a tick count too large for its tick rate: the error below
            times_a = np.array(times) / self.ticks
        bad = np.flatnonzero(~np.isfinite(times_a))
        if len(bad):
            raise EngineError(f"AnimationKey: key time {times[bad[0]]:g} ticks at {self.ticks:g} ticks a second "
                              f"is no finite number of seconds", self.file, key.line)
        vals = np.array(values)
        keep = np.concatenate([[True], np.diff(times_a) > 0])
        if not np.all(np.diff(times_a) >= 0):
            raise EngineError("AnimationKey: key times go backwards", self.file, key.line)
        times_a, vals = times_a[keep], vals[keep]
        if ktype == 0:
            w, x, y, z = vals.T  # conjugated, then mirrored: see the module docstring
            q = quat.normalize(np.stack([x, y, -z, w], axis=1))
            return [Channel(node, "rotation", "LINEAR", times_a, q)]
        if ktype == 1:
            return [Channel(node, "scale", "LINEAR", times_a, vals)]
        if ktype == 2:
            return [Channel(node, "translation", "LINEAR", times_a, vals * [1, 1, -1])]
        parts = [_decompose(_matrix(v), self.file, key.line) for v in vals]
        q = np.array([p[1] for p in parts])
        for i in range(1, len(q)):
            if np.dot(q[i], q[i - 1]) < 0:
                q[i] = -q[i]
        return [Channel(node, "translation", "LINEAR", times_a, np.array([p[0] for p in parts])),
                Channel(node, "rotation", "LINEAR", times_a, q),
                Channel(node, "scale", "LINEAR", times_a, np.array([p[2] for p in parts]))]
