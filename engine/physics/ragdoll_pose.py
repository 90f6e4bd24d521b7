"""A fitted ragdoll (engine.physics.ragdoll_fit) and the skeleton's pose, both ways, and
its joints and limits as the physics solver holds them.

- The bodies from an animated pose: each capsule rides rigidly on its bone,
  x = M (p_j + R_j c), q = q_M q_j o (c, o: the fit's centre and frame in the bone's
  frame, M the character's rigid model transform).
- The pose from the bodies: each body bone's model-space transform back from its
  capsule, every other joint kept at its local transform from when the ragdoll took
  over (a clavicle on the chest, a toe on its foot), then local = parent^-1 world.
- The constraints: a ball joint at every body's own joint (anchors in both bodies'
  frames), an align row pair more for a hinge, and the limits, all with the bind pose
  as their zero.
"""

from __future__ import annotations

import numpy as np

from engine.math import quat
from engine.physics.cone_twist import ConeTwistLimits, at_start
from engine.physics.limits import HingeLimits, relative
from engine.physics.ragdoll_fit import Fit


def bodies_from_world(f: Fit, world: np.ndarray, model: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Capsule centres (K, 3) and orientations (K, 4) in the world, from the skeleton's
    model-space node matrices `world` (N, 4, 4) and the model matrix (rigid)."""
    from engine.physics.ragdoll_kernels import unit_quats

    m = model @ world[f.joint]
    qj = np.empty((len(m), 4))
    unit_quats(np.ascontiguousarray(m[:, :3, :3]), qj)   # quat.normalize(quat.from_matrix(...)), compiled
    x = m[:, :3, 3] + np.einsum("kij,kj->ki", m[:, :3, :3], f.centre)
    return x, quat.normalize(quat.mul(qj, f.offset))


def local_pose_from_bodies(f: Fit, skeleton, x: np.ndarray, q: np.ndarray, model: np.ndarray,
                           frozen_t: np.ndarray, frozen_r: np.ndarray, scale: np.ndarray):
    """The skeleton's local (T, R) (N, 3 / 4) that put every body bone where its capsule
    is; joints without a body keep `frozen_t`, `frozen_r` (their local pose when the
    ragdoll took over). `scale` (N, 3): the local scales, kept. The walk down the tree
    is compiled, and the rotations' quaternions (quat.normalize(quat.from_matrix(...)))
    with it (engine.physics.ragdoll_kernels.local_pose_into)."""
    from engine.physics.ragdoll_kernels import local_pose_into

    f64 = np.float64
    c = np.ascontiguousarray
    lt, lr = frozen_t.copy(), frozen_r.copy()   # the pose's own dtype, the body bones' entries replaced
    local_pose_into(c(x, dtype=f64), c(q, dtype=f64), c(f.centre, dtype=f64), c(f.offset, dtype=f64),
                    c(model, dtype=f64), skeleton.order(), np.asarray(skeleton.parents, dtype=np.int64), f.body_of,
                    c(f.joint, dtype=np.int64), c(frozen_t, dtype=f64), c(frozen_r, dtype=f64), c(scale, dtype=f64),
                    lt, lr)
    return lt, lr


def constraints(f: Fit, bind_world: np.ndarray, index: np.ndarray):
    """The ragdoll's joints as `joints` entries would give them: per joint (kind, a, b,
    anchor_a, anchor_b, axis) with a and b the physics bodies (`index`, per fitted body);
    and its hinge and cone-twist limits, measured from the bind pose."""
    x, q = bodies_from_world(f, bind_world, np.eye(4))
    out, hinges, cones = [], [], []
    for k in np.flatnonzero(f.parent >= 0).tolist():
        p = f.parent[k]
        pj = bind_world[f.joint[k], :3, 3]
        ra = quat.rotate(quat.conj(q[k]), pj - x[k])
        rb = quat.rotate(quat.conj(q[p]), pj - x[p])
        kind = f.kinds[k]
        x_axis = bind_world[f.joint[k], :3, 0] / np.linalg.norm(bind_world[f.joint[k], :3, 0])
        if kind[0] == "hinge":
            out.append(("hinge", index[k], index[p], ra, rb,
                        quat.rotate(quat.conj(q[k]), x_axis), quat.rotate(quat.conj(q[p]), x_axis)))
            hinges.append((k, p, quat.rotate(quat.conj(q[p]), x_axis), np.radians(kind[1]), np.radians(kind[2])))
        else:
            out.append(("ball", index[k], index[p], ra, rb, None, None))
            cones.append((k, p, np.radians(kind[1]), np.radians(kind[2][0]), np.radians(kind[2][1])))
    return out, _hinges(hinges, q, index), _cones(cones, q, index)


def _hinges(specs: list, q: np.ndarray, index: np.ndarray) -> HingeLimits:
    a = np.array([s[0] for s in specs], dtype=int)
    b = np.array([s[1] for s in specs], dtype=int)
    return HingeLimits(index[a], index[b], np.array([s[2] for s in specs]).reshape(-1, 3),
                       relative(a, b, q).reshape(-1, 4), np.array([s[3] for s in specs]),
                       np.array([s[4] for s in specs]))


def _cones(specs: list, q: np.ndarray, index: np.ndarray) -> ConeTwistLimits:
    a = np.array([s[0] for s in specs], dtype=int)
    b = np.array([s[1] for s in specs], dtype=int)
    swing, lo, hi = (np.array([s[i] for s in specs]) for i in (2, 3, 4))
    lim = at_start(a, b, np.tile([0.0, 1.0, 0.0], (len(a), 1)), q, swing, lo, hi)
    lim.a, lim.b = index[a], index[b]
    return lim


def limit_error(hinges: HingeLimits | None, cones: ConeTwistLimits | None, q: np.ndarray) -> float:
    """The largest limit violation of a ragdoll (radians, 0 within every limit)."""
    from engine.physics.cone_twist import violation
    from engine.physics.limits import angles

    worst = 0.0
    if hinges is not None and len(hinges):
        theta = angles(hinges, q)
        worst = max(worst, float(np.max(np.maximum(theta - hinges.hi, hinges.lo - theta))))
    if cones is not None and len(cones):
        worst = max(worst, float(violation(cones, q).max()))
    return max(worst, 0.0)


__all__ = ["ConeTwistLimits", "bodies_from_world", "constraints", "limit_error", "local_pose_from_bodies"]
