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
    n = len(x)
    dx, dz = x[i] - x[j], z[i] - z[j]
    d = np.maximum(np.hypot(dx, dz), 1e-9)
    w = gain * np.maximum(0.0, radius - d) / (radius * d)
    px = np.bincount(i, dx * w, n) - np.bincount(j, dx * w, n)
    pz = np.bincount(i, dz * w, n) - np.bincount(j, dz * w, n)
    return px, pz


def keep_apart(x, z, i, j, gap: float, iterations: int = 3):
    """Move pairs (i, j) closer than `gap` apart, half the overlap each (a few Jacobi
    sweeps over the pairs within 0.1 m of it): returns new (x, z)."""
    n = len(x)
    near = np.hypot(x[i] - x[j], z[i] - z[j]) < gap + 0.1
    i, j = i[near], j[near]
    for _ in range(iterations):
        dx, dz = x[i] - x[j], z[i] - z[j]
        d = np.hypot(dx, dz)
        close = d < gap
        if not close.any():
            break
        a, b, dx, dz, d = i[close], j[close], dx[close], dz[close], np.maximum(d[close], 1e-9)
        k = 0.5 * (gap - d) / d
        cx = np.bincount(a, dx * k, n) - np.bincount(b, dx * k, n)
        cz = np.bincount(a, dz * k, n) - np.bincount(b, dz * k, n)
        x, z = x + cx, z + cz
    return x, z
