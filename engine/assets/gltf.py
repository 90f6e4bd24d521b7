"""glTF 2.0 reader (.gltf with external or base64 buffers, and .glb) into a `Model`.

Every index, offset and length is checked, so a broken file gives one EngineError that
names the file and the element (`accessor 3: reads past the end of bufferView 2`).
"""

from __future__ import annotations

import struct
from pathlib import Path

from engine.assets.gltf_clips import read_clip
from engine.assets.gltf_mesh import read_primitives
from engine.assets.gltf_nodes import read_skeleton, read_skin
from engine.assets.gltf_reader import GltfReader
from engine.assets.model import Model

MALFORMED = (TypeError, ValueError, KeyError, IndexError, AttributeError, OverflowError, struct.error)


def load_gltf(path: str | Path) -> Model:
    """Read a glTF 2.0 file (the default scene's node trees) into a Model."""
    r = GltfReader(Path(path))
    doc = r.doc
    stage = "nodes"
    try:  # the checks below name most problems; a value of the wrong JSON type lands here
        nodes = doc.get("nodes", [])
        if not isinstance(nodes, list):
            raise r.error("'nodes' should be a list")
        skeleton, order = read_skeleton(r, nodes)
        stage = "skins"
        skins = [read_skin(r, i, s, order) for i, s in enumerate(_list(r, doc, "skins"))]
        stage = "meshes"
        prims = read_primitives(r, nodes, order, skins)
        stage = "animations"
        clips = [read_clip(r, i, a, order) for i, a in enumerate(_list(r, doc, "animations"))]
    except MALFORMED as exc:
        raise r.error(f"malformed {stage}: {type(exc).__name__}: {exc}") from None
    return Model(str(path), skeleton, skins, prims, clips)


def _list(r: GltfReader, doc: dict, key: str) -> list:
    value = doc.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise r.error(f"'{key}' should be a list of objects")
    return value
