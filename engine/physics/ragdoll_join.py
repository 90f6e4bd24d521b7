"""A ragdoll's joints and limits joining a running physics world (when it goes limp).

The joints are appended to the world's as a new `Joints` (so its band pattern is built
afresh on the next step, with the ragdoll's rows), the hinge limits to the world's
hinge limits and the cone-twist limits to its cone-twist limits; the bodies become
jointed (their contacts are solved exactly, alternating with the joints' projection). The
whole set is one joint id in the physics resource's owners, so `remove_joint` and body
removal treat it like any other joint.
"""

from __future__ import annotations

import numpy as np

from engine.physics import constraints as cons
from engine.physics.cone_twist import ConeTwistLimits
from engine.physics.limits import HingeLimits, concat_limits
from engine.physics.ragdoll_fit import Fit
from engine.physics.ragdoll_pose import constraints


def join(ps, f: Fit, bind: np.ndarray, index: np.ndarray) -> int:
    """Add the ragdoll's constraints to physics state `ps` (engine.builtins.physics), its
    bodies `index` (per fitted body); returns the joint id they share."""
    specs, hinges, cones = constraints(f, bind, index)
    rows = [r for typ, ia, ib, anchor_a, anchor_b, axis_a, axis_b in specs
            for r in cons.joint_rows(typ, ia, ib, anchor_a, anchor_b, axis_a, axis_b, 0.0)]
    ps.joints = cons.concat(ps.joints, cons.from_rows(rows, ps.bodies.x, ps.bodies.q))
    ps.jointed[index] = True
    ps.limits = concat_limits(ps.limits, hinges)
    ps.cone_limits = concat_limits(ps.cone_limits, cones)
    k = _own(ps.owners, len(rows), len(hinges), len(cones))
    if ps.colliders is not None:
        ps.colliders.cache.pop("warm", None)
        ps.colliders.cache.pop("coupled", None)
    return k


def damp(b, child: np.ndarray, parent: np.ndarray, share: float) -> None:
    """Take `share` of each joint's relative spin w_child - w_parent away, one joint after
    the other, by equal and opposite angular impulses (momentum kept, energy only lost;
    compiled, the world inverse inertias with it: engine.physics.ragdoll_kernels.damp_bodies)."""
    from engine.physics.ragdoll_kernels import damp_bodies

    f = np.ascontiguousarray
    damp_bodies(b.w, f(b.q, dtype=np.float64), f(b.inv_mass, dtype=np.float64), f(b.inertia, dtype=np.float64),
                f(child, dtype=np.int64), f(parent, dtype=np.int64), float(share))


class RagdollJoints:
    """What a ragdoll's joint id stands for in the physics resource's joints: the whole
    set, removed together by `remove_joint(app, id)`; never a duplicate of a spec."""

    type = "ragdoll"


def _own(own, rows: int, hinges: int, cones: int) -> int:
    """One joint id for the ragdoll's rows, hinge limits and cone-twist limits, so adding,
    removing and body removal (engine.builtins.physics_joints) see them like any other."""
    k = own.next
    own.next += 1
    own.specs[k] = RagdollJoints()
    own.joints = np.append(own.joints, np.full(rows, k))
    own.limits = np.append(own.limits, np.full(hinges, k))
    own.cones = np.append(own.cones, np.full(cones, k))
    return k


def limits_of_joint(ps, k: int) -> tuple[HingeLimits, ConeTwistLimits | None]:
    """Joint id k's hinge and cone-twist limits as they are now in `ps` (their bodies
    renumbered by any removal since)."""
    own = ps.owners

    def part(lim, mask):
        if lim is None:
            return None
        return type(lim)(*(getattr(lim, f)[mask] for f in type(lim).__dataclass_fields__))

    return part(ps.limits, own.limits == k), part(ps.cone_limits, own.cones == k)
