"""Writes tests/data/fuzz/strip.gltf (the buffer embedded as a base64 data URI) and
strip_external.gltf + strip_external.bin (the buffer beside it) from skinned_strip.x, through
the engine's glTF writer: the fuzz tests' glTF JSON seeds (tests/test_fuzz_loaders.py).

    python tests/data/fuzz/make_strip_gltf.py
"""

from __future__ import annotations

import base64
import json
import sys
from pathlib import Path

from engine.assets import load_model
from engine.assets.gltf_write import to_glb

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))  # tests/, for its glb helpers
from fuzz_mutations import glb_parts  # noqa: E402


def main() -> None:
    doc, data = glb_parts(to_glb(load_model(HERE / "skinned_strip.x"), generator="tests/data/fuzz/make_strip_gltf.py"))
    embedded = dict(doc, buffers=[{"byteLength": len(data),
                                   "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}])
    (HERE / "strip.gltf").write_text(json.dumps(embedded, indent=1) + "\n")
    external = dict(doc, buffers=[{"byteLength": len(data), "uri": "strip_external.bin"}])
    (HERE / "strip_external.gltf").write_text(json.dumps(external, indent=1) + "\n")
    (HERE / "strip_external.bin").write_bytes(data)


if __name__ == "__main__":
    main()
