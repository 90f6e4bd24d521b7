"""Writes tests/data/morph_sample.gltf, glTF JSON written out by hand (not through the
engine's writer) for the morph-target tests (tests/test_morph.py): one triangle skinned to
`Bone` and one rigid copy at x = 2, each with targets Wide (+x, and a normal delta) and
Tall (+z), default weights [0.25, 0]; clips `linear` (the skinned mesh's weights 0 -> [1,
0.5] while Bone turns 90 degrees about z), `step` and `cubic` (the rigid mesh's weights).

    python tests/data/make_morph_sample.py
"""

from __future__ import annotations

import base64
import json
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().with_name("morph_sample.gltf")


class _Blob:
    def __init__(self) -> None:
        self.data = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def add(self, values, kind: str, ctype: int = 5126) -> int:
        a = np.asarray(values, dtype=np.float32 if ctype == 5126 else np.uint16)
        self.views.append({"buffer": 0, "byteOffset": len(self.data), "byteLength": a.nbytes})
        self.data += a.tobytes()
        width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}[kind]
        acc = {"bufferView": len(self.views) - 1, "componentType": ctype, "count": a.size // width, "type": kind}
        if kind == "VEC3" and ctype == 5126:
            acc["min"] = a.reshape(-1, 3).min(axis=0).tolist()
            acc["max"] = a.reshape(-1, 3).max(axis=0).tolist()
        self.accessors.append(acc)
        return len(self.accessors) - 1


def build() -> dict:
    b = _Blob()
    tri = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    pos, nrm = b.add(tri, "VEC3"), b.add([[0, 0, 1]] * 3, "VEC3")
    wide, wide_n, tall = b.add([[1, 0, 0]] * 3, "VEC3"), b.add([[0, 1, 0]] * 3, "VEC3"), b.add([[0, 0, 1]] * 3, "VEC3")
    joints, weights = b.add([[0, 0, 0, 0]] * 3, "VEC4", 5123), b.add([[1, 0, 0, 0]] * 3, "VEC4")
    targets = [{"POSITION": wide, "NORMAL": wide_n}, {"POSITION": tall}]
    extras = {"targetNames": ["Wide", "Tall"]}
    skinned = {"attributes": {"POSITION": pos, "NORMAL": nrm, "JOINTS_0": joints, "WEIGHTS_0": weights},
               "targets": targets}
    rigid = {"attributes": {"POSITION": pos, "NORMAL": nrm}, "targets": targets}
    ibm = b.add(np.eye(4).reshape(1, 16), "MAT4")
    t01 = b.add([0.0, 1.0], "SCALAR")
    h = np.sqrt(0.5)
    samplers_linear = [{"input": t01, "output": b.add([0, 0, 1, 0.5], "SCALAR"), "interpolation": "LINEAR"},
                       {"input": t01, "output": b.add([[0, 0, 0, 1], [0, 0, h, h]], "VEC4")}]
    step = [{"input": t01, "output": b.add([0, 0, 1, 1], "SCALAR"), "interpolation": "STEP"}]
    # per key: in-tangents, values, out-tangents (M = 2 each)
    cubic = [{"input": t01, "output": b.add([0, 0, 0, 0, 2, 0, 0, 0, 1, 1, 0, 0], "SCALAR"),
              "interpolation": "CUBICSPLINE"}]

    def weights_clip(name, samplers, node, extra=()):
        chans = [{"sampler": 0, "target": {"node": node, "path": "weights"}}, *extra]
        return {"name": name, "samplers": samplers, "channels": chans}

    return {
        "asset": {"version": "2.0", "generator": "tests/data/make_morph_sample.py"},
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "Root", "children": [1, 2, 3]}, {"name": "Bone"},
                  {"name": "SkinnedMesh", "mesh": 0, "skin": 0},
                  {"name": "RigidMesh", "mesh": 1, "translation": [2, 0, 0]}],
        "meshes": [{"name": "skinned", "primitives": [skinned], "weights": [0.25, 0], "extras": extras},
                   {"name": "rigid", "primitives": [rigid], "weights": [0.25, 0], "extras": extras}],
        "skins": [{"joints": [1], "inverseBindMatrices": ibm}],
        "animations": [weights_clip("linear", samplers_linear, 2,
                                    [{"sampler": 1, "target": {"node": 1, "path": "rotation"}}]),
                       weights_clip("step", step, 3), weights_clip("cubic", cubic, 3)],
        "accessors": b.accessors, "bufferViews": b.views,
        "buffers": [{"byteLength": len(b.data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(b.data)).decode()}],
    }


def text() -> str:
    return json.dumps(build(), indent=1) + "\n"


if __name__ == "__main__":
    OUT.write_text(text())
    print(f"wrote {OUT}")
