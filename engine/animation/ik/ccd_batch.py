"""CCD for many independent chains of one shape at once: the steps of `ccd.py` (the angle
measured in model space, the turn's axis carried into the parent's space, the acos-free
limit test and closed-form slerp of chain.py) on stacked arrays with the chains along the
last axis: vectors (3, B), quaternions (4, B), rotation matrices (3, 3, B). The priority
list is the only Python loop; each step is one numpy call over every chain, and the rare
cases (a joint past its limit, opposite vectors) cost work only on the chains that have
them. The angle comes from tan(theta / 2) = |a x b| / (|a| |b| + a . b); with a damping of
2^-m it is halved m times on its tangent (tan(x / 2) = tan x / (1 + sqrt(1 + tan^2 x))),
so the seed's damping of 0.5 needs no trigonometry at all.

Inputs: offsets (n, 3) and rest (n, 4) shared by all chains; rotations (B, n, 4), base
positions (B, 3) and rotations (B, 4), targets (B, 3). A chain whose vectors degenerate
(effector or target on the joint) turns by zero where the scalar version stops its pass.
"""

from __future__ import annotations

import math

import numpy as np

from engine.animation.ik.ccd import EPS
from engine.math.quat import mul_soa, to_matrix_soa
from engine.math.vec import cross

_TINY = 1e-30   # above float32's smallest normal: guards divisions by an exactly zero |k|
_DTYPES = (np.dtype(np.float32), np.dtype(np.float64))


class _Chains:
    """B chains: local rotations, and world positions and rotation matrices kept lazily:
    matrices of joints from `dirty` on, and positions after it, are stale until a visit
    needs them (the effector's own matrix is never needed)."""

    def __init__(self, offsets, rotations, base_pos, base_rot, dtype):
        n = rotations.shape[1]
        self.offsets = [np.asarray(o, dtype=dtype) for o in offsets]
        self.rot = [np.ascontiguousarray(rotations[:, i].T, dtype=dtype) for i in range(n)]   # (4, B) each
        self.base_mat = to_matrix_soa(np.ascontiguousarray(base_rot.T, dtype=dtype))
        self.pos: list = [None] * n
        self.mat: list = [None] * (n - 1)
        base = np.ascontiguousarray(base_pos.T, dtype=dtype)
        self.pos[0] = base + np.einsum("ijb,j->ib", self.base_mat, self.offsets[0])
        self.dirty = 0
        self.repose(n - 1)

    def parent_mat(self, i: int) -> np.ndarray:
        return self.base_mat if i == 0 else self.mat[i - 1]

    def repose(self, i: int) -> None:
        """Make the matrices before joint i and the positions up to it current."""
        mat, pos = self.mat, self.pos
        for j in range(self.dirty, i):
            mat[j] = np.einsum("ijb,jkb->ikb", mat[j - 1] if j else self.base_mat, to_matrix_soa(self.rot[j]))
            pos[j + 1] = pos[j] + np.einsum("ijb,j->ib", mat[j], self.offsets[j + 1])
        self.dirty = max(self.dirty, i)


def _turned(m: np.ndarray, new: np.ndarray, old: np.ndarray, a: np.ndarray) -> np.ndarray:
    """a (model space) turned as joint rotation old -> new turns it: by new old^-1 in the
    parent's space, whose rotation matrices are m (so by m (new old^-1) m^T in model space)."""
    delta = mul_soa(new, old, conjugate_b=True)
    world = np.empty_like(delta)
    np.einsum("ijb,jb->ib", m, delta[:3], out=world[:3])
    world[3] = delta[3]
    return np.einsum("ijb,jb->ib", to_matrix_soa(world), a)


def _slerp_back(new, old, d, past, rest, cos_limit, sin_limit, m, a, p, e) -> None:
    """For the chains `past` their limit (|d| = |new . rest| < cos_limit): chain.clamp_to_limit
    on their new rotations, and their effectors turned by what the joint really turns (both
    in place, on the few chains concerned)."""
    ds = d[past]
    wb = sin_limit / np.sqrt(1.0 - ds * ds)
    wa = cos_limit - np.abs(ds) * wb
    q = new.take(past, 1)
    q *= np.copysign(wb, ds)
    q += rest[:, None] * wa     # unit by construction, as in the scalar pass: not renormalised
    new[:, past] = q
    e[:, past] = p.take(past, 1) + _turned(m.take(past, 2), q, old.take(past, 1), a.take(past, 1))


def ccd_pass(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping, dtype=np.float64):
    """One pass for every chain; `rotations` is updated in place; returns the (B, 3)
    effector positions."""
    return solve(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping, 1, dtype)


def solve(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping, passes,
          dtype=np.float64):
    """`passes` CCD passes for every chain (the arrays built once for all of them);
    `rotations` is updated in place; returns the (B, 3) effector positions. `dtype`
    float32 halves the memory traffic for bulk work (about 15% faster here; the chains
    then agree with float64 to a few 1e-6)."""
    dtype = np.dtype(dtype)
    if dtype not in _DTYPES:
        raise ValueError(f"dtype must be float32 or float64, got {dtype}")
    n = rotations.shape[1]
    ch = _Chains(offsets, rotations, base_pos, base_rot, dtype)
    effector = ch.pos[-1]
    target = np.ascontiguousarray(np.asarray(targets, dtype=dtype).T)
    rest = np.asarray(rest, dtype=dtype)
    limits = [(math.cos(v), math.sin(v)) for v in limits]
    if not 0 < damping <= 1:
        raise ValueError(f"damping must lie in (0, 1], got {damping}")
    halvings = _halvings(damping)
    with np.errstate(divide="ignore", invalid="ignore"):   # tan_half of opposite vectors
        for _ in range(passes):
            effector = _pass(ch, rest, limits, priority, effector, target, damping, halvings)
    for i in range(n):
        rotations[:, i] = ch.rot[i].T
    return effector.T.copy()


def _irregular(a, aa, bb, abd, k, kk, lengths):
    """The visit's axes k, their lengths s and half-angles for chains whose vectors
    degenerate or are (anti)parallel, as the scalar pass treats them: no turn where a vector
    vanishes or they are parallel, a half turn about an axis perpendicular to vcurr where
    they are opposite. Also returns whether any chain is opposite."""
    ok = np.minimum(aa, bb) >= EPS * EPS
    turns = kk > 1e-24 * aa * bb
    opposite = ok & ~turns & (abd <= 0)
    any_opposite = bool(opposite.any())
    if any_opposite:
        use_x = a[0] * a[0] < 0.81 * aa     # x unless vcurr is close to it, then y
        other = np.zeros_like(a)
        other[0], other[1] = use_x, ~use_x
        k = np.where(opposite, cross(a, other, 0), k)
        kk = np.einsum("ib,ib->b", k, k)
    s = np.sqrt(kk)
    half = np.where(turns & ok, np.arctan(s / np.where(turns, lengths + abd, 1.0)), 0.0)
    half[opposite] = 0.5 * math.pi
    return k, np.maximum(s, _TINY), half, any_opposite


def _sin_cos(half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sin and cos of half-angles in [0, pi / 2]."""
    sh = np.sin(half)
    return sh, np.sqrt(1.0 - sh * sh)


def _halvings(damping: float) -> int | None:
    """m where damping = 2^-m (the tangent half-angle formula then damps exactly), else None."""
    m = -math.log2(damping) if 0 < damping <= 1 else -1.0
    return int(m) if m == int(m) and m <= 8 else None


def _pass(ch: _Chains, rest, limits, priority, e, t, damping, halvings):
    n = len(ch.rot)
    ab = np.empty((2,) + e.shape, dtype=e.dtype)
    a, b = ab
    for i in priority:
        if i == n - 1:
            break  # the effector itself: nothing to turn (the scalar pass stops here too)
        if ch.dirty < i:
            ch.repose(i)
        p, m = ch.pos[i], ch.parent_mat(i)
        np.subtract(e, p, out=a)   # vcurr, model space
        np.subtract(t, p, out=b)   # vdest
        gram = np.einsum("xib,yib->xyb", ab, ab)
        aa, abd, bb = gram[0, 0], gram[0, 1], gram[1, 1]
        k = cross(a, b, 0)
        kk = np.einsum("ib,ib->b", k, k)
        lengths = np.sqrt(aa * bb)
        s = np.sqrt(kk)
        # half the angle: tan(theta / 2) = sin / (1 + cos) = |k| / (|vcurr| |vdest| + ab), as
        # accurate as atan2(|k|, ab) and cheaper; huge (or inf, nan) only for opposite or
        # vanishing vectors, which _irregular takes as the scalar pass does
        tan_half = s / (lengths + abd)
        if not tan_half.max() < 1e12 or gram.reshape(4, -1)[::3].min() < EPS * EPS:   # aa, bb
            k, s, half, any_opposite = _irregular(a, aa, bb, abd, k, kk, lengths)
            sh, chh = _sin_cos(half * damping)
        else:
            s = np.maximum(s, _TINY)   # exactly parallel: no turn (sh = 0)
            any_opposite = False
            if halvings is None:
                sh, chh = _sin_cos(np.arctan(tan_half) * damping)
            else:   # damping 2^-m: halve the angle m times on its tangent, no trigonometry
                for _ in range(halvings):
                    tan_half = tan_half / (1.0 + np.sqrt(1.0 + tan_half * tan_half))
                chh = 1.0 / np.sqrt(1.0 + tan_half * tan_half)
                sh = tan_half * chh
        sh2 = sh * sh
        f = sh / s
        turn = np.empty_like(ch.rot[i])
        np.einsum("jib,jb->ib", m, k * f, out=turn[:3])   # the turn's vector part, parent space
        turn[3] = chh
        old = ch.rot[i]
        new = mul_soa(turn, old)
        cos_limit, sin_limit = limits[i]
        d = rest[i] @ new
        ad = np.abs(d)
        past = np.flatnonzero(ad < cos_limit) if ad.min() < cos_limit else ()
        if any_opposite:   # the general form for every chain (rare: opposite vectors)
            e = p + _turned(m, new, old, a)
        else:
            # vcurr turned about k = vcurr x vdest by 2 half: cos vcurr + sin (k x vcurr) / |k|,
            # k x vcurr = vdest aa - vcurr ab
            g = f * chh          # sin(2 half) / (2 |k|)
            al = abd * g
            al += sh2
            np.multiply(al, -2.0, out=al)
            al += 1.0            # cos(2 half) - ab sin(2 half) / |k|
            g *= 2.0 * aa
            e = p + a * al
            e += b * g
        if len(past):   # slerped back onto the limit: these turn by less
            _slerp_back(new, old, d, past, rest[i], cos_limit, sin_limit, m, a, p, e)
        ch.rot[i] = new
        ch.dirty = min(ch.dirty, i)
    return e
