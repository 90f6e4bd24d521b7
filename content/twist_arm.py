"""The twisting arm: a striped tube standing on +Y on two joints, `Arm` at the floor and
`Forearm` at half height, whose clip `twist` turns the forearm about the tube's axis from
0 to 180 degrees and back in 4 s. The weights blend smoothly over the middle third, so at
180 degrees linear blend pinches the middle ring to a point (the "candy wrapper") and
dual quaternions keep its radius (games/twist.yaml shows the two side by side).

Deterministic: `python -m content.twist_arm assets/twist_arm.glb` writes the same
bytes every time."""

from __future__ import annotations

import sys

import numpy as np

from engine.assets.model import Channel, Clip, Model, Primitive, Skeleton, Skin
from engine.math import quat

LENGTH = 1.5          # m, from y = 0.05 to y = 1.55
BOTTOM = 0.05
RADIUS = 0.1
ELBOW = 0.8           # the Forearm joint's height
BLEND = (0.55, 1.05)  # forearm weight 0 below, 1 above, smoothstep between
RINGS = 61
SEGMENTS = 48         # around; 12 stripes of 4 segments in two colours
STRIPES = 12
PERIOD = 4.0
COLORS = ((0.85, 0.25, 0.2, 1.0), (0.92, 0.9, 0.82, 1.0))


def forearm_weight(y: np.ndarray) -> np.ndarray:
    """The Forearm joint's weight at height y (the Arm joint's is 1 minus it)."""
    u = np.clip((y - BLEND[0]) / (BLEND[1] - BLEND[0]), 0.0, 1.0)
    return u * u * (3 - 2 * u)


def stripe(first: int, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, normals and triangle indices of `count` segments of the tube's wall
    starting at segment `first`."""
    angles = 2 * np.pi * (first + np.arange(count + 1)) / SEGMENTS
    ys = BOTTOM + LENGTH * np.arange(RINGS) / (RINGS - 1)
    ring = np.stack([np.sin(angles), np.zeros_like(angles), np.cos(angles)], axis=1)
    pos = (ring[None] * RADIUS + ys[:, None, None] * np.array([0.0, 1.0, 0.0])).reshape(-1, 3)
    nrm = np.broadcast_to(ring[None], (RINGS, count + 1, 3)).reshape(-1, 3)
    a = (np.arange(RINGS - 1)[:, None] * (count + 1) + np.arange(count)[None]).reshape(-1)
    b, c, d = a + count + 1, a + count + 2, a + 1
    tris = np.stack([a, d, c, a, c, b], axis=1).reshape(-1)
    return pos, np.ascontiguousarray(nrm), tris.astype(np.uint32)


def primitive(name: str, stripes: range, color) -> Primitive:
    """Every other stripe of the wall as one skinned primitive."""
    parts = [stripe(s * SEGMENTS // STRIPES, SEGMENTS // STRIPES) for s in stripes]
    offsets = np.cumsum([0] + [len(p) for p, _, _ in parts[:-1]])
    pos = np.concatenate([p for p, _, _ in parts])
    nrm = np.concatenate([n for _, n, _ in parts])
    idx = np.concatenate([t + o for (_, _, t), o in zip(parts, offsets, strict=True)]).astype(np.uint32)
    w1 = forearm_weight(pos[:, 1])
    weights = np.stack([1 - w1, w1, np.zeros_like(w1), np.zeros_like(w1)], axis=1).astype(np.float32)
    joints = np.tile(np.array([0, 1, 0, 0], dtype=np.uint16), (len(pos), 1))
    return Primitive(name=name, node=0, positions=pos, normals=nrm, indices=idx, joints=joints,
                     weights=weights, skin=0, color=color)


def twist_clip() -> Clip:
    """`twist`: the forearm turns about +Y by pi (1 - cos(2 pi t / 4)) / 2, 0 -> pi -> 0."""
    t = np.linspace(0.0, PERIOD, 41)
    angle = np.pi * (1 - np.cos(2 * np.pi * t / PERIOD)) / 2
    values = quat.from_axis_angle(np.tile([0.0, 1.0, 0.0], (len(t), 1)), angle)
    return Clip("twist", [Channel(1, "rotation", "LINEAR", t, values)])


def build() -> Model:
    sk = Skeleton(names=["Arm", "Forearm"], keys=["Arm", "Forearm"], parents=np.array([-1, 0]),
                  rest_t=np.array([[0.0, 0.0, 0.0], [0.0, ELBOW, 0.0]]), rest_r=np.tile(quat.IDENTITY, (2, 1)),
                  rest_s=np.ones((2, 3)), file_index=np.arange(2))
    ibm = np.tile(np.eye(4), (2, 1, 1))
    ibm[1, 1, 3] = -ELBOW
    prims = [primitive("stripes_a", range(0, STRIPES, 2), COLORS[0]),
             primitive("stripes_b", range(1, STRIPES, 2), COLORS[1])]
    return Model("twist_arm.glb", sk, [Skin("TwistArm", np.arange(2), ibm)], prims, [twist_clip()])


def main(argv: list[str]) -> int:
    from engine.assets.gltf_write import generate_main

    return generate_main(argv, "assets/twist_arm.glb", build, "content.twist_arm")

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
