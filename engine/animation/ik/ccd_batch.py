"""CCD for many independent chains of one shape at once: the same steps as `ccd.py`
(parent-space vectors, damped turn, slerp back to the limit), on stacked arrays with the
chains along the last axis (vectors (3, B), quaternions (4, B), matrices (3, 3, B)), so
each step is one numpy call over every chain and every component; the priority list is
the only Python loop.

Inputs: offsets (n, 3) and rest (n, 4) shared by all chains; rotations (B, n, 4), base
positions (B, 3) and rotations (B, 4), targets (B, 3). A chain whose vectors degenerate
(effector or target on the joint) turns by zero where the scalar version stops.
"""

from __future__ import annotations

import numpy as np

from engine.math.quat import _L_IDX, _L_SIGN, _R_BASIS

EPS = 1e-6
_SIGN = _L_SIGN[:, :, None]
_BASIS_T = np.ascontiguousarray(_R_BASIS.T)      # (9, 16)
_NEXT, _PREV = np.array([1, 2, 0]), np.array([2, 0, 1])


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products a * b of (4, B) quaternions."""
    return np.einsum("ijb,jb->ib", a[_L_IDX] * _SIGN, b)


def _matrix(q: np.ndarray) -> np.ndarray:
    """(3, 3, B) rotation matrices of (4, B) unit quaternions."""
    outer = (q[:, None, :] * q[None, :, :]).reshape(16, -1)
    return (_BASIS_T @ outer).reshape(3, 3, -1)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[_NEXT] * b[_PREV] - a[_PREV] * b[_NEXT]


class _Chains:
    """B chains: local rotations, world positions, rotations and rotation matrices;
    joints from `dirty` on have stale world values (re-posed when a visit needs them)."""

    def __init__(self, offsets, rotations, base_pos, base_rot):
        n = rotations.shape[1]
        self.offsets = [np.asarray(o, dtype=float)[:, None] for o in offsets]     # (3, 1) each
        self.rot = [np.ascontiguousarray(rotations[:, i].T) for i in range(n)]   # (4, B) each
        base_rot = np.ascontiguousarray(base_rot.T)
        self.base = (np.ascontiguousarray(base_pos.T), base_rot, _matrix(base_rot))
        self.pos: list = [None] * n
        self.wrot: list = [None] * n
        self.mat: list = [None] * n
        self.forward(0, n)
        self.dirty = n

    def parent(self, i):
        """Position (3, B), rotation (4, B) and matrix (3, 3, B) of joint i's parent."""
        return self.base if i == 0 else (self.pos[i - 1], self.wrot[i - 1], self.mat[i - 1])

    def forward(self, start, stop):
        for i in range(start, stop):
            pp, pr, pm = self.parent(i)
            self.pos[i] = pp + np.einsum("ijb,jb->ib", pm, np.broadcast_to(self.offsets[i], pp.shape))
            self.wrot[i] = _qmul(pr, self.rot[i])
            self.mat[i] = _matrix(self.wrot[i])


def _clamp(q: np.ndarray, rest: np.ndarray, limit: float):
    """q (4, B), or where it is past the limit, slerped back onto it (no work where none
    is); returns it and whether any chain was clamped."""
    d = rest @ q
    c = np.arccos(np.minimum(np.abs(d), 1.0))
    past = c > limit
    if not past.any():
        return q, False
    frac = np.where(past, limit / np.maximum(c, 1e-12), 1.0)
    # slerp(rest, sign q, frac); frac = 1 leaves q as it is
    s = np.sin(c)
    small = s < 1e-9
    inv = 1.0 / np.where(small, 1.0, s)
    wa = np.where(small, 1.0 - frac, np.sin((1.0 - frac) * c) * inv)
    wb = np.where(small, frac, np.sin(frac * c) * inv) * np.where(d < 0, -1.0, 1.0)
    out = rest[:, None] * wa + q * wb
    return out / np.sqrt(np.einsum("ib,ib->b", out, out)), True


def ccd_pass(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping):
    """One pass for every chain; `rotations` is updated in place; returns the (B, 3)
    effector positions."""
    return solve(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping, 1)


def solve(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping, passes):
    """`passes` CCD passes for every chain (the arrays built once for all of them);
    `rotations` is updated in place; returns the (B, 3) effector positions."""
    n = rotations.shape[1]
    ch = _Chains(offsets, rotations, base_pos, base_rot)
    effector = ch.pos[-1]
    target = np.ascontiguousarray(np.asarray(targets, dtype=float).T)
    rest = np.asarray(rest, dtype=float)
    limits = [float(v) for v in limits]
    for _ in range(passes):
        effector = _pass(ch, rest, limits, priority, effector, target, damping)
    for i in range(n):
        rotations[:, i] = ch.rot[i].T
    return effector.T.copy()


def _pass(ch: _Chains, rest, limits, priority, e, t, damping):
    n = len(ch.rot)
    for i in priority:
        if i == n - 1:
            break  # the effector itself: nothing to turn (the scalar pass stops here too)
        if ch.dirty <= i:
            ch.forward(ch.dirty, i + 1)
            ch.dirty = i + 1
        p, _, m = ch.parent(i)
        off = ch.offsets[i]
        # vdest = dest - joint, vcurr = end - joint, both in the parent's space (R^T v)
        d = np.einsum("jib,jb->ib", m, t - p) - off
        c = np.einsum("jib,jb->ib", m, e - p) - off
        lc2, ld2 = np.einsum("ib,ib->b", c, c), np.einsum("ib,ib->b", d, d)
        ok = (lc2 > EPS * EPS) & (ld2 > EPS * EPS)
        denom = np.sqrt(np.where(ok, lc2 * ld2, 1.0))
        cos = np.clip(np.einsum("ib,ib->b", c, d) / denom, -1.0, 1.0)
        k = _cross(c, d)
        s = np.sqrt(np.einsum("ib,ib->b", k, k))
        turnable = ok & (s > 1e-12 * denom)
        half = np.where(turnable, (0.5 * damping) * np.arccos(cos), 0.0)
        sh, chh = np.sin(half), np.cos(half)
        k *= sh / np.where(turnable, s, 1.0)   # the turn's vector part: axis sin(a/2)
        old = ch.rot[i]
        new, clamped = _clamp(_qmul(np.concatenate([k, chh[None]]), old), rest[i], limits[i])
        ch.rot[i] = new
        if clamped:   # the effector turns about the joint by new * old^-1
            delta = _qmul(new, old * np.array([-1.0, -1.0, -1.0, 1.0])[:, None])
            c = np.einsum("ijb,jb->ib", _matrix(delta), c)
        else:         # vcurr is perpendicular to the axis: Rodrigues' formula is two terms
            c = c * (chh * chh - sh * sh) + _cross(k, c) * (2.0 * chh)
        e = p + np.einsum("ijb,jb->ib", m, c + off)
        ch.dirty = min(ch.dirty, i)
    return e
