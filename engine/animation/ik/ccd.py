"""Cyclic coordinate descent as the seed's AnimationManager::SolveIK describes it.

For each joint in priority order, the joint turns about vcurr x vdest (vcurr: joint to
end effector, vdest: joint to target) by `damping` times the angle between them,
pre-multiplying its current rotation, i.e. a turn in the parent's frame; a result beyond
the joint's limit is slerped back to the limit (chain.py). The seed expresses both vectors
in the joint's parent space; the angle between them is the same in any frame and their
cross product turns with the frame, so both are measured in model space, where the
effector and the target already are, and only the turn's axis is carried into the
parent's space, where the turn is applied (tests/test_hw3.py checks the pass against the
seed's pseudo-code written out in parent space with matrices). Cases the pseudo-code
leaves open, and what happens:
- effector (or target) on the joint itself (distance < eps): the pass stops, as the
  seed's "stop" says (the end effector, last in the list, always stops it);
- acos of a dot product just outside [-1, 1] by rounding: the angle is taken as
  atan2(|vcurr x vdest|, vcurr . vdest) instead, the same angle, always defined, and
  accurate near 0 and pi where acos loses half its digits;
- parallel vectors (|vcurr x vdest| ~ 0): nothing to turn, the joint is skipped;
  opposite vectors: the turn axis is any axis perpendicular to vcurr;
- the axis is normalised before it builds the quaternion.
"""

from __future__ import annotations

import math

from engine.animation.ik.chain import Chain, iterate
from engine.math import small as sm

EPS = 1e-6
EPS2 = EPS * EPS


def ccd_pass(chain: Chain, target: sm.Vec, damping: float) -> None:
    """One pass over the priority list (chain.positions must be current on entry, and
    are current on return). A turn of joint i moves only its descendants: the effector
    is carried along at once (and left where it was carried: its forward-kinematics
    position to rounding, which solve() re-poses at its start), the rest re-posed lazily
    when a later joint needs them. The vector algebra is written out on floats: this is
    the per-frame hot loop."""
    n = len(chain)
    ex, ey, ez = chain.positions[-1]
    tx, ty, tz = target
    rotations, rest, cos_limit, sin_limit = chain.rotations, chain.rest, chain.cos_limit, chain.sin_limit
    positions, world_rot, base_rot, forward = chain.positions, chain.world_rot, chain.base_rot, chain.forward
    atan2, sin, cos, sqrt = math.atan2, math.sin, math.cos, math.sqrt
    half_damping = 0.5 * damping
    # from joint `dirty` on, world rotations are stale (its own current if not `turned`), and
    # positions after it
    dirty, turned = n, True
    for i in chain.priority:
        if i == n - 1:
            break  # the effector itself: vcurr is 0, the seed's stop (no need to re-pose for it)
        if dirty <= i:
            forward(dirty if turned else dirty + 1, i + 1, turned)
            dirty = i + 1
        px, py, pz = positions[i]
        ax, ay, az = ex - px, ey - py, ez - pz   # vcurr (model space, not normalised)
        bx, by, bz = tx - px, ty - py, tz - pz   # vdest
        aa, bb = ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz
        if aa < EPS2 or bb < EPS2:
            break
        ab = ax * bx + ay * by + az * bz
        kx, ky, kz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        kk = kx * kx + ky * ky + kz * kz
        if kk > 1e-24 * aa * bb:
            s = sqrt(kk)
            half = half_damping * atan2(s, ab)
            opposite = False
        else:
            if ab > 0:
                continue
            kx, ky, kz = sm.cross((ax, ay, az), (1.0, 0.0, 0.0) if ax * ax < 0.81 * aa else (0.0, 1.0, 0.0))
            s = sqrt(kx * kx + ky * ky + kz * kz)
            half = half_damping * math.pi   # a half turn, about an axis perpendicular to vcurr
            opposite = True
        sh, ch = sin(half), cos(half)
        f = sh / s
        vx, vy, vz = kx * f, ky * f, kz * f   # the turn's vector part, model space
        # into the parent's space: rotate by the inverse of the parent's rotation (-q)
        qx, qy, qz, qw = base_rot if i == 0 else world_rot[i - 1]
        sx, sy, sz = 2 * (qz * vy - qy * vz), 2 * (qx * vz - qz * vx), 2 * (qy * vx - qx * vy)
        ux = vx + qw * sx - qy * sz + qz * sy
        uy = vy + qw * sy - qz * sx + qx * sz
        uz = vz + qw * sz - qx * sy + qy * sx
        # tempRot = turn * currentRot
        ox, oy, oz, ow = rotations[i]
        nx = ch * ox + ux * ow + uy * oz - uz * oy
        ny = ch * oy - ux * oz + uy * ow + uz * ox
        nz = ch * oz + ux * oy - uy * ox + uz * ow
        nw = ch * ow - ux * ox - uy * oy - uz * oz
        rx, ry, rz, rw = rest[i]
        cl = cos_limit[i]
        d = nx * rx + ny * ry + nz * rz + nw * rw
        if -cl < d < cl:
            # past the limit: slerped back onto it (chain.clamp_to_limit, written out); the
            # effector turns by (P new) W^-1, W the joint's old world rotation
            wb = sin_limit[i] / sqrt(1.0 - d * d)
            wa = cl - abs(d) * wb
            if d < 0:
                wb = -wb
            # (unit by construction, as every turn * rotation is: no renormalising in the hot loop)
            nx, ny, nz, nw = wa * rx + wb * nx, wa * ry + wb * ny, wa * rz + wb * nz, wa * rw + wb * nw
            rotations[i] = (nx, ny, nz, nw)
            wx = qw * nx + qx * nw + qy * nz - qz * ny
            wy = qw * ny - qx * nz + qy * nw + qz * nx
            wz = qw * nz + qx * ny - qy * nx + qz * nw
            ww = qw * nw - qx * nx - qy * ny - qz * nz
            ox, oy, oz, ow = world_rot[i]
            world_rot[i] = (wx, wy, wz, ww)   # so the re-pose need not recompute it
            clamped = True
            dx = -ww * ox + wx * ow - wy * oz + wz * oy
            dy = -ww * oy + wx * oz + wy * ow - wz * ox
            dz = -ww * oz - wx * oy + wy * ox + wz * ow
            dw = ww * ow + wx * ox + wy * oy + wz * oz
            sx, sy, sz = 2 * (dy * az - dz * ay), 2 * (dz * ax - dx * az), 2 * (dx * ay - dy * ax)
            ex, ey, ez = (px + ax + dw * sx + dy * sz - dz * sy, py + ay + dw * sy + dz * sx - dx * sz,
                          pz + az + dw * sz + dx * sy - dy * sx)
        else:
            rotations[i] = (nx, ny, nz, nw)
            clamped = False
            if opposite:
                mx, my, mz = sm.rotate((vx, vy, vz, ch), (ax, ay, az))
            else:
                # vcurr turned about k = vcurr x vdest (perpendicular to it) by 2 * half:
                # cos(2 half) vcurr + sin(2 half) (k x vcurr) / |k|, and k x vcurr = vdest aa - vcurr ab
                g = 2.0 * ch * f
                al, be = 1.0 - 2.0 * sh * sh - ab * g, aa * g
                mx, my, mz = al * ax + be * bx, al * ay + be * by, al * az + be * bz
            ex, ey, ez = px + mx, py + my, pz + mz
        if i < dirty:
            dirty, turned = i, not clamped
    if dirty < n:   # the effector's own position: the one carried along
        forward(dirty if turned else dirty + 1, n - 1, turned)
        positions[-1] = (ex, ey, ez)


def solve(chain: Chain, target: sm.Vec, passes: int, damping: float = 0.5, tolerance: float = 1e-4) -> int:
    """Up to `passes` CCD passes; returns the passes run."""
    return iterate(lambda c, t: ccd_pass(c, t, damping), chain, target, passes, tolerance)
