"""A powered ragdoll's drive: every body pulled toward its animated pose each frame by a
bounded, critically damped stable-PD step that also carries its weight (docs/ragdoll.md,
"The drive"); the joint motors' targets and gains for the physics world's motor rows;
and the tracking error (how far the bodies' pose is from the animation's). `motors()`
is the one place the targets reach the physics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.math import quat

ZETA = 1.0              # the drive's and the motors' damping ratio (critical)
TORQUE_RANGE = 1.5      # rad: a motor's torque limit is its stiffness times this


@dataclass
class Gains:
    """Per joint (J = bodies - 1, child order, parents first): the child and parent body
    and the motor gains of the bodies beyond it, stiffness (N m/rad), damping
    (N m s/rad) and torque limit (N m), for the World's joint motors; and the drive's
    whole-body mass, force limit and natural frequency."""

    child: np.ndarray
    parent: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    max_torque: np.ndarray
    total_mass: float
    hold: float                 # N: the drive's force limit over the whole body
    omega: float                # rad/s: its natural frequency


def gains(f, bind_world: np.ndarray, frequency: float, hold: float) -> Gains:
    """The drive's gains from fit `f` in its bind pose (`bind_world`, model space): each
    joint's motor drives the bodies beyond it, so its stiffness is their moment of
    inertia about the joint times (2 pi f)^2 and its damping 2 zeta (2 pi f) times it."""
    from engine.physics.ragdoll_pose import bodies_from_world

    x, _ = bodies_from_world(f, bind_world, np.eye(4))
    child = np.flatnonzero(f.parent >= 0)
    omega = 2.0 * np.pi * frequency
    moment = np.zeros(len(child))
    for j, k in enumerate(child.tolist()):
        sub = _subtree(f.parent, k)
        r2 = np.sum((x[sub] - bind_world[f.joint[k], :3, 3]) ** 2, axis=1)
        own = f.mass[sub] * (f.radius[sub] ** 2 + f.height[sub] ** 2 / 12.0)   # each capsule's own spin, roughly
        moment[j] = np.sum(f.mass[sub] * r2 + own)
    stiffness = moment * omega * omega
    return Gains(child, f.parent[child], stiffness, 2.0 * ZETA * moment * omega, stiffness * TORQUE_RANGE,
                 float(f.mass.sum()), float(hold), float(omega))


def _subtree(parent: np.ndarray, k: int) -> np.ndarray:
    """Body k and every body below it (parents come first in the fit's order)."""
    inside = np.zeros(len(parent), dtype=bool)
    inside[k] = True
    for i in range(k + 1, len(parent)):
        inside[i] = parent[i] >= 0 and inside[parent[i]]
    return np.flatnonzero(inside)


def rotvec(q: np.ndarray) -> np.ndarray:
    """(K, 4) unit quaternions as rotation vectors (K, 3), the short way round."""
    q = q * np.where(q[:, 3:] < 0, -1.0, 1.0)
    s = np.linalg.norm(q[:, :3], axis=1)
    angle = 2.0 * np.arctan2(s, q[:, 3])
    return q[:, :3] * (angle / np.maximum(s, 1e-300))[:, None]


def relative_targets(g: Gains, q_anim: np.ndarray, w_anim: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each joint's target: the animation's relative rotation conj(q_parent) q_child (xyzw,
    the motor contract's), and its relative spin w_child - w_parent (world)."""
    rel = quat.mul(quat.conj(q_anim[g.parent]), q_anim[g.child])
    return quat.normalize(rel), w_anim[g.child] - w_anim[g.parent]


def motors(b, index: np.ndarray, g: Gains, x: np.ndarray, v: np.ndarray, q: np.ndarray, w: np.ndarray,
           gravity: np.ndarray, dt: float) -> float:
    """Drive every body toward its animated pose (x, q) and motion (v, w) at the end of
    this frame, the one place the targets reach the physics; returns the largest share
    of its limit a body used. Each body gets a stable PD step (Tan, Liu and Turk 2011) of
    its own mass and inertia, kp = (2 pi f)^2, kd = 2 zeta (2 pi f) per unit mass, with
    its weight carried, the force at most its share (by mass) of `hold` and the torque
    its stiffness times TORQUE_RANGE; the joints' projection in the physics step then
    keeps the bodies jointed. (The World's joint motor rows, `World.set_motor(joint,
    target=, stiffness=, damping=, max_torque=)`, are to take the relative part over.)"""
    k = index
    om = g.omega
    damp = 1.0 + dt * (dt * om * om + 2.0 * ZETA * om)
    dv = (om * om * (x - b.x[k] - dt * b.v[k]) + 2.0 * ZETA * om * (v - b.v[k])) / damp
    dv = dv * dt - gravity * dt
    m = b.mass[k]
    limit = g.hold * m / g.total_mass * dt / m
    size = np.linalg.norm(dv, axis=1)
    used = size / limit
    dv *= np.minimum(1.0, limit / np.maximum(size, 1e-300))[:, None]
    b.v[k] += dv
    e = rotvec(quat.mul(q, quat.conj(b.q[k])))
    dw = (om * om * (e - dt * b.w[k]) + 2.0 * ZETA * om * (w - b.w[k])) / damp * dt
    b.w[k] += dw
    return float(used.max())


def tracking_error(joints_now: np.ndarray, joints_anim: np.ndarray) -> float:
    """The largest distance (m) between a joint of the bodies' pose and the same joint of
    the animation's pose, both (N, 3) in the world."""
    return float(np.max(np.linalg.norm(joints_now - joints_anim, axis=1)))
