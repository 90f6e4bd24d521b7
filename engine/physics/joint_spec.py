"""One joint's description, as a scene's `joints:` entry gives it and as
`engine.physics.World.add_joint` takes it: the kind, the two bodies, anchors, axes,
limits, spring constants and motor, checked when built."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from engine.physics.motors import MotorSpec


@dataclass
class JointSpec:
    """One entry of `joints:`: a ball joint, a distance rod, a hinge or a spring between
    body `a` and body `b` (`world` for a fixed point), at anchors given in each body's
    frame (world coordinates on the world side); `length` defaults to the distance at
    load; a hinge turns about `axis_a` (in a's frame), kept along `axis_b` (in b's
    frame), within `limits` if given; a spring pulls with `stiffness` and `damping`."""

    type: Literal["ball", "distance", "hinge", "spring"]
    a: str
    b: str = "world"
    anchor_a: tuple[float, float, float] = field(default_factory=lambda: np.zeros(3))
    anchor_b: tuple[float, float, float] = field(default_factory=lambda: np.zeros(3))
    length: float | None = None
    axis_a: tuple[float, float, float] = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    axis_b: tuple[float, float, float] = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    limits: tuple[float, float] | None = None   # hinge: [lowest, highest] angle, degrees from the start pose
    swing: float | None = None                  # ball: the cone's half angle about axis_a, degrees
    twist: tuple[float, float] | None = None    # ball: [lowest, highest] turn about axis_a, degrees
    stiffness: float = 0.0                      # spring: N/m (a spring is a force, not a constraint)
    damping: float = 0.0                        # spring: N s/m along the spring
    motor: MotorSpec | None = None              # hinge, ball: a target rotation or spin (engine.physics.motors)

    def __post_init__(self) -> None:
        if self.type == "hinge" and (np.linalg.norm(self.axis_a) < 1e-9 or np.linalg.norm(self.axis_b) < 1e-9):
            raise ValueError("a hinge axis of zero length")
        if self.length is not None and not self.length >= 0:
            raise ValueError(f"length must be 0 m or more (got {self.length})")
        if self.type == "spring" and not (self.stiffness > 0 and self.damping >= 0):
            raise ValueError(f"a spring needs stiffness > 0 and damping >= 0 "
                             f"(got {self.stiffness:g}, {self.damping:g})")
        if self.swing is not None or self.twist is not None:
            from engine.physics.cone_twist import check

            if self.type != "ball":
                raise ValueError("swing and twist limits belong to a ball joint")
            if np.linalg.norm(self.axis_a) < 1e-9:
                raise ValueError("a twist axis of zero length")
            check(self.swing, self.twist)
        if self.motor is not None and self.type not in ("hinge", "ball"):
            raise ValueError(f"motor: a motor belongs to a hinge or a ball joint (not a {self.type})")
        if self.motor is not None:
            from engine.physics.motors import fits

            fits(self.motor, self.type == "hinge")
        if self.limits is not None:
            lo, hi = (float(v) for v in self.limits)
            if self.type != "hinge":
                raise ValueError("limits belong to a hinge joint")
            if not (np.isfinite(lo) and np.isfinite(hi) and -180.0 < lo <= 0.0 <= hi < 180.0):
                raise ValueError(f"hinge limits must satisfy -180 < lowest <= 0 <= highest < 180 degrees "
                                 f"(the start pose is 0; got [{lo:g}, {hi:g}])")
