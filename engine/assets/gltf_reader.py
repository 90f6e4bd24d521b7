"""glTF 2.0 document reader: the JSON (from .gltf or a .glb's chunks), buffers (GLB
chunk, base64 data URI or file), buffer views and accessors (strided, sparse, normalised),
every index, offset and length checked so a broken file gives one EngineError naming it."""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path
from typing import Any

import numpy as np

from engine.errors import EngineError

COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32,
             5126: np.float32}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


class GltfReader:
    """A glTF document and its buffers: checked access to items, views and accessors."""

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
        with np.errstate(invalid="ignore"):   # a value the cast cannot hold is reported just below
            a = a.astype(np.float64)
        if not np.all(np.isfinite(a)):
            raise self.error(f"{where}: accessor {index} holds NaN or infinite values")
        return a
