"""A ragdoll's joints and limits joining a running physics world (when it goes limp).

The joints are appended to the world's as a new `Joints` (so its band pattern is built
afresh on the next step, with the ragdoll's rows), the hinge limits to the world's
hinge limits and the cone-twist limits to its cone-twist limits; the bodies become
jointed (their contacts are solved exactly, alternating with the joints' projection).
"""

from __future__ import annotations

import numpy as np

from engine.physics import constraints as cons
from engine.physics.cone_twist import ConeTwistLimits
from engine.physics.limits import HingeLimits
from engine.physics.ragdoll_fit import Fit
from engine.physics.ragdoll_pose import constraints


def join(ps, f: Fit, bind: np.ndarray, index: np.ndarray) -> tuple[HingeLimits, ConeTwistLimits]:
    """Add the ragdoll's constraints to physics state `ps` (engine.builtins.physics), its
    bodies `index` (per fitted body); returns its own hinge and cone-twist limits."""
    specs, hinges, cones = constraints(f, bind, index)
    kind, a, b, ra, rb, rb2 = [], [], [], [], [], []
    for typ, ia, ib, anchor_a, anchor_b, axis_a, axis_b in specs:
        kind.append(cons.BALL)
        a.append(ia)
        b.append(ib)
        ra.append(anchor_a)
        rb.append(anchor_b)
        rb2.append(np.zeros(3))
        if typ == "hinge":   # a's axis kept perpendicular to two axes across b's
            p1 = np.cross(axis_b, [1.0, 0.0, 0.0] if abs(axis_b[0]) < 0.9 else [0.0, 1.0, 0.0])
            p1 /= np.linalg.norm(p1)
            kind.append(cons.ALIGN)
            a.append(ia)
            b.append(ib)
            ra.append(axis_a / np.linalg.norm(axis_a))
            rb.append(p1)
            rb2.append(np.cross(axis_b, p1))
    j = ps.joints
    def vecs(old, new):
        return np.concatenate([old, np.reshape(new, (-1, 3))])

    ps.joints = cons.Joints(np.concatenate([j.kind, kind]).astype(int), np.concatenate([j.a, a]).astype(int),
                            np.concatenate([j.b, b]).astype(int), vecs(j.ra, ra), vecs(j.rb, rb),
                            np.concatenate([j.length, np.zeros(len(a))]), vecs(j.rb2, rb2))
    ps.jointed[index] = True
    ps.couple_joints = True
    ps.limits = _concat(ps.limits, hinges)
    ps.cone_limits = _concat(ps.cone_limits, cones)
    if ps.colliders is not None:
        ps.colliders.cache.pop("warm", None)
    return hinges, cones


def _concat(old, new):
    """Two limit sets of one kind as one (the arrays end to end)."""
    if old is None or not len(old):
        return new
    fields = list(type(new).__dataclass_fields__)
    return type(new)(*(np.concatenate([getattr(old, k), getattr(new, k)]) for k in fields))


def damp(b, child: np.ndarray, parent: np.ndarray, share: float) -> None:
    """Take `share` of each joint's relative spin w_child - w_parent away, one joint after
    the other, by equal and opposite angular impulses (momentum kept, energy only lost)."""
    inv = b.inv_inertia_world()
    for c, p in zip(child.tolist(), parent.tolist(), strict=True):
        rel = b.w[c] - b.w[p]
        impulse = np.linalg.solve(inv[c] + inv[p] + 1e-12 * np.eye(3), -share * rel)
        b.w[c] += inv[c] @ impulse
        b.w[p] -= inv[p] @ impulse
