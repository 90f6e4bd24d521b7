"""Steering (seek and arrive) for a walker that faces where it goes: a speed along its
heading, a turn rate limit, acceleration limits, and slowing down inside `slow_radius` of
the goal so it stops on it. It turns before it runs: the speed it wants shrinks with the
cosine of the heading error (zero when facing away)."""

from __future__ import annotations

import math
from dataclasses import dataclass

ARRIVED = 0.02  # metres: close enough to the goal to stop


@dataclass
class Steering:
    """Limits of the walker: speed (m/s), acceleration (m/s^2), turn rate (rad/s); the
    arrive radius (m); how far from the target's floor point it stops (m)."""

    max_speed: float = 1.3
    max_accel: float = 1.2
    max_turn_rate: float = 2.0
    slow_radius: float = 1.5
    stand_off: float = 0.45
    start_distance: float = 0.25
    speed: float = 0.0
    moving: bool = False

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_accel", "max_turn_rate", "slow_radius"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be above 0")
        if self.stand_off < 0 or self.start_distance <= 0:
            raise ValueError("stand_off must be 0 or more and start_distance above 0")


def wrap(angle: float) -> float:
    """An angle in (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


def step(st: Steering, x: float, z: float, heading: float, gx: float, gz: float, face: float | None,
         dt: float) -> tuple[float, float, float]:
    """Move (x, z, heading) one step towards the goal (gx, gz); once there, turn towards
    the heading `face` (if given). Returns the new (x, z, heading); st.speed is updated."""
    dx, dz = gx - x, gz - z
    dist = math.hypot(dx, dz)
    if not st.moving and dist > st.start_distance:
        st.moving = True
    if st.moving:
        want_heading = math.atan2(dx, dz) if dist > 1e-9 else heading
        err = wrap(want_heading - heading)
        # arrive: no faster than a braking curve that stops on the goal (at 80% of the
        # acceleration limit, a margin for the step), nor than max_speed * dist / slow_radius
        # scaled up to at least 40% (so the last metres do not crawl)
        brake = math.sqrt(1.6 * st.max_accel * dist)
        want_speed = min(st.max_speed, brake, st.max_speed * max(0.4, dist / st.slow_radius))
        want_speed *= max(0.0, math.cos(err))
        if dist < ARRIVED:
            st.moving, want_speed = False, 0.0
            st.speed = min(st.speed, math.sqrt(2 * st.max_accel * dist))
    else:
        want_speed = 0.0
        err = wrap(face - heading) if face is not None else 0.0
    turn = max(-st.max_turn_rate * dt, min(st.max_turn_rate * dt, err))
    heading = wrap(heading + turn)
    dv = max(-st.max_accel * dt, min(st.max_accel * dt, want_speed - st.speed))
    st.speed = max(0.0, st.speed + dv)
    x += math.sin(heading) * st.speed * dt
    z += math.cos(heading) * st.speed * dt
    return x, z, heading
