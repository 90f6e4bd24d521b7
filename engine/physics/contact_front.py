"""A jointed world's contact stages before the solve, in one compiled call a sub-step
(numba, cached; imported with engine.physics.contacts, called for a jointed world with
limits: a ragdoll's): the bodies' rotation matrices (joint_kernels.rotations), the broadphase
(broadphase: bounds, the kept sweep), the floor's and the sphere and capsule pairs'
contacts (floor_contacts.with_round_pairs), the near limits' rows (cone_twist_kernel.
near_rows), the kept islands' link (islands.link) and the exact solve's pick
(exact_pick.pick). The same kernels in the same order, so the answers are theirs bit
for bit; a ragdoll's sub-step makes one call where it made seven, with a few dozen
numpy calls between them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.broadphase import bounds_into, kept_pairs
from engine.physics.cone_twist_kernel import near_rows
from engine.physics.exact_pick import pick
from engine.physics.floor_contacts import with_round_pairs
from engine.physics.islands import relink
from engine.physics.joint_kernels import rotations_into


@njit(cache=True)
def front(q, x, w, inv_mass, kind, half, radius, height, group, orders, skip_keys, grow, floor, margin, h_a, h_b,
          h_axis_b, h_rest, h_lo, h_hi, c_a, c_b, c_axis_a, c_axis_b, c_ref_a, c_ref_b, c_swing, c_lo, c_hi,
          lim_margin, reach, label, split, links, held, ja, jb):
    """Bodies q, x, w, inv_mass (N,) and their shapes (kind, half, radius, height, group);
    the broadphase's kept `orders` and skipped pair keys, its bounds grown by `grow`; the
    floor (where `floor`) and the contact `margin`; the hinge limits (h_*) and cone-twist
    limits (c_*) with their margin and `reach` (s); the kept islands (label, split,
    links); the jointed bodies `held` and the joints (ja, jb) the pick follows. Returns
    rot, done (False: a pair has a box, and the contacts are the floor's only), the
    contacts (a, b, point, normal, depth), the limit rows (a, b, axis, gap), whether the
    islands changed and their (label, split, links) (the ones given where they did
    not), and the pick (exact, ids, where, on)."""
    n = len(q)
    rot = np.empty((n, 3, 3))
    rotations_into(q, rot)
    lo, hi = np.empty((n, 3)), np.empty((n, 3))
    bounds_into(kind, half, radius, height, x, rot, grow, lo, hi)
    pairs = kept_pairs(orders, lo, hi, kind, inv_mass, group, skip_keys)
    done, ca, cb, point, normal, depth = with_round_pairs(floor, pairs, kind, half, radius, height, inv_mass, x, rot,
                                                          margin)
    qp, wp = np.empty((n + 1, 4)), np.zeros((n + 1, 3))   # the world padded last (bodies.pad_q, pad_zero)
    for i in range(n):   # plain loops: numba compiles slice assignments slowly
        for k in range(4):
            qp[i, k] = q[i, k]
        for k in range(3):
            wp[i, k] = w[i, k]
    qp[n, 0], qp[n, 1], qp[n, 2], qp[n, 3] = 0.0, 0.0, 0.0, 1.0
    la, lb, axis, gap = near_rows(h_a, h_b, h_axis_b, h_rest, h_lo, h_hi, c_a, c_b, c_axis_a, c_axis_b, c_ref_a,
                                  c_ref_b, c_swing, c_lo, c_hi, qp, lim_margin, wp, reach)
    linked = len(ca) > 0 or len(links) > 0   # islands.link: nothing linked before or now changes nothing
    if linked:
        moving = inv_mass > 0.0
        new_label, new_split, new_links = relink(ca, cb, moving, ~moving, label.copy(), split.copy(), links)
        linked = not (_same(new_label, label) and _same(new_split, split) and _same(new_links.ravel(), links.ravel()))
        if linked:   # else the kept arrays stand (handed back as they are: cheaper than three new ones)
            label, split, links = new_label, new_split, new_links
    exact, ids, where, on = pick(label, held, la, lb, ca, cb, ja, jb)
    return (rot, done, ca, cb, point, normal, depth, la, lb, axis, gap, linked, label, split, links, exact, ids,
            where, on)


@njit(cache=True)
def _same(a, b) -> bool:
    """Whether 1-D arrays a and b hold the same values."""
    if len(a) != len(b):
        return False
    for i in range(len(a)):
        if a[i] != b[i]:
            return False
    return True


@njit(cache=True)
def union(a, b):
    """np.unique(np.concatenate((a, b))) of two index arrays (the bodies the direct and the
    iterative islands touched), compiled: a microsecond, not four."""
    return np.unique(np.concatenate((a, b)))
