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

# His get-up, from lying face up or face down: key poses on the way to the idle clip's
# first frame, each (seconds to reach it, {bone: (axis, degrees)}, root (x, y, z) in the
# model frame, root (axis, degrees)). Bones left out take the idle pose's rotation. X
# rotations: + bends the spine forward and a knee back, - flexes a hip (thigh forward)
# and an elbow, - swings an arm forward. Each pose is inside the ragdoll's limits.
_CROUCH = (0.8, {"Bone14": ((1, 0, 0), -75.0), "Bone18": ((1, 0, 0), -75.0),
                 "Bone15": ((1, 0, 0), 130.0), "Bone19": ((1, 0, 0), 130.0),
                 "Bone16": ((1, 0, 0), -55.0), "Bone20": ((1, 0, 0), -55.0),
                 "Bone01": ((1, 0, 0), 18.0), "Bone02": ((1, 0, 0), 18.0), "Bone03": ((1, 0, 0), 15.0),
                 "Bone07": ((1, 0, 0), -45.0), "Bone11": ((1, 0, 0), -45.0),
                 "Bone08": ((1, 0, 0), -30.0), "Bone12": ((1, 0, 0), -30.0)},
           (0.0, 0.47, -0.06), ((1, 0, 0), 0.0))
GUY_GET_UP: dict[str, list[tuple]] = {
    # face up: sit up, knees drawn in and feet flat, hands behind on the floor; then crouch
    "up": [(0.8, {"Bone14": ((1, 0, 0), -60.0), "Bone18": ((1, 0, 0), -60.0),
                  "Bone15": ((1, 0, 0), 110.0), "Bone19": ((1, 0, 0), 110.0),
                  "Bone16": ((1, 0, 0), -50.0), "Bone20": ((1, 0, 0), -50.0),
                  "Bone01": ((1, 0, 0), 12.0), "Bone02": ((1, 0, 0), 12.0), "Bone03": ((1, 0, 0), 8.0),
                  "Bone07": ((1, 0, 0), 30.0), "Bone11": ((1, 0, 0), 30.0)},
           (0.0, 0.17, 0.0), ((1, 0, 0), -10.0)),
           _CROUCH],
    # face down: onto hands and knees (thighs upright, shins along the floor), then crouch
    "down": [(0.7, {"Bone14": ((1, 0, 0), -70.0), "Bone18": ((1, 0, 0), -70.0),
                    "Bone15": ((1, 0, 0), 90.0), "Bone19": ((1, 0, 0), 90.0),
                    "Bone16": ((1, 0, 0), 40.0), "Bone20": ((1, 0, 0), 40.0),
                    "Bone01": ((1, 0, 0), 7.0), "Bone02": ((1, 0, 0), 7.0), "Bone03": ((1, 0, 0), 6.0),
                    "Bone07": ((1, 0, 0), -85.0), "Bone11": ((1, 0, 0), -85.0),
                    "Bone08": ((1, 0, 0), -15.0), "Bone12": ((1, 0, 0), -15.0)},
             (0.0, 0.52, 0.0), ((1, 0, 0), 70.0)),
             _CROUCH],
}
GET_UP_LAST = 0.8   # seconds from the last key pose to the idle clip's first frame
