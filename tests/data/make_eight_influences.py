"""Writes tests/data/eight_influences.glb: 12 root joints 0.1 m apart on +X and 6 vertices
with 1 to 12 influences in three JOINTS_n / WEIGHTS_n sets, the weights as written NOT
summing to 1 (the loader normalises over every set), and a clip `wiggle` that turns and
moves each joint, for the tests of more than 4 influences (tests/test_dqs.py,
tests/test_gpu_skinning.py).

    python tests/data/make_eight_influences.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from engine.assets.model import Channel, Clip, Model, Primitive, Skeleton, Skin
from engine.math import quat

OUT = Path(__file__).resolve().with_name("eight_influences.glb")
N_JOINTS = 12
# per vertex: (joint, weight as written) in file order, 4 to a set; (0, 0) pads a set
INFLUENCES = [
    [(j, j + 1.0) for j in range(8)],                              # 8, lightest first, sum 36
    [(j, 12.0 - j) for j in range(12)],                            # 12, heaviest first, sum 78
    [(11, 0.1), (3, 0.2), (5, 0.3), (7, 0.2), (9, 0.2)],           # 5, the heaviest third
    [(4, 2.0)],                                                    # 1
    [(0, 0.0), (0, 0.0), (0, 0.0), (0, 0.0), (2, 1.0), (6, 3.0)],  # only in JOINTS_1
    [(1, 0.25), (10, 0.75)],                                       # 2
]
POSITIONS = [[0.05, 0.0, 0.0], [0.55, 0.1, 0.0], [0.6, -0.1, 0.05], [0.4, 0.0, 0.1], [0.3, 0.2, 0.0],
             [0.9, 0.0, -0.1]]


def tables() -> tuple[np.ndarray, np.ndarray]:
    """(V, 12) joints and weights exactly as the file stores them."""
    joints = np.zeros((len(INFLUENCES), N_JOINTS), dtype=np.uint16)
    weights = np.zeros((len(INFLUENCES), N_JOINTS), dtype=np.float32)
    for v, infl in enumerate(INFLUENCES):
        for k, (j, w) in enumerate(infl):
            joints[v, k], weights[v, k] = j, w
    return joints, weights


def wiggle() -> Clip:
    """Each joint turns about its own axis and moves a little between t = 0 and 1."""
    axes = np.stack([np.cos(np.arange(N_JOINTS)), np.ones(N_JOINTS), np.sin(np.arange(N_JOINTS))], axis=1)
    channels = []
    for j in range(N_JOINTS):
        r = quat.from_axis_angle(np.tile(axes[j], (2, 1)), np.array([0.0, 0.4 + 0.15 * j]))
        t = np.array([[0.1 * j, 0.0, 0.0], [0.1 * j, 0.02 * j, -0.01 * j]])
        channels += [Channel(j, "rotation", "LINEAR", np.array([0.0, 1.0]), r),
                     Channel(j, "translation", "LINEAR", np.array([0.0, 1.0]), t)]
    return Clip("wiggle", channels)


def build() -> Model:
    rest_t = np.zeros((N_JOINTS, 3))
    rest_t[:, 0] = 0.1 * np.arange(N_JOINTS)
    sk = Skeleton(names=[f"J{j:02d}" for j in range(N_JOINTS)], keys=[f"J{j:02d}" for j in range(N_JOINTS)],
                  parents=-np.ones(N_JOINTS, dtype=np.int64), rest_t=rest_t,
                  rest_r=np.tile(quat.IDENTITY, (N_JOINTS, 1)), rest_s=np.ones((N_JOINTS, 3)),
                  file_index=np.arange(N_JOINTS))
    ibm = np.tile(np.eye(4), (N_JOINTS, 1, 1))
    ibm[:, 0, 3] = -rest_t[:, 0]
    joints, weights = tables()
    pos = np.array(POSITIONS)
    nrm = np.tile([0.0, 0.0, 1.0], (len(pos), 1))
    prim = Primitive(name="eight", node=0, positions=pos, normals=nrm,
                     indices=np.array([0, 1, 2, 3, 4, 5], dtype=np.uint32), joints=joints, weights=weights, skin=0)
    return Model("eight_influences.glb", sk, [Skin("eight", np.arange(N_JOINTS), ibm)], [prim], [wiggle()])


def main() -> None:
    from engine.assets.gltf_write import to_glb

    OUT.write_bytes(to_glb(build(), generator="tests/data/make_eight_influences.py"))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
