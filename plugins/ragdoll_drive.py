"""A powered ragdoll's muscles: joint motors toward the animation's pose and a bounded
spring holding the pelvis toward the animated root; and the tracking error (how far the
bodies' pose is from the animation's).

Every joint's motor is a position target (the relative rotation of the child body to its
parent, conj(q_parent) q_child, taken from the animation's bodies this frame) with a
stiffness, a damping and a torque limit (docs/ragdoll.md, "Motors"). The gains come
from the fit: each joint drives the bodies beyond it (its subtree), so its stiffness is
that subtree's moment of inertia about the joint times (2 pi f)^2 and its damping
2 zeta (2 pi f) times the same moment, f the ragdoll's `frequency`. `motors()` is the one
place the targets reach the physics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.math import quat

ZETA = 1.0              # the motors' and the pelvis spring's damping ratio (critical)
TORQUE_RANGE = 1.5      # rad: a motor's torque limit is its stiffness times this
ROOT_FREQUENCY = 4.0    # Hz: the pelvis spring's natural frequency (for the whole body's mass)


@dataclass
class Gains:
    """Per joint (J = bodies - 1, child order, parents first): the child and parent body,
    the anchor in the child's frame, the motor's stiffness (N m/rad), damping
    (N m s/rad) and torque limit (N m), the subtree's bodies and mass; and the whole
    body's mass and moment of inertia about the pelvis (for the pelvis spring)."""

    child: np.ndarray
    parent: np.ndarray
    anchor: np.ndarray          # (J, 3)
    stiffness: np.ndarray
    damping: np.ndarray
    max_torque: np.ndarray
    subtree: list[np.ndarray]
    sub_mass: np.ndarray
    total_mass: float
    root_inertia: float
    hold: float                 # N: the pelvis spring's force limit
    omega: float                # rad/s: the motors' natural frequency


def gains(f, bind_world: np.ndarray, frequency: float, hold: float) -> Gains:
    """The motors' gains from fit `f` in its bind pose (`bind_world`, model space)."""
    from engine.physics.ragdoll_pose import bodies_from_world

    x, q = bodies_from_world(f, bind_world, np.eye(4))
    child = np.flatnonzero(f.parent >= 0)
    parent = f.parent[child]
    omega = 2.0 * np.pi * frequency
    anchors, stiff, damp, subs, masses = [], [], [], [], []
    for k in child.tolist():
        pj = bind_world[f.joint[k], :3, 3]
        anchors.append(quat.rotate(quat.conj(q[k]), pj - x[k]))
        sub = _subtree(f.parent, k)
        r2 = np.sum((x[sub] - pj) ** 2, axis=1)
        own = f.mass[sub] * (f.radius[sub] ** 2 + f.height[sub] ** 2 / 12.0)   # each capsule's own spin, roughly
        moment = float(np.sum(f.mass[sub] * r2 + own))
        stiff.append(moment * omega * omega)
        damp.append(2.0 * ZETA * moment * omega)
        subs.append(sub)
        masses.append(float(f.mass[sub].sum()))
    stiffness = np.array(stiff)
    root = np.sum(f.mass * np.sum((x - x[0]) ** 2, axis=1))
    return Gains(child, parent, np.array(anchors), stiffness, np.array(damp), stiffness * TORQUE_RANGE, subs,
                 np.array(masses), float(f.mass.sum()), float(root), float(hold), float(omega))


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


def hold_root(b, index: np.ndarray, g: Gains, x: np.ndarray, v: np.ndarray, q: np.ndarray, w: np.ndarray,
              gravity: np.ndarray, dt: float) -> float:
    """The pelvis (body index[0]) pulled toward the animated pelvis (x, v, q, w: where it
    should be at the end of this frame) by a critically damped spring for the whole
    body's mass, plus the body's weight, the force at most `g.hold` newtons, and turned
    toward its orientation by a torque of at most 0.3 m times that. The force and torque
    act on the whole body as gravity does (each body gets its share of the velocity
    change, a rigid motion), so they strain no joint. Returns the force's size."""
    k = int(index[0])
    omega = 2.0 * np.pi * ROOT_FREQUENCY
    m = g.total_mass
    force = m * (omega * omega * (x - b.x[k] - dt * b.v[k]) + 2.0 * ZETA * omega * (v - b.v[k])) - m * gravity
    size = float(np.linalg.norm(force))
    if size > g.hold:
        force *= g.hold / size
    e = rotvec(quat.mul(q, quat.conj(b.q[k]))[None])[0]
    torque = g.root_inertia * (omega * omega * (e - dt * b.w[k]) + 2.0 * ZETA * omega * (w - b.w[k]))
    turn = float(np.linalg.norm(torque))
    if turn > 0.3 * g.hold:
        torque *= 0.3 * g.hold / turn
    spin = torque * dt / g.root_inertia
    b.v[index] += force * dt / m + np.cross(spin, b.x[index] - b.x[k])
    b.w[index] += spin
    return min(size, g.hold)


def tracking_error(joints_now: np.ndarray, joints_anim: np.ndarray) -> float:
    """The largest distance (m) between a joint of the bodies' pose and the same joint of
    the animation's pose, both (N, 3) in the world."""
    return float(np.max(np.linalg.norm(joints_now - joints_anim, axis=1)))
