"""CCD for many independent chains of one shape at once: the same steps as `ccd.py`
(parent-space vectors, damped turn, slerp back to the limit), written on component
arrays (x, y, z, w each a length-B array) so every operation is one cheap numpy call
over all chains, with the priority list the only Python loop. engine.math.small's
quaternion product and rotation are plain arithmetic, so they serve here on tuples of
arrays as they do on tuples of floats.

Inputs: offsets (n, 3) and rest (n, 4) shared by all chains; rotations (B, n, 4), base
positions (B, 3) and rotations (B, 4), targets (B, 3). A chain whose vectors degenerate
(effector or target on the joint) turns by zero where the scalar version stops.
"""

from __future__ import annotations

import numpy as np

from engine.math.small import qmul as _qmul
from engine.math.small import rotate as _rotate

EPS = 1e-6


class _Chains:
    """Component arrays of B chains: local rotations and world positions / rotations;
    joints from `dirty` on have stale world values (re-posed when a visit needs them)."""

    def __init__(self, offsets, rotations, base_pos, base_rot):
        self.offsets = [tuple(float(c) for c in o) for o in offsets]
        self.rot = [tuple(rotations[:, i, k].copy() for k in range(4)) for i in range(rotations.shape[1])]
        self.base = (tuple(base_pos[:, k] for k in range(3)), tuple(base_rot[:, k] for k in range(4)))
        n = rotations.shape[1]
        self.pos: list = [None] * n
        self.wrot: list = [None] * n
        self.forward(0, n)
        self.dirty = n

    def parent(self, i):
        return self.base if i == 0 else (self.pos[i - 1], self.wrot[i - 1])

    def forward(self, start, stop):
        for i in range(start, stop):
            pp, pr = self.parent(i)
            r = _rotate(pr, self.offsets[i])
            self.pos[i] = (pp[0] + r[0], pp[1] + r[1], pp[2] + r[2])
            self.wrot[i] = _qmul(pr, self.rot[i])


def _clamp(q, rest, limit):
    """q, or where it is past the limit, slerped back onto it (no work where none is)."""
    rx, ry, rz, rw = (float(c) for c in rest)
    d = q[0] * rx + q[1] * ry + q[2] * rz + q[3] * rw
    c = np.arccos(np.minimum(np.abs(d), 1.0))
    past = c > limit
    if not past.any():
        return q, False
    sign = np.where(d < 0, -1.0, 1.0)
    frac = np.where(past, limit / np.maximum(c, 1e-12), 1.0)
    # slerp(rest, sign q, frac); frac = 1 leaves q as it is
    s = np.sin(c)
    small = s < 1e-9
    inv = 1.0 / np.where(small, 1.0, s)
    wa = np.where(small, 1.0 - frac, np.sin((1.0 - frac) * c) * inv)
    wb = np.where(small, frac, np.sin(frac * c) * inv) * sign
    out = (wa * rx + wb * q[0], wa * ry + wb * q[1], wa * rz + wb * q[2], wa * rw + wb * q[3])
    norm = 1.0 / np.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3])
    return tuple(x * norm for x in out), True


def ccd_pass(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping):
    """One pass for every chain; `rotations` is updated in place; returns the (B, 3)
    effector positions."""
    return solve(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping, 1)


def solve(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping, passes):
    """`passes` CCD passes for every chain (the component arrays built once for all of
    them); `rotations` is updated in place; returns the (B, 3) effector positions."""
    n = rotations.shape[1]
    ch = _Chains(offsets, rotations, base_pos, base_rot)
    ex, ey, ez = ch.pos[-1]
    tx, ty, tz = targets[:, 0], targets[:, 1], targets[:, 2]
    limits = [float(v) for v in limits]
    for _ in range(passes):
        ex, ey, ez = _pass(ch, rest, limits, priority, (ex, ey, ez), (tx, ty, tz), damping)
    for i in range(n):
        rotations[:, i] = np.stack(ch.rot[i], axis=-1)
    return np.stack([ex, ey, ez], axis=-1)


def _pass(ch: _Chains, rest, limits, priority, effector, target, damping):
    n = len(ch.rot)
    ex, ey, ez = effector
    tx, ty, tz = target
    for i in priority:
        if i == n - 1:
            break  # the effector itself: nothing to turn (the scalar pass stops here too)
        if ch.dirty <= i:
            ch.forward(ch.dirty, i + 1)
            ch.dirty = i + 1
        (px, py, pz), (qx, qy, qz, qw) = ch.parent(i)
        xx, yy, zz, xy, xz, yz = qx * qx, qy * qy, qz * qz, qx * qy, qx * qz, qy * qz
        wx, wy, wz = qw * qx, qw * qy, qw * qz
        r00, r01, r02 = 1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)
        r10, r11, r12 = 2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)
        r20, r21, r22 = 2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)
        ax_, ay_, az_ = tx - px, ty - py, tz - pz
        bx_, by_, bz_ = ex - px, ey - py, ez - pz
        jx, jy, jz = ch.offsets[i]
        dx = r00 * ax_ + r10 * ay_ + r20 * az_ - jx
        dy = r01 * ax_ + r11 * ay_ + r21 * az_ - jy
        dz = r02 * ax_ + r12 * ay_ + r22 * az_ - jz
        cx = r00 * bx_ + r10 * by_ + r20 * bz_ - jx
        cy = r01 * bx_ + r11 * by_ + r21 * bz_ - jy
        cz = r02 * bx_ + r12 * by_ + r22 * bz_ - jz
        lc2 = cx * cx + cy * cy + cz * cz
        ld2 = dx * dx + dy * dy + dz * dz
        ok = (lc2 > EPS * EPS) & (ld2 > EPS * EPS)
        denom = np.sqrt(np.where(ok, lc2 * ld2, 1.0))
        cos = np.clip((cx * dx + cy * dy + cz * dz) / denom, -1.0, 1.0)
        kx, ky, kz = cy * dz - cz * dy, cz * dx - cx * dz, cx * dy - cy * dx
        s = np.sqrt(kx * kx + ky * ky + kz * kz)
        turnable = ok & (s > 1e-12 * denom)
        half = np.where(turnable, 0.5 * damping * np.arccos(cos), 0.0)
        sh, chh = np.sin(half), np.cos(half)
        f = sh / np.where(turnable, s, 1.0)
        kx, ky, kz = kx * f, ky * f, kz * f        # the turn's vector part (axis sin(a/2))
        old = ch.rot[i]
        new, clamped = _clamp(_qmul((kx, ky, kz, chh), old), rest[i], limits[i])
        ch.rot[i] = new
        if clamped:   # the effector turns about the joint by new * old^-1
            mx, my, mz = _rotate(_qmul(new, (-old[0], -old[1], -old[2], old[3])), (cx, cy, cz))
        else:         # vcurr is perpendicular to the axis: Rodrigues' formula is two terms
            ca = chh * chh - sh * sh
            two = 2.0 * chh
            mx = cx * ca + (ky * cz - kz * cy) * two
            my = cy * ca + (kz * cx - kx * cz) * two
            mz = cz * ca + (kx * cy - ky * cx) * two
        mx, my, mz = mx + jx, my + jy, mz + jz
        ex = px + r00 * mx + r01 * my + r02 * mz
        ey = py + r10 * mx + r11 * my + r12 * mz
        ez = pz + r20 * mx + r21 * my + r22 * mz
        ch.dirty = min(ch.dirty, i)
    return ex, ey, ez
