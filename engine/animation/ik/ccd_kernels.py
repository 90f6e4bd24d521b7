"""The compiled CCD loop (numba), one chain at a time over a batch of chains of one shape:
the algorithm `ccd.py` describes, on flat arrays the caller owns. Layouts:

- `joints` (n, 9), shared by the chains: each joint's offset in its parent's space (0:3),
  rest rotation (3:7), cos and sin of its half-angle limit (7, 8);
- `priority` (p,) int64: the visiting order (chain indices);
- `state` (B, n, 11), per chain and joint: local rotation (0:4), model-space position
  (4:7) and rotation (7:11) (the effector's own rotation unused);
- `frame` (B, 10), per chain: the base's position (0:3) and rotation (3:7), the target
  (7:10).

Quaternions are [x, y, z, w]. Everything is float64; numpy's error model (a division by
zero gives inf or NaN, as the numpy forms did)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

EPS2 = 1e-12   # (1e-6 m)^2: an effector or target this close to a joint stops the pass
OFFSET, REST, COS, SIN = 0, 3, 7, 8
ROT, POS, WROT = 0, 4, 7


@njit(cache=True, error_model="numpy", inline="always")
def _parent(st, fr, i):
    """Position and rotation of joint i's parent (the base for joint 0)."""
    if i == 0:
        return fr[0], fr[1], fr[2], fr[3], fr[4], fr[5], fr[6]
    p = st[i - 1]
    return p[POS], p[POS + 1], p[POS + 2], p[WROT], p[WROT + 1], p[WROT + 2], p[WROT + 3]


@njit(cache=True, error_model="numpy")
def forward(joints, st, fr, start, stop, turned) -> None:
    """Model-space positions and rotations of joints start .. stop - 1 of one chain
    (`turned`: joint `start` only turned, so its position is current already)."""
    n = joints.shape[0]
    if turned:
        _, _, _, x, y, z, w = _parent(st, fr, start)
        bx, by, bz, bw = st[start, 0], st[start, 1], st[start, 2], st[start, 3]
        st[start, WROT] = w * bx + x * bw + y * bz - z * by
        st[start, WROT + 1] = w * by - x * bz + y * bw + z * bx
        st[start, WROT + 2] = w * bz + x * by - y * bx + z * bw
        st[start, WROT + 3] = w * bw - x * bx - y * by - z * bz
        start += 1
    for i in range(start, stop):
        px, py, pz, x, y, z, w = _parent(st, fr, i)
        vx, vy, vz = joints[i, 0], joints[i, 1], joints[i, 2]
        tx, ty, tz = 2 * (y * vz - z * vy), 2 * (z * vx - x * vz), 2 * (x * vy - y * vx)
        st[i, POS] = px + vx + w * tx + y * tz - z * ty
        st[i, POS + 1] = py + vy + w * ty + z * tx - x * tz
        st[i, POS + 2] = pz + vz + w * tz + x * ty - y * tx
        if i == n - 1:
            break   # the end effector's own rotation moves nothing in the chain
        bx, by, bz, bw = st[i, 0], st[i, 1], st[i, 2], st[i, 3]
        st[i, WROT] = w * bx + x * bw + y * bz - z * by
        st[i, WROT + 1] = w * by - x * bz + y * bw + z * bx
        st[i, WROT + 2] = w * bz + x * by - y * bx + z * bw
        st[i, WROT + 3] = w * bw - x * bx - y * by - z * bz


@njit(cache=True, error_model="numpy", inline="always")
def _turn_axis(ax, ay, az, bx, by, bz, aa, ab, bb, damping, halvings):
    """The visit's turn: axis k (not normalised), |k|, sin and cos of the damped
    half-angle, whether the vectors are opposite, and whether there is anything to turn.
    The angle: tan(theta / 2) = |k| / (|a| |b| + a . b); with damping 2^-m (`halvings` m)
    its tangent is halved m times (tan(x / 2) = tan x / (1 + sqrt(1 + tan^2 x))), no
    trigonometry; otherwise half = damping atan2(|k|, a . b) / 2."""
    kx, ky, kz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    kk = kx * kx + ky * ky + kz * kz
    if kk > 1e-24 * aa * bb:
        s = math.sqrt(kk)
        if halvings < 0:
            half = 0.5 * damping * math.atan2(s, ab)
            return kx, ky, kz, s, math.sin(half), math.cos(half), False, True
        tan = s / (math.sqrt(aa * bb) + ab)
        for _ in range(halvings):
            tan = tan / (1.0 + math.sqrt(1.0 + tan * tan))
        ch = 1.0 / math.sqrt(1.0 + tan * tan)
        return kx, ky, kz, s, tan * ch, ch, False, True
    if ab > 0:
        return kx, ky, kz, 0.0, 0.0, 1.0, False, False   # parallel: nothing to turn
    if ax * ax < 0.81 * aa:   # any axis perpendicular to vcurr: x unless vcurr is close to it
        kx, ky, kz = 0.0, az, -ay
    else:
        kx, ky, kz = -az, 0.0, ax
    s = math.sqrt(kx * kx + ky * ky + kz * kz)
    half = 0.5 * damping * math.pi   # a half turn, damped
    return kx, ky, kz, s, math.sin(half), math.cos(half), True, True


@njit(cache=True, error_model="numpy")
def visit(joints, st, fr, i, ex, ey, ez, damping, halvings):
    """Turn joint i towards the target; the effector's new position, whether the joint
    was clamped to its limit, and whether the pass stops here (a vanishing vector)."""
    tx, ty, tz = fr[7], fr[8], fr[9]
    px, py, pz, qx, qy, qz, qw = _parent(st, fr, i)
    px, py, pz = st[i, POS], st[i, POS + 1], st[i, POS + 2]
    ax, ay, az = ex - px, ey - py, ez - pz   # vcurr (model space)
    bx, by, bz = tx - px, ty - py, tz - pz   # vdest
    aa, bb = ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz
    if aa < EPS2 or bb < EPS2:
        return ex, ey, ez, False, True, False
    ab = ax * bx + ay * by + az * bz
    kx, ky, kz, s, sh, ch, opposite, turns = _turn_axis(ax, ay, az, bx, by, bz, aa, ab, bb, damping, halvings)
    if not turns:
        return ex, ey, ez, False, False, False
    f = sh / s
    vx, vy, vz = kx * f, ky * f, kz * f   # the turn's vector part, model space
    # into the parent's space: rotated by the inverse of the parent's rotation
    sx, sy, sz = 2 * (qz * vy - qy * vz), 2 * (qx * vz - qz * vx), 2 * (qy * vx - qx * vy)
    ux = vx + qw * sx - qy * sz + qz * sy
    uy = vy + qw * sy - qz * sx + qx * sz
    uz = vz + qw * sz - qx * sy + qy * sx
    ox, oy, oz, ow = st[i, 0], st[i, 1], st[i, 2], st[i, 3]   # new = turn * current
    nx = ch * ox + ux * ow + uy * oz - uz * oy
    ny = ch * oy - ux * oz + uy * ow + uz * ox
    nz = ch * oz + ux * oy - uy * ox + uz * ow
    nw = ch * ow - ux * ox - uy * oy - uz * oz
    rx, ry, rz, rw = joints[i, REST], joints[i, REST + 1], joints[i, REST + 2], joints[i, REST + 3]
    cl = joints[i, COS]
    d = nx * rx + ny * ry + nz * rz + nw * rw
    if -cl < d < cl:
        ex, ey, ez = _slerp_back(joints, st, i, nx, ny, nz, nw, d, qx, qy, qz, qw, px, py, pz, ax, ay, az)
        return ex, ey, ez, True, False, True
    st[i, 0], st[i, 1], st[i, 2], st[i, 3] = nx, ny, nz, nw
    if opposite:   # vcurr turned by the turn (vx, vy, vz, ch)
        tx2, ty2, tz2 = 2 * (vy * az - vz * ay), 2 * (vz * ax - vx * az), 2 * (vx * ay - vy * ax)
        mx = ax + ch * tx2 + vy * tz2 - vz * ty2
        my = ay + ch * ty2 + vz * tx2 - vx * tz2
        mz = az + ch * tz2 + vx * ty2 - vy * tx2
    else:
        # vcurr turned about k = vcurr x vdest by 2 half: cos vcurr + sin (k x vcurr) / |k|,
        # and k x vcurr = vdest aa - vcurr ab
        g = 2.0 * ch * f
        al, be = 1.0 - 2.0 * sh * sh - ab * g, aa * g
        mx, my, mz = al * ax + be * bx, al * ay + be * by, al * az + be * bz
    return px + mx, py + my, pz + mz, False, False, True


@njit(cache=True, error_model="numpy", inline="always")
def _slerp_back(joints, st, i, nx, ny, nz, nw, d, qx, qy, qz, qw, px, py, pz, ax, ay, az):
    """A turn past joint i's limit, slerped back onto it (`chain.clamp_to_limit`, unit by
    construction); the joint's world rotation is kept, and the effector turns by
    (P new) W^-1, W the joint's old world rotation. Returns the effector."""
    cl, sl = joints[i, COS], joints[i, SIN]
    wb = sl / math.sqrt(1.0 - d * d)
    wa = cl - abs(d) * wb
    if d < 0:
        wb = -wb
    rx, ry, rz, rw = joints[i, REST], joints[i, REST + 1], joints[i, REST + 2], joints[i, REST + 3]
    nx, ny, nz, nw = wa * rx + wb * nx, wa * ry + wb * ny, wa * rz + wb * nz, wa * rw + wb * nw
    st[i, 0], st[i, 1], st[i, 2], st[i, 3] = nx, ny, nz, nw
    wx = qw * nx + qx * nw + qy * nz - qz * ny
    wy = qw * ny - qx * nz + qy * nw + qz * nx
    wz = qw * nz + qx * ny - qy * nx + qz * nw
    ww = qw * nw - qx * nx - qy * ny - qz * nz
    ox, oy, oz, ow = st[i, WROT], st[i, WROT + 1], st[i, WROT + 2], st[i, WROT + 3]
    st[i, WROT], st[i, WROT + 1], st[i, WROT + 2], st[i, WROT + 3] = wx, wy, wz, ww
    dx = -ww * ox + wx * ow - wy * oz + wz * oy
    dy = -ww * oy + wx * oz + wy * ow - wz * ox
    dz = -ww * oz - wx * oy + wy * ox + wz * ow
    dw = ww * ow + wx * ox + wy * oy + wz * oz
    sx, sy, sz = 2 * (dy * az - dz * ay), 2 * (dz * ax - dx * az), 2 * (dx * ay - dy * ax)
    return (px + ax + dw * sx + dy * sz - dz * sy, py + ay + dw * sy + dz * sx - dx * sz,
            pz + az + dw * sz + dx * sy - dy * sx)


@njit(cache=True, error_model="numpy")
def one_pass(joints, priority, st, fr, damping, halvings) -> None:
    """One pass over the priority list for one chain (positions current on entry and on
    return). A turn of joint i moves only its descendants: the effector is carried along
    at once, the rest re-posed lazily when a later joint needs them."""
    n = joints.shape[0]
    last = st[n - 1]
    ex, ey, ez = last[POS], last[POS + 1], last[POS + 2]
    dirty, turned = n, True   # from joint `dirty` on, world rotations are stale
    for i in priority:
        if i == n - 1:
            break   # the effector itself: vcurr is 0, the seed's stop
        if dirty <= i:
            forward(joints, st, fr, dirty if turned else dirty + 1, i + 1, turned)
            dirty = i + 1
        ex, ey, ez, clamped, stop, moved = visit(joints, st, fr, i, ex, ey, ez, damping, halvings)
        if stop:
            break
        if moved and i < dirty:
            dirty, turned = i, not clamped
    if dirty < n:   # the effector's own position: the one carried along
        forward(joints, st, fr, dirty if turned else dirty + 1, n - 1, turned)
        last[POS], last[POS + 1], last[POS + 2] = ex, ey, ez


@njit(cache=True, error_model="numpy")
def solve(joints, priority, state, frame, damping, passes, tolerance, pose_first) -> int:
    """Up to `passes` passes for every chain; a chain stops once its effector is within
    `tolerance` of its target (never, for tolerance <= 0). `pose_first`: forward
    kinematics of every chain before its first pass. Returns the most passes a chain ran."""
    n = joints.shape[0]
    most = 0
    halvings = -1   # damping 2^-m, m <= 8: the tangent halved m times
    m = -math.log2(damping)
    if m == math.floor(m) and m <= 8:
        halvings = int(m)
    tol2 = tolerance * tolerance
    for b in range(state.shape[0]):
        st, fr = state[b], frame[b]
        if pose_first:
            forward(joints, st, fr, 0, n, False)
        used = passes
        for k in range(passes):
            if tolerance > 0:
                dx, dy, dz = st[n - 1, POS] - fr[7], st[n - 1, POS + 1] - fr[8], st[n - 1, POS + 2] - fr[9]
                if dx * dx + dy * dy + dz * dz < tol2:
                    used = k
                    break
            one_pass(joints, priority, st, fr, damping, halvings)
        most = max(most, used)
    return most


def joints_table(offsets, rest, limits) -> np.ndarray:
    """The (n, 9) `joints` array from offsets (n, 3), rest rotations (n, 4) and half-angle
    limits (n,)."""
    limits = np.asarray(limits, dtype=np.float64)
    out = np.empty((len(limits), 9))
    out[:, OFFSET:OFFSET + 3] = offsets
    out[:, REST:REST + 4] = rest
    out[:, COS], out[:, SIN] = np.cos(limits), np.sin(limits)
    return out
