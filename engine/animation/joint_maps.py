"""Joint maps for retargeting: source joint name -> target joint name, plus the target's
legs (hip, knee, ankle), which give the leg-length ratio and the feet. Built in: the two
CMU BVH naming schemes onto the Low Poly Guy; others come from YAML files:

    joints: {LeftUpLeg: Bone14, LeftLeg: Bone15, ...}      # or the mapping alone
    legs: [[Bone14, Bone15, Bone16], [Bone18, Bone19, Bone20]]   # optional
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from engine.errors import EngineError

GUY_LEGS = [["Bone14", "Bone15", "Bone16"], ["Bone18", "Bone19", "Bone20"]]


@dataclass
class JointMap:
    """Which source joint drives which target joint, and the target's legs."""

    name: str
    joints: dict[str, str]
    legs: list[list[str]] = field(default_factory=lambda: [list(leg) for leg in GUY_LEGS])


def _guy(spine: list[str], left_arm: list[str], right_arm: list[str], left_leg: list[str],
         right_leg: list[str]) -> dict[str, str]:
    """A CMU scheme's names, chain by chain, onto the guy's bones (left at +X)."""
    chains = [(spine, ["Dummy01", "Bone01", "Bone02", "Bone03", "Bone04", "Bone05"]),
              (right_arm, ["Bone06", "Bone07", "Bone08", "Bone09"]),
              (left_arm, ["Bone10", "Bone11", "Bone12", "Bone13"]),
              (left_leg, ["Bone14", "Bone15", "Bone16", "Bone17"]),
              (right_leg, ["Bone18", "Bone19", "Bone20", "Bone21"])]
    return {s: t for src, tgt in chains for s, t in zip(src, tgt, strict=True)}


BUILTIN = {
    # CMU in the cgspeed MotionBuilder-friendly conversion (01_01.bvh)
    "cmu-motionbuilder": JointMap("cmu-motionbuilder", _guy(
        ["Hips", "LowerBack", "Spine", "Spine1", "Neck", "Head"],
        ["LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"],
        ["RightShoulder", "RightArm", "RightForeArm", "RightHand"],
        ["LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase"],
        ["RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"])),
    # CMU in the 3ds Max-friendly conversion (131_02.bvh)
    "cmu-3dsmax": JointMap("cmu-3dsmax", _guy(
        ["Hips", "lowerback", "Chest", "Chest2", "lowerneck", "Head"],
        ["LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist"],
        ["RightCollar", "RightShoulder", "RightElbow", "RightWrist"],
        ["LeftHip", "LeftKnee", "LeftAnkle", "LeftToe"],
        ["RightHip", "RightKnee", "RightAnkle", "RightToe"])),
}


def choose(source_names: list[str], file: str) -> JointMap:
    """The built-in map that finds the most of its source joints in `source_names` (it
    must find at least its legs' and root's joints)."""
    names = set(source_names)
    best = max(BUILTIN.values(), key=lambda m: sum(s in names for s in m.joints))
    found = sum(s in names for s in best.joints)
    needed = {s for s, t in best.joints.items() if t == "Dummy01" or any(t in leg for leg in best.legs)}
    if not needed <= names:
        raise EngineError(f"no built-in joint map fits this skeleton (best: {best.name}, {found} of "
                          f"{len(best.joints)} joints found); give one with --map MAP.yaml", file)
    return best


def load(path: str | Path) -> JointMap:
    """A joint map from YAML (see the module docstring); EngineError with the line."""
    from engine.scene import yaml_lines

    data, lines = yaml_lines.load_file(path, "joint map")
    if isinstance(data, dict) and "joints" in data:
        joints, legs = data["joints"], data.get("legs", GUY_LEGS)
        extra = [k for k in data if k not in ("joints", "legs")]
        if extra:
            raise lines.error((extra[0],), f"unknown key '{extra[0]}' (known: joints, legs)")
    else:
        joints, legs = data, GUY_LEGS
    if not isinstance(joints, dict) or not joints:
        raise lines.error(("joints",), "expected a mapping of source joint names to target joint names")
    for s, t in joints.items():
        if not isinstance(s, str) or not isinstance(t, str):
            raise lines.error(("joints", s) if "joints" in (data or {}) else (s,),
                              f"joint map: {s!r}: expected a target joint name, got {t!r}")
    if (not isinstance(legs, list)
            or not all(isinstance(leg, list) and len(leg) == 3 and all(isinstance(n, str) for n in leg)
                       for leg in legs)):
        raise lines.error(("legs",), "legs: expected a list of [hip, knee, ankle] target joint names")
    return JointMap(Path(path).name, dict(joints), [list(leg) for leg in legs])
