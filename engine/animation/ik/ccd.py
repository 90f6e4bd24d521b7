"""Cyclic coordinate descent exactly as the seed's AnimationManager::SolveIK describes it.

For each joint in priority order, the target and the end effector are expressed in the
joint's parent space; the joint turns about vcurr x vdest by `damping` times the angle
between them (pre-multiplying its current rotation, i.e. a turn in the parent's frame);
a result beyond the joint's limit is slerped back to the limit. Cases the seed's
pseudo-code leaves open, and what happens:
- effector (or target) on the joint itself (distance < eps): the pass stops, as the
  seed's "stop" says (the end effector, last in the list, always stops it);
- vcurr . vdest outside [-1, 1] by rounding: clamped before acos;
- parallel vectors (|vcurr x vdest| ~ 0): nothing to turn, the joint is skipped;
  opposite vectors: the turn axis is any axis perpendicular to vcurr;
- the axis is normalised before it builds the quaternion.
"""

from __future__ import annotations

import math

from engine.animation.ik.chain import Chain, iterate
from engine.math import small as sm

EPS = 1e-6


def ccd_pass(chain: Chain, target: sm.Vec, damping: float) -> None:
    """One pass over the priority list (chain.positions must be current on entry, and
    are current on return). A turn of joint i moves only its descendants: the effector
    is carried along at once, the rest re-posed lazily when a later joint needs them.
    The vector algebra is written out on floats: this is the per-frame hot loop."""
    n = len(chain)
    ex, ey, ez = chain.positions[-1]
    tx, ty, tz = target
    offsets, rotations, rest, limits = chain.offsets, chain.rotations, chain.rest, chain.max_angle
    positions, world_rot = chain.positions, chain.world_rot
    dirty = n  # joints from here on have stale world positions or rotations
    for i in chain.priority:
        if i == n - 1:
            break  # the effector itself: vcurr is 0, the seed's stop (no need to re-pose for it)
        if dirty <= i:
            chain.forward(dirty, i + 1)
            dirty = i + 1
        if i == 0:
            (px, py, pz), (qx, qy, qz, qw) = chain.base_pos, chain.base_rot
        else:
            (px, py, pz), (qx, qy, qz, qw) = positions[i - 1], world_rot[i - 1]
        # the parent's rotation matrix R; parent space = R^T (world - parent position)
        xx, yy, zz, xy, xz, yz = qx * qx, qy * qy, qz * qz, qx * qy, qx * qz, qy * qz
        wx, wy, wz = qw * qx, qw * qy, qw * qz
        r00, r01, r02 = 1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)
        r10, r11, r12 = 2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)
        r20, r21, r22 = 2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)
        ax_, ay_, az_ = tx - px, ty - py, tz - pz
        bx_, by_, bz_ = ex - px, ey - py, ez - pz
        jx, jy, jz = offsets[i]
        # vdest = dest - joint, vcurr = end - joint, both in the parent's space
        dx = r00 * ax_ + r10 * ay_ + r20 * az_ - jx
        dy = r01 * ax_ + r11 * ay_ + r21 * az_ - jy
        dz = r02 * ax_ + r12 * ay_ + r22 * az_ - jz
        cx = r00 * bx_ + r10 * by_ + r20 * bz_ - jx
        cy = r01 * bx_ + r11 * by_ + r21 * bz_ - jy
        cz = r02 * bx_ + r12 * by_ + r22 * bz_ - jz
        lc = math.sqrt(cx * cx + cy * cy + cz * cz)
        ld = math.sqrt(dx * dx + dy * dy + dz * dz)
        if lc < EPS or ld < EPS:
            break
        cos = (cx * dx + cy * dy + cz * dz) / (lc * ld)
        cos = -1.0 if cos < -1.0 else (1.0 if cos > 1.0 else cos)
        kx, ky, kz = cy * dz - cz * dy, cz * dx - cx * dz, cx * dy - cy * dx
        s = math.sqrt(kx * kx + ky * ky + kz * kz)
        if s < 1e-12 * lc * ld:
            if cos > 0:
                continue
            kx, ky, kz = sm.cross((cx, cy, cz), (1.0, 0.0, 0.0) if abs(cx) < 0.9 * lc else (0.0, 1.0, 0.0))
            s = math.sqrt(kx * kx + ky * ky + kz * kz)
        kx, ky, kz = kx / s, ky / s, kz / s
        angle = damping * math.acos(cos)
        sh, ch = math.sin(0.5 * angle), math.cos(0.5 * angle)
        # new = turn * old, turn = (k sin(a/2), cos(a/2))
        ox, oy, oz, ow = rotations[i]
        ax, ay, az = kx * sh, ky * sh, kz * sh
        nx = ch * ox + ax * ow + ay * oz - az * oy
        ny = ch * oy - ax * oz + ay * ow + az * ox
        nz = ch * oz + ax * oy - ay * ox + az * ow
        nw = ch * ow - ax * ox - ay * oy - az * oz
        rx, ry, rz, rw = rest[i]
        d = nx * rx + ny * ry + nz * rz + nw * rw
        if math.acos(min(1.0, abs(d))) > limits[i]:  # past the limit: slerp back onto it
            new = chain.clamp(i, (nx, ny, nz, nw))
            rotations[i] = new
            # the effector turns about the joint by new * old^-1
            mx, my, mz = sm.rotate(sm.qmul(new, (-ox, -oy, -oz, ow)), (cx, cy, cz))
        else:
            rotations[i] = (nx, ny, nz, nw)
            # vcurr is perpendicular to the axis: Rodrigues' formula is two terms
            sa, ca = 2.0 * sh * ch, ch * ch - sh * sh
            mx = cx * ca + (ky * cz - kz * cy) * sa
            my = cy * ca + (kz * cx - kx * cz) * sa
            mz = cz * ca + (kx * cy - ky * cx) * sa
        mx, my, mz = mx + jx, my + jy, mz + jz
        ex = px + r00 * mx + r01 * my + r02 * mz
        ey = py + r10 * mx + r11 * my + r12 * mz
        ez = pz + r20 * mx + r21 * my + r22 * mz
        if i < dirty:
            dirty = i  # its own world rotation changed, and all below it
    if dirty < n:
        chain.forward(dirty)


def solve(chain: Chain, target: sm.Vec, passes: int, damping: float = 0.5, tolerance: float = 1e-4) -> int:
    """Up to `passes` CCD passes; returns the passes run."""
    return iterate(lambda c, t: ccd_pass(c, t, damping), chain, target, passes, tolerance)
