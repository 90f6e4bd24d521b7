"""A synthetic motion capture: two cycles of a walk on a CMU-style skeleton (the
MotionBuilder-friendly joint names, a T-pose rest, units of 0.056444 m, channels Z Y X),
written as BVH, so the retargeting tests, games/mocap.yaml and the docs have a capture the
project may ship. Deterministic: `python -m content.mocap_walk assets/mocap/synthetic_walk.bvh`.

Built from foot paths like the guy's walk: each ankle is planted for STANCE of the cycle
and swings one stride in an arc otherwise; the hips move forwards at stride/cycle with a
small bob; two-bone IK in the leg's plane gives hip and knee flexion, the feet
stay flat while planted; the arms hang from the T-pose and swing against the legs.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from engine.math import quat

UNIT = 0.056444          # metres per file unit (as the CMU conversions)
FPS = 60
CYCLE = 1.0              # seconds per cycle (two steps)
CYCLES = 2
STRIDE = 0.8             # metres per cycle
STANCE = 0.6
LIFT = 0.10              # swing height of the ankle, m
DROP = 0.04              # the hips ride this much below standing height
THIGH, SHIN, ANKLE_H = 0.43, 0.43, 0.08
HIP_DROP, HIP_WIDTH = 0.06, 0.09
REST_HEIGHT = HIP_DROP + THIGH + SHIN + ANKLE_H   # hips above the floor, standing

# name, parent, offset in metres (the root has 6 channels, the others Z Y X rotations)
SKELETON = [
    ("Hips", None, (0, 0, 0)),
    ("LHipJoint", "Hips", (0, 0, 0)), ("LeftUpLeg", "LHipJoint", (HIP_WIDTH, -HIP_DROP, 0)),
    ("LeftLeg", "LeftUpLeg", (0, -THIGH, 0)), ("LeftFoot", "LeftLeg", (0, -SHIN, 0)),
    ("LeftToeBase", "LeftFoot", (0, -0.07, 0.12)),
    ("RHipJoint", "Hips", (0, 0, 0)), ("RightUpLeg", "RHipJoint", (-HIP_WIDTH, -HIP_DROP, 0)),
    ("RightLeg", "RightUpLeg", (0, -THIGH, 0)), ("RightFoot", "RightLeg", (0, -SHIN, 0)),
    ("RightToeBase", "RightFoot", (0, -0.07, 0.12)),
    ("LowerBack", "Hips", (0, 0, 0)), ("Spine", "LowerBack", (0, 0.14, 0)), ("Spine1", "Spine", (0, 0.14, 0)),
    ("Neck", "Spine1", (0, 0, 0)), ("Neck1", "Neck", (0, 0.09, 0)), ("Head", "Neck1", (0, 0.10, 0)),
    ("LeftShoulder", "Spine1", (0, 0, 0)), ("LeftArm", "LeftShoulder", (0.17, 0.07, 0)),
    ("LeftForeArm", "LeftArm", (0.28, 0, 0)), ("LeftHand", "LeftForeArm", (0.25, 0, 0)),
    ("RightShoulder", "Spine1", (0, 0, 0)), ("RightArm", "RightShoulder", (-0.17, 0.07, 0)),
    ("RightForeArm", "RightArm", (-0.28, 0, 0)), ("RightHand", "RightForeArm", (-0.25, 0, 0)),
]
END_SITES = {"LeftToeBase": (0, 0, 0.06), "RightToeBase": (0, 0, 0.06), "Head": (0, 0.15, 0),
             "LeftHand": (0.10, 0, 0), "RightHand": (-0.10, 0, 0)}
NAMES = [j[0] for j in SKELETON]


def _rx(a):
    return quat.from_axis_angle([1.0, 0.0, 0.0], a)


def _rz(a):
    return quat.from_axis_angle([0.0, 0.0, 1.0], a)


def _ry(a):
    return quat.from_axis_angle([0.0, 1.0, 0.0], a)


def ankle_path(phase: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forward position (m, in strides from the cycle's start) and height of an ankle at
    cycle phases in [0, 1): planted on [0, STANCE), then one stride forward in an arc."""
    cycles = np.floor(phase)
    p = phase - cycles
    swing = np.clip((p - STANCE) / (1 - STANCE), 0.0, 1.0)
    z = (cycles + 0.5 * (1 - np.cos(np.pi * swing))) * STRIDE
    y = ANKLE_H + LIFT * np.sin(np.pi * swing) ** 2 * (p >= STANCE)
    return z, y


def leg(hip: np.ndarray, ankle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hip and knee flexion (radians, forward positive) putting the ankle at `ankle` in the
    leg's sagittal plane: (F,) each."""
    d = ankle - hip
    dist = np.minimum(np.hypot(d[:, 1], d[:, 2]), THIGH + SHIN - 1e-6)
    reach = np.arctan2(d[:, 2], -d[:, 1])
    alpha = np.arccos((THIGH ** 2 + dist ** 2 - SHIN ** 2) / (2 * THIGH * dist))
    knee = np.pi - np.arccos((THIGH ** 2 + SHIN ** 2 - dist ** 2) / (2 * THIGH * SHIN))
    return reach + alpha, knee


def motion() -> tuple[np.ndarray, dict[str, np.ndarray], np.ndarray]:
    """Frame times, local rotations per joint (F, 4) and the hips' position (F, 3), m."""
    t = np.arange(CYCLES * CYCLE * FPS + 1) / FPS
    ph = t / CYCLE
    speed = STRIDE / CYCLE
    hips = np.stack([np.zeros_like(t), REST_HEIGHT - DROP + 0.015 * np.cos(4 * np.pi * (ph - 0.3)),
                     speed * t - STANCE * STRIDE / 2], axis=-1)
    rot = {n: np.tile(quat.IDENTITY, (len(t), 1)) for n in NAMES}
    for side, sign, offset in (("Left", 1.0, 0.0), ("Right", -1.0, 0.5)):
        z, y = ankle_path(ph + offset)
        z = z - offset * STRIDE
        hip = hips + [sign * HIP_WIDTH, -HIP_DROP, 0.0]
        ankle = np.stack([hip[:, 0], y, z], axis=-1)
        flex, knee = leg(hip, ankle)
        p = (ph + offset) % 1.0
        toe = 0.25 * np.sin(np.pi * np.clip((p - STANCE) / (1 - STANCE), 0, 1)) ** 2  # toes down in swing
        rot[f"{side}UpLeg"] = _rx(-flex)
        rot[f"{side}Leg"] = _rx(knee)
        rot[f"{side}Foot"] = _rx(flex - knee + toe)
        swing = 0.30 * np.sin(2 * np.pi * (ph + offset + 0.3))
        rot[f"{side}Arm"] = quat.mul(_rz(-sign * math.radians(78)), _ry(sign * swing))
        rot[f"{side}ForeArm"] = _ry(-sign * (0.35 + 0.2 * np.sin(2 * np.pi * (ph + offset + 0.3))))
    rot["LowerBack"] = _ry(0.08 * np.sin(2 * np.pi * ph))
    rot["Spine"] = _ry(-0.10 * np.sin(2 * np.pi * ph))
    rot["Spine1"] = _rx(0.04 + 0.02 * np.cos(4 * np.pi * ph))
    return t, rot, hips


def euler_zyx(q: np.ndarray) -> np.ndarray:
    """Degrees (z, y, x) with R = Rz Ry Rx, the order the file's channels give."""
    m = quat.to_matrix(q)
    y = np.arcsin(np.clip(-m[:, 2, 0], -1.0, 1.0))
    z = np.arctan2(m[:, 1, 0], m[:, 0, 0])
    x = np.arctan2(m[:, 2, 1], m[:, 2, 2])
    return np.degrees(np.stack([z, y, x], axis=-1))


def write_bvh() -> str:
    """The whole file as text."""
    lines = ["HIERARCHY"]
    children = {n: [c for c, p, _ in SKELETON if p == n] for n in NAMES}
    offsets = {n: o for n, _, o in SKELETON}

    def fmt(v) -> str:
        return " ".join(f"{x / UNIT:.5f}" for x in v)

    def joint(name: str, depth: int) -> None:
        pad = "\t" * depth
        lines.append(f"{pad}{'ROOT' if depth == 0 else 'JOINT'} {name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}\tOFFSET {fmt(offsets[name])}")
        chans = "6 Xposition Yposition Zposition Zrotation Yrotation Xrotation" if depth == 0 else \
            "3 Zrotation Yrotation Xrotation"
        lines.append(f"{pad}\tCHANNELS {chans}")
        for c in children[name]:
            joint(c, depth + 1)
        if name in END_SITES:
            lines.extend([f"{pad}\tEnd Site", f"{pad}\t{{", f"{pad}\t\tOFFSET {fmt(END_SITES[name])}", f"{pad}\t}}"])
        lines.append(f"{pad}}}")

    joint("Hips", 0)
    t, rot, hips = motion()
    cols = [hips / UNIT] + [euler_zyx(rot[n]) for n in NAMES]
    table = np.concatenate(cols, axis=1)
    lines += ["MOTION", f"Frames: {len(t)}", f"Frame Time: {1 / FPS:.7f}"]
    lines += [" ".join(f"{x:.4f}" for x in row) for row in table]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "assets/mocap/synthetic_walk.bvh"
    with open(out, "w", encoding="ascii", newline="\n") as f:
        f.write(write_bvh())
    print(f"wrote {out}")
