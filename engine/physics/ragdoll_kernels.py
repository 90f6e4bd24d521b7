"""A ragdoll's per-frame loops compiled (numba, cached; imported only by a scene with a
ragdoll): the joints' spin damping, joint after joint, the skeleton's local pose from the
bodies, and the bones' matrices to quaternions (unit_quats). At 17 bodies numpy's cost
per call was the whole bill (some sixteen 3x3 solves and a 4x4 inverse per body a frame),
so these are plain loops. The
rotation matrices come from engine.physics.joint_kernels.rotations_into, the one builder
the compiled physics uses."""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.math.small_kernels import qconj, qmul
from engine.physics.joint_kernels import inverse_inertia, rotations_into

REGULARISE = 1e-12   # added to the joints' effective inverse inertia: a pair of fixed bodies stays solvable


@njit(cache=True)
def inverse3(m, out):
    """out (3, 3) = m^-1 by the adjugate over the determinant (m (3, 3), invertible)."""
    c00 = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    c01 = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    c02 = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    inv_det = 1.0 / (m[0, 0] * c00 + m[0, 1] * c01 + m[0, 2] * c02)
    out[0, 0], out[1, 0], out[2, 0] = c00 * inv_det, c01 * inv_det, c02 * inv_det
    out[0, 1] = (m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]) * inv_det
    out[0, 2] = (m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]) * inv_det
    out[1, 1] = (m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]) * inv_det
    out[1, 2] = (m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]) * inv_det
    out[2, 1] = (m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]) * inv_det
    out[2, 2] = (m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]) * inv_det


@njit(cache=True)
def damp(w, inv, child, parent, share):
    """Each joint (child[j], parent[j]) in turn loses `share` of its relative spin
    w_c - w_p: the angular impulse J = -(I_c^-1 + I_p^-1)^-1 share (w_c - w_p), +J on the
    child, -J on the parent (inv (N, 3, 3): world inverse inertias)."""
    a = np.empty((3, 3))
    a_inv = np.empty((3, 3))
    rel = np.empty(3)
    imp = np.empty(3)
    for j in range(child.shape[0]):
        c, p = child[j], parent[j]
        for r in range(3):
            rel[r] = -share * (w[c, r] - w[p, r])
            for s in range(3):
                a[r, s] = inv[c, r, s] + inv[p, r, s]
            a[r, r] += REGULARISE
        inverse3(a, a_inv)
        for r in range(3):
            imp[r] = a_inv[r, 0] * rel[0] + a_inv[r, 1] * rel[1] + a_inv[r, 2] * rel[2]
        for r in range(3):
            w[c, r] += inv[c, r, 0] * imp[0] + inv[c, r, 1] * imp[1] + inv[c, r, 2] * imp[2]
            w[p, r] -= inv[p, r, 0] * imp[0] + inv[p, r, 1] * imp[1] + inv[p, r, 2] * imp[2]


@njit(cache=True)
def damp_bodies(w, q, inv_mass, inertia, child, parent, share):
    """`damp` with the bodies' world inverse inertias made first (joint_kernels.
    inverse_inertia of the rotations of q): one call a limp frame, not three."""
    r = np.empty((q.shape[0], 3, 3))
    rotations_into(q, r)
    damp(w, inverse_inertia(r, inv_mass, inertia), child, parent, share)


@njit(cache=True)
def bone_frames(x, q, centre, offset, model, out):
    """out (K, 3, 4): each body's bone in model space. The bone turns by q_k o_k* and sits
    at x_k - R(q_k o_k*) c_k in the world; model^-1 (rigid or not) brings both in."""
    k_bodies = x.shape[0]
    qj = np.empty((k_bodies, 4))
    for k in range(k_bodies):
        a = qmul((q[k, 0], q[k, 1], q[k, 2], q[k, 3]),
                 qconj((offset[k, 0], offset[k, 1], offset[k, 2], offset[k, 3])))
        norm = np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3])
        for e in range(4):
            qj[k, e] = a[e] / norm
    rq = np.empty((k_bodies, 3, 3))
    rotations_into(qj, rq)
    m_inv = np.empty((3, 3))
    inverse3(model[:3, :3], m_inv)
    pj = np.empty(3)
    for k in range(k_bodies):
        for r in range(3):
            pj[r] = x[k, r] - model[r, 3] - (rq[k, r, 0] * centre[k, 0] + rq[k, r, 1] * centre[k, 1]
                                             + rq[k, r, 2] * centre[k, 2])
        for r in range(3):
            for s in range(3):
                out[k, r, s] = m_inv[r, 0] * rq[k, 0, s] + m_inv[r, 1] * rq[k, 1, s] + m_inv[r, 2] * rq[k, 2, s]
            out[k, r, 3] = m_inv[r, 0] * pj[0] + m_inv[r, 1] * pj[1] + m_inv[r, 2] * pj[2]


@njit(cache=True)
def local_pose(x, q, centre, offset, model, order, parents, body_of, frozen_t, frozen_r, scale, out_t, out_m):
    """The body bones' local transforms: out_t (K, 3) their translations and out_m (K, 3,
    3) their rotations (the local scale divided out). `order` visits every skeleton node
    after its parent: a body's bone is where its body puts it (bone_frames), a node with
    no body (body_of[n] < 0) rides on its parent at its frozen local transform; each body
    bone's local transform is its parent's world inverse times its own."""
    n = parents.shape[0]
    bones = np.empty((x.shape[0], 3, 4))
    bone_frames(x, q, centre, offset, model, bones)
    rf = np.empty((n, 3, 3))
    rotations_into(frozen_r, rf)
    world = np.empty((n, 3, 4))
    for node in order:
        k, p = body_of[node], parents[node]
        out = world[node]
        if k >= 0:
            for r in range(3):   # element by element: numba compiles slice assignments slowly
                for s in range(4):
                    out[r, s] = bones[k, r, s]
        elif p < 0:
            for r in range(3):
                for s in range(3):
                    out[r, s] = rf[node, r, s] * scale[node, s]
                out[r, 3] = frozen_t[node, r]
        else:
            par = world[p]
            for r in range(3):
                for s in range(3):
                    out[r, s] = (par[r, 0] * rf[node, 0, s] + par[r, 1] * rf[node, 1, s]
                                 + par[r, 2] * rf[node, 2, s]) * scale[node, s]
                out[r, 3] = (par[r, 0] * frozen_t[node, 0] + par[r, 1] * frozen_t[node, 1]
                             + par[r, 2] * frozen_t[node, 2] + par[r, 3])
    _locals(order, parents, body_of, world, scale, out_t, out_m)


@njit(cache=True)
def local_pose_into(x, q, centre, offset, model, order, parents, body_of, joint, frozen_t, frozen_r, scale, lt, lr):
    """local_pose, then unit_quats of its rotations, written into the local pose (lt, lr)
    (N, 3 / 4, any float dtype) at the body bones' nodes `joint` (K,): one call for
    ragdoll_pose.local_pose_from_bodies where it made two and two numpy scatters."""
    k = x.shape[0]
    out_t, out_m = np.empty((k, 3)), np.empty((k, 3, 3))
    local_pose(x, q, centre, offset, model, order, parents, body_of, frozen_t, frozen_r, scale, out_t, out_m)
    qr = np.empty((k, 4))
    unit_quats(out_m, qr)
    for b in range(k):
        node = joint[b]
        for e in range(3):
            lt[node, e] = out_t[b, e]
        for e in range(4):
            lr[node, e] = qr[b, e]


@njit(cache=True)
def _locals(order, parents, body_of, world, scale, out_t, out_m):
    """Each body bone's local transform parent^-1 own (world (N, 3, 4), a root's parent
    the identity), its columns divided by the local scale."""
    p_inv = np.empty((3, 3))
    d = np.empty(3)
    for node in order:
        k, p = body_of[node], parents[node]
        if k < 0:
            continue
        own = world[node]
        if p < 0:
            for r in range(3):
                for s in range(3):
                    p_inv[r, s] = 1.0 if r == s else 0.0
                d[r] = own[r, 3]
        else:
            inverse3(world[p, :, :3], p_inv)
            for r in range(3):
                d[r] = own[r, 3] - world[p, r, 3]
        for r in range(3):
            out_t[k, r] = p_inv[r, 0] * d[0] + p_inv[r, 1] * d[1] + p_inv[r, 2] * d[2]
            for s in range(3):
                out_m[k, r, s] = (p_inv[r, 0] * own[0, s] + p_inv[r, 1] * own[1, s]
                                  + p_inv[r, 2] * own[2, s]) / scale[node, s]


@njit(cache=True)
def unit_quats(m, out):
    """out (K, 4) = quat.normalize(quat.from_matrix(m)) for rotation matrices m (K, 3, 3),
    the same operations in the same order (Shepperd's method, its case the largest of the
    diagonal and the trace, the first on a tie; then normalised twice), bit for bit: a
    ragdoll's two calls a frame cost numpy some sixty calls."""
    q = np.empty(4)
    terms = np.empty(6)
    for k in range(m.shape[0]):
        a = m[k]
        trace = a[0, 0] + a[1, 1] + a[2, 2]
        case, best = 0, a[0, 0]
        for e, value in ((1, a[1, 1]), (2, a[2, 2]), (3, trace)):
            if value > best:
                case, best = e, value
        if case == 0:
            t = 1.0 + a[0, 0] - a[1, 1] - a[2, 2]
        elif case == 1:
            t = 1.0 + a[1, 1] - a[0, 0] - a[2, 2]
        elif case == 2:
            t = 1.0 + a[2, 2] - a[0, 0] - a[1, 1]
        else:
            t = 1.0 + trace
        r = np.sqrt(t) * 2
        terms[0], terms[1], terms[2] = a[2, 1] - a[1, 2], a[0, 2] - a[2, 0], a[1, 0] - a[0, 1]
        terms[3], terms[4], terms[5] = a[0, 1] + a[1, 0], a[0, 2] + a[2, 0], a[1, 2] + a[2, 1]
        for e in range(4):
            q[e] = terms[_SHEPPERD[case, e]] / r
        q[case] = 0.25 * r
        for _ in range(2):
            norm = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
            for e in range(4):
                q[e] = q[e] / norm
        for e in range(4):
            out[k, e] = q[e]


_SHEPPERD = np.array([[0, 3, 4, 0], [3, 0, 5, 1], [4, 5, 0, 2], [0, 1, 2, 0]])   # quat.from_matrix's table
