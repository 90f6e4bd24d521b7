"""Seek and arrive for many walkers at once (the rules of `steering.step` over arrays):
each walker faces where it goes, turns no faster than its turn rate, changes speed no
faster than its acceleration, slows on a braking curve that stops on its goal, and adds
a separation push (m/s) from its neighbours to the velocity it wants."""

from __future__ import annotations

import numpy as np


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angles in (-pi, pi]."""
    return np.arctan2(np.sin(angle), np.cos(angle))


def steer(x, z, heading, speed, moving, gx, gz, push_x, push_z, max_speed: float, max_accel: float,
          max_turn_rate: float, slow_radius: float, dt: float):
    """One step for every walker: returns new (x, z, heading, speed) arrays. Walkers not
    `moving` brake to a stop and keep their heading."""
    dx, dz = gx - x, gz - z
    dist = np.hypot(dx, dz)
    want = np.minimum(np.minimum(max_speed, np.sqrt(1.6 * max_accel * dist)),
                      max_speed * np.maximum(0.4, dist / slow_radius))
    inv = want / np.maximum(dist, 1e-9)
    vx = np.where(moving, dx * inv + push_x, 0.0)
    vz = np.where(moving, dz * inv + push_z, 0.0)
    v = np.hypot(vx, vz)
    err = np.where(v > 1e-9, wrap(np.arctan2(vx, vz) - heading), 0.0)
    want_speed = np.minimum(v, max_speed) * np.maximum(0.0, np.cos(err))
    lim = max_turn_rate * dt
    heading = wrap(heading + np.clip(err, -lim, lim))
    acc = max_accel * dt
    speed = np.maximum(0.0, speed + np.clip(want_speed - speed, -acc, acc))
    step = speed * dt
    return x + np.sin(heading) * step, z + np.cos(heading) * step, heading, speed


def separation(x, z, i, j, radius: float, gain: float):
    """Push velocities (m/s) from neighbour pairs (i, j) closer than `radius`: each
    pair pushes its two apart along the line between them, more the closer they are."""
    from engine.animation import steering_kernels

    return steering_kernels.separation(*_floats(x, z), *_ints(i, j), float(radius), float(gain))


def keep_apart(x, z, i, j, gap: float, iterations: int = 3):
    """Move pairs (i, j) closer than `gap` apart, half the overlap each (a few Jacobi
    sweeps over the pairs within 0.1 m of it): returns new (x, z)."""
    from engine.animation import steering_kernels

    return steering_kernels.keep_apart(*_floats(x, z), *_ints(i, j), float(gap), int(iterations))


def min_distance(x, z, i, j, cap: float) -> float:
    """The smallest distance (m) between the two points of any pair (i, j), at most `cap`."""
    from engine.animation import steering_kernels

    return float(steering_kernels.min_distance(*_floats(x, z), *_ints(i, j), float(cap)))


def _floats(*arrays):
    return tuple(np.ascontiguousarray(a, dtype=np.float64) for a in arrays)


def _ints(*arrays):
    return tuple(np.ascontiguousarray(a, dtype=np.int64) for a in arrays)
