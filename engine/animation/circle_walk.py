"""Walking a circle on planted feet. An in-place clip played at its ground speed leaves a
planted foot still on a straight path; on a circle the body also turns, and turning about
the body's own origin swings a planted foot half a metre out by the turn (RobotExpressive
at 4 m: a fifth of its speed). So each step the body turns about the planted foot, as a
walker pivots on its stance foot, then moves on by speed * dt along its new heading: the
planted foot stays where it is in the world to within the clip's own unevenness. The
heading follows the circle's tangent, steered back onto the circle by the radial error
(pure pursuit), so turning about a foot off the body's centre does not drift it away."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

STEER = 0.5   # radians of heading per metre off the circle (atan-limited)


@dataclass
class Stance:
    """A walker's planted foot last step: which foot (-1: none), its lowest joint and that
    joint's model-space position."""

    foot: int = -1
    joint: int = -1
    model: np.ndarray = field(default_factory=lambda: np.zeros(3))


def yaw_of(q: np.ndarray) -> float:
    """The heading of rotation q: the angle of its +z about +y."""
    x, y, z, w = (float(v) for v in q)
    fx, fz = 2 * (x * z + w * y), 1 - 2 * (x * x + y * y)
    return float(np.arctan2(fx, fz))


def planted(world: np.ndarray, feet: list[list[int]], contact: float | None) -> tuple[int, int]:
    """The lower foot whose lowest joint is below `contact` (model space), and that joint;
    (-1, -1) when no foot is down."""
    best, joint = -1, -1
    if contact is None:
        return best, joint
    for f, joints in enumerate(feet):
        j = joints[int(np.argmin(world[joints, 1, 3]))]
        if world[j, 1, 3] < contact and (best < 0 or world[j, 1, 3] < world[joint, 1, 3]):
            best, joint = f, j
    return best, joint


def _turn(v: np.ndarray, yaw: float) -> np.ndarray:
    """Model-space vector v turned by `yaw` about +y, flattened onto the ground."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([c * v[0] + s * v[2], 0.0, -s * v[0] + c * v[2]])


def step(position: np.ndarray, rotation: np.ndarray, scale: float, center: np.ndarray, radius: float,
         speed: float, dt: float, stance: Stance, world: np.ndarray, foot: int, joint: int) -> tuple[np.ndarray, float]:
    """The walker's new position and yaw, its pose this step `world` (model space): where the
    foot down last step is down still, the body moves so that its point stays put in the
    world (turning about it); else on by speed * dt along the circle's steered tangent."""
    rel = position - center
    r = float(np.hypot(rel[0], rel[2]))
    phi = float(np.arctan2(-rel[2], rel[0]))
    yaw0 = yaw_of(rotation)
    yaw = phi + speed * dt / max(r, 1e-9) + np.pi + float(np.arctan(STEER * (r - radius)))
    turn = float(np.angle(np.exp(1j * (yaw - yaw0))))
    new_yaw = yaw0 + turn
    c, s = np.cos(new_yaw), np.sin(new_yaw)
    ahead = np.array([s, 0.0, c])
    out = position + speed * dt * ahead
    if foot >= 0 and foot == stance.foot:   # the foot down stays put: the body moves by it
        pivot = position + _turn(stance.model * scale, yaw0)
        out = pivot - _turn(world[stance.joint, :3, 3] * scale, new_yaw)
        out[1] = position[1]
        back = float((out - position) @ ahead)
        if back < 0:                          # a blend's foot drifting forward: no step back
            out -= back * ahead
    stance.foot, stance.joint = foot, joint
    stance.model = world[joint, :3, 3].astype(np.float64) if joint >= 0 else np.zeros(3)
    return out, new_yaw
