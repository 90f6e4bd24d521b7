"""Floor contact with friction: inequality constraints solved with projected Gauss-Seidel
on the velocities (sequential impulses, accumulated and clamped: normal impulse >= 0,
friction impulse inside the Coulomb cone's square |lambda_t| <= mu lambda_n per
direction), then a position push-out of what still penetrates.

Contacts against the floor plane y = 0: a sphere's lowest point, a capsule's two end
spheres, a box's corners. No restitution (contacts are inelastic).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.math import quat
from engine.math.vec import cross
from engine.physics.bodies import Bodies

SPHERE, BOX, CAPSULE = 0, 1, 2
SLOP = 1e-4         # metres of penetration left alone (no jitter at rest)
PUSH = 0.8          # share of the remaining penetration removed per step
_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


@dataclass
class Colliders:
    kind: np.ndarray      # (N,) SPHERE / BOX / CAPSULE, -1 for none
    half: np.ndarray      # (N, 3) box half extents
    radius: np.ndarray    # (N,)
    height: np.ndarray    # (N,) capsule: distance between the end spheres
    friction: float = 0.5


def points(c: Colliders, b: Bodies):
    """Candidate contact points: body index, local point, and the radius around it."""
    idx, local, rad = [], [], []
    for k in np.flatnonzero((c.kind >= 0) & (b.inv_mass > 0)):
        if c.kind[k] == SPHERE:
            idx.append(k)
            local.append(np.zeros(3))
            rad.append(c.radius[k])
        elif c.kind[k] == CAPSULE:
            for s in (-0.5, 0.5):
                idx.append(k)
                local.append(np.array([0.0, s * c.height[k], 0.0]))
                rad.append(c.radius[k])
        else:
            for corner in _CORNERS * c.half[k]:
                idx.append(k)
                local.append(corner)
                rad.append(0.0)
    return np.array(idx, dtype=int), np.array(local).reshape(-1, 3), np.array(rad)


def solve(c: Colliders, b: Bodies, h: float, iterations: int = 20) -> int:
    """Apply contact and friction impulses for this step; returns the contacts found."""
    idx, local, rad = points(c, b)
    if not len(idx):
        return 0
    lever = quat.rotate(b.q[idx], local)
    world = b.x[idx] + lever
    depth = rad - world[:, 1]
    touching = depth > -SLOP
    if not np.any(touching):
        return 0
    idx, lever, depth = idx[touching], lever[touching], depth[touching]
    lever = lever - np.outer(rad[touching], [0.0, 1.0, 0.0])  # to the touching point
    inv_i = b.inv_inertia_world()
    dirs = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    m = len(idx)
    # effective mass along each direction: 1/m + (r x d) . I^-1 (r x d)
    rxd = cross(lever[:, None, :], dirs[None, :, :])                  # (m, 3, 3)
    ang = np.einsum("mij,mdj->mdi", inv_i[idx], rxd)                     # I^-1 (r x d)
    k = b.inv_mass[idx][:, None] + np.einsum("mdi,mdi->md", rxd, ang)    # (m, 3)
    # Gauss-Seidel on plain floats (a few contacts; numpy calls would cost more than the maths)
    mu = c.friction
    bodies = sorted(set(idx.tolist()))
    vel = {k: b.v[k].tolist() for k in bodies}
    omg = {k: b.w[k].tolist() for k in bodies}
    inv_m = b.inv_mass.tolist()
    rows = [(int(idx[i]), lever[i].tolist(), k[i].tolist(), ang[i].tolist()) for i in range(m)]
    acc = [[0.0, 0.0, 0.0] for _ in range(m)]
    for _ in range(iterations):
        biggest = 0.0
        for i, (body, (rx, ry, rz), kk, aa) in enumerate(rows):
            v, w = vel[body], omg[body]
            for d, axis in ((0, 1), (1, 0), (2, 2)):
                # contact point velocity v + w x r, the component along this direction
                if axis == 0:
                    rel = v[0] + w[1] * rz - w[2] * ry
                elif axis == 1:
                    rel = v[1] + w[2] * rx - w[0] * rz
                else:
                    rel = v[2] + w[0] * ry - w[1] * rx
                old = acc[i][d]
                if d == 0:
                    new = max(0.0, old - rel / kk[0])
                else:
                    limit = mu * acc[i][0]
                    new = min(limit, max(-limit, old - rel / kk[d]))
                delta = new - old
                if delta == 0.0:
                    continue
                acc[i][d] = new
                v[axis] += inv_m[body] * delta
                ax_, ay_, az_ = aa[d]
                w[0] += ax_ * delta
                w[1] += ay_ * delta
                w[2] += az_ * delta
                biggest = max(biggest, abs(delta))
        if biggest < 1e-10:
            break
    for body in bodies:
        b.v[body] = vel[body]
        b.w[body] = omg[body]
    # positions: lift each body by most of its deepest remaining penetration
    for body in np.unique(idx):
        deepest = depth[idx == body].max()
        if deepest > SLOP:
            b.x[body, 1] += PUSH * (deepest - SLOP)
    return m
