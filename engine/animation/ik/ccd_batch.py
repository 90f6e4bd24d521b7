"""CCD for many independent chains of one shape at once: the same steps as `ccd.py`
(parent-space vectors, damped turn, slerp back to the limit), each one numpy call over
every chain, with the priority list the only Python loop.

Arrays: offsets (n, 3) shared; rest (n, 4) shared; rotations (B, n, 4); base position
(B, 3) and rotation (B, 4); targets (B, 3). Chains whose effector is already within the
tolerance, or whose vectors degenerate, simply turn by zero.
"""

from __future__ import annotations

import numpy as np

from engine.math import quat

EPS = 1e-6


def forward(offsets, rotations, base_pos, base_rot, pos=None, rot=None, start: int = 0, stop: int | None = None):
    """(B, n, 3) positions and (B, n, 4) world rotations of every chain (joints start ..
    stop - 1 recomputed in place when `pos` and `rot` are given)."""
    b, n, _ = rotations.shape
    if pos is None:
        pos, rot = np.empty((b, n, 3)), np.empty((b, n, 4))
    for i in range(start, n if stop is None else stop):
        pp, pr = (base_pos, base_rot) if i == 0 else (pos[:, i - 1], rot[:, i - 1])
        pos[:, i] = pp + quat.rotate(pr, offsets[i])
        rot[:, i] = quat.mul(pr, rotations[:, i])
    return pos, rot


def clamp(q: np.ndarray, rest: np.ndarray, limit: float) -> np.ndarray:
    """Slerp rotations q back onto the half-angle limit from `rest` where they exceed it."""
    d = np.sum(q * rest, axis=-1)
    q = np.where(d[:, None] < 0, -q, q)
    c = np.arccos(np.minimum(np.abs(d), 1.0))
    over = c > limit
    if not np.any(over):
        return q
    frac = np.where(over, limit / np.maximum(c, 1e-12), 1.0)
    return np.where(over[:, None], quat.slerp(np.broadcast_to(rest, q.shape), q, frac), q)


def ccd_pass(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping):
    """One pass for every chain; `rotations` is updated in place; returns the effectors."""
    n = rotations.shape[1]
    pos, rot = forward(offsets, rotations, base_pos, base_rot)
    effector = pos[:, -1].copy()
    dirty = n
    for i in priority:
        if dirty <= i:  # an ancestor of i turned this pass: re-pose down to i
            forward(offsets, rotations, base_pos, base_rot, pos, rot, dirty, i + 1)
            dirty = i + 1
        pp, pr = (base_pos, base_rot) if i == 0 else (pos[:, i - 1], rot[:, i - 1])
        inv = quat.conj(pr)
        joint = offsets[i]
        vdest = quat.rotate(inv, targets - pp) - joint
        vcurr = quat.rotate(inv, effector - pp) - joint
        lc = np.linalg.norm(vcurr, axis=-1)
        ld = np.linalg.norm(vdest, axis=-1)
        ok = (lc > EPS) & (ld > EPS)
        denom = np.where(ok, lc * ld, 1.0)
        cos = np.clip(np.sum(vcurr * vdest, axis=-1) / denom, -1.0, 1.0)
        axis = np.cross(vcurr, vdest)
        s = np.linalg.norm(axis, axis=-1)
        turnable = ok & (s > 1e-12 * denom)
        axis = axis / np.where(turnable, s, 1.0)[:, None]
        half = np.where(turnable, 0.5 * damping * np.arccos(cos), 0.0)
        turn = np.concatenate([axis * np.sin(half)[:, None], np.cos(half)[:, None]], axis=-1)
        old = rotations[:, i].copy()
        new = clamp(quat.normalize(quat.mul(turn, old)), rest[i], limits[i])
        rotations[:, i] = new
        moved = quat.rotate(quat.mul(new, quat.conj(old)), vcurr) + joint
        effector = pp + quat.rotate(pr, moved)
        dirty = min(dirty, i)
    return effector
