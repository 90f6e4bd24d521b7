"""A powered ragdoll's drive (docs/ragdoll.md, "The drive"): one joint motor per joint
aimed at the animation's relative rotations (the physics world's motor rows), their gains
from the fit, a bounded spring holding the pelvis toward the animated pelvis; and the
tracking error (how far the bodies' pose is from the animation's). `motors()` is the one
place the targets reach the physics each frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.math import quat

ZETA = 1.0              # the drive's and the motors' damping ratio (critical)
TORQUE_RANGE = 1.5      # rad: a motor's torque limit is its stiffness times this
ROOT_FREQUENCY = 10.0    # Hz: the pelvis spring's natural frequency (for the whole body's mass)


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
    hold: float                 # N: the pelvis spring's force limit
    omega: float                # rad/s: the motors' natural frequency
    root_omega: float           # rad/s: the pelvis spring's
    root_inertia: float         # kg m^2: the whole body's moment about the pelvis (roughly)


def gains(f, bind_world: np.ndarray, frequency: float, hold: float) -> Gains:
    """The motors' gains from fit `f` in its bind pose (`bind_world`, model space): a
    joint's motor turns the bodies on one side of it against the other (the limb beyond
    it, or, with that foot planted, the body above), so its stiffness is the larger
    side's moment of inertia about the joint times (2 pi f)^2 and its damping
    2 zeta (2 pi f) times it."""
    from engine.physics.ragdoll_pose import bodies_from_world

    x, _ = bodies_from_world(f, bind_world, np.eye(4))
    child = np.flatnonzero(f.parent >= 0)
    omega = 2.0 * np.pi * frequency
    moment = np.zeros(len(child))
    for j, k in enumerate(child.tolist()):
        r2 = np.sum((x - bind_world[f.joint[k], :3, 3]) ** 2, axis=1)
        about = f.mass * (r2 + f.radius ** 2 + f.height ** 2 / 12.0)   # each capsule's moment about the joint, roughly
        sub = np.zeros(len(f.bones), dtype=bool)
        sub[_subtree(f.parent, k)] = True
        moment[j] = max(about[sub].sum(), about[~sub].sum())   # either side may be the one held (a planted foot)
    stiffness = moment * omega * omega
    root = float(np.sum(f.mass * (np.sum((x - x[0]) ** 2, axis=1) + f.radius ** 2 + f.height ** 2 / 12.0)))
    return Gains(child, f.parent[child], stiffness, 2.0 * ZETA * moment * omega, stiffness * TORQUE_RANGE,
                 float(f.mass.sum()), float(hold), float(omega), 2.0 * np.pi * ROOT_FREQUENCY, root)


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


def relative_targets(g: Gains, q_anim: np.ndarray) -> np.ndarray:
    """Each joint's target: the animation's relative rotation conj(q_parent) q_child (xyzw,
    the motors' convention), the short way round (w >= 0)."""
    rel = quat.normalize(quat.mul(quat.conj(q_anim[g.parent]), q_anim[g.child]))
    return rel * np.where(rel[:, 3:] < 0, -1.0, 1.0)


def attach_motors(ps, st, q_anim: np.ndarray) -> list[int]:
    """One World joint motor per joint of ragdoll `st` (a ball joint's three rows, a
    hinge's one about its axis), aimed at the animated pose `q_anim`; their ids."""
    from engine.physics.ragdoll_pose import constraints

    g = st.gains
    specs, _, _ = constraints(st.fit, st.bind, st.index)
    target = relative_targets(g, q_anim)
    ids = []
    for j, (kind, *_rest, axis_b) in enumerate(specs):
        c, p = int(g.child[j]), int(g.parent[j])
        ids.append(ps.add_motor(st.bodies[c], st.bodies[p], axis_b=axis_b if kind == "hinge" else None,
                                target=target[j].tolist(), stiffness=float(g.stiffness[j]),
                                damping=float(g.damping[j]), max_torque=float(g.max_torque[j])))
    return ids


def motors(ps, ids: list[int], g: Gains, q_anim: np.ndarray, q_before: np.ndarray, dt: float) -> None:
    """Each joint's motor aimed at this frame's animated relative rotation (the one place
    the targets reach the physics), led by the damping's lag: a PD servo with damping kd
    on the relative spin trails a moving target by kd / kp seconds, so the target is the
    animation's relative rotation carried on at its present rate for that long (from the
    last frame's, `q_before`)."""
    from engine.physics.integrators import rotate_by

    now, before = relative_targets(g, q_anim), relative_targets(g, q_before)
    rate = rotvec(quat.mul(now, quat.conj(before)))
    lead = 2.0 * ZETA / g.omega / dt
    ps.set_motors(ids, target=rotate_by(now, rate * lead))


def hold_root(b, index: np.ndarray, g: Gains, x: np.ndarray, v: np.ndarray, q: np.ndarray, w: np.ndarray,
              gravity: np.ndarray, dt: float) -> float:
    """The pelvis (body index[0]) pulled toward the animated pelvis (x, v, q, w: where it should
    be at the end of this frame) by a critically damped stable-PD spring sized for the
    whole body's mass (the motors hold the rest to it), plus his weight; the force at most
    `hold` newtons, its turning part at most 0.3 m times that. The force acts on the
    pelvis (the joints carry it to the rest); the turning part turns the whole body
    rigidly, its moment `root_inertia` (no motor has to pass it on). Returns the force's
    size."""
    k = int(index[0])
    om = g.root_omega
    m = g.total_mass
    damp = 1.0 + dt * (dt * om * om + 2.0 * ZETA * om)
    force = m * (om * om * (x - b.x[k] - dt * b.v[k]) + 2.0 * ZETA * om * (v - b.v[k])) / damp - m * gravity
    size = float(np.linalg.norm(force))
    if size > g.hold:
        force *= g.hold / size
    b.v[k] += force * dt * b.inv_mass[k]
    e = rotvec(quat.mul(q, quat.conj(b.q[k]))[None])[0]
    torque = g.root_inertia * (om * om * (e - dt * b.w[k]) + 2.0 * ZETA * om * (w - b.w[k])) / damp
    turn = float(np.linalg.norm(torque))
    if turn > 0.3 * g.hold:
        torque *= 0.3 * g.hold / turn
    spin = torque * dt / g.root_inertia
    b.w[index] += spin
    b.v[index] += np.cross(spin, b.x[index] - b.x[k])
    return min(size, g.hold)


def tracking_error(joints_now: np.ndarray, joints_anim: np.ndarray) -> float:
    """The largest distance (m) between a joint of the bodies' pose and the same joint of
    the animation's pose, both (N, 3) in the world (np.linalg.norm's own sum and root,
    without its checks: the same number; the root of the largest square, one root, not N:
    a correctly rounded root keeps the order, so it is the largest root)."""
    d = joints_now - joints_anim
    return math.sqrt(np.add.reduce(d * d, axis=1).max())
