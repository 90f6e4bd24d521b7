"""The Low Poly Guy's ragdoll (assets/lowpoly_guy.glb, made by content/lowpoly_guy.py):
which of his 22 joints carry a capsule, the joints each capsule's segment runs between,
and his joints' kinds and limits. The ragdoll plugin uses it for a skeleton that has
these joints; any other character is fitted from its own skeleton
(engine/physics/ragdoll_fit.skeleton_table)."""

from __future__ import annotations

# body bone: (segment ends, joint kind and limits in degrees). Ball: (swing, (twist lo, hi));
# hinge: (lo, hi) about the joint's X (+: the child's far end turns towards -Z, back).
GUY_BODIES: dict[str, tuple[tuple[str, str | None], tuple]] = {
    "Dummy01": (("Bone18", "Bone14"), ("root",)),                      # pelvis, across the hips
    "Bone01": (("Bone01", "Bone02"), ("ball", 20.0, (-15.0, 15.0))),   # waist
    "Bone02": (("Bone02", "Bone03"), ("ball", 20.0, (-15.0, 15.0))),   # back
    "Bone03": (("Bone03", "Bone04"), ("ball", 20.0, (-15.0, 15.0))),   # upper back, with the clavicles
    "Bone04": (("Bone04", None), ("ball", 40.0, (-50.0, 50.0))),       # neck and head
    "Bone07": (("Bone07", "Bone08"), ("ball", 140.0, (-60.0, 60.0))),  # right shoulder
    "Bone08": (("Bone08", "Bone09"), ("hinge", -145.0, 5.0)),           # right elbow (bends forward)
    "Bone09": (("Bone09", None), ("ball", 40.0, (-30.0, 30.0))),       # right wrist
    "Bone11": (("Bone11", "Bone12"), ("ball", 140.0, (-60.0, 60.0))),
    "Bone12": (("Bone12", "Bone13"), ("hinge", -145.0, 5.0)),
    "Bone13": (("Bone13", None), ("ball", 40.0, (-30.0, 30.0))),
    "Bone14": (("Bone14", "Bone15"), ("ball", 80.0, (-40.0, 40.0))),   # left hip
    "Bone15": (("Bone15", "Bone16"), ("hinge", -5.0, 140.0)),           # left knee (bends back)
    "Bone16": (("Bone16", "Bone17"), ("ball", 60.0, (-20.0, 20.0))),   # left ankle, with the toe
    "Bone18": (("Bone18", "Bone19"), ("ball", 80.0, (-40.0, 40.0))),
    "Bone19": (("Bone19", "Bone20"), ("hinge", -5.0, 140.0)),
    "Bone20": (("Bone20", "Bone21"), ("ball", 60.0, (-20.0, 20.0))),
}
