"""The free rigid body's rotation over a step, by a symplectic splitting of its kinetic
energy into exactly solvable rotations (Dullweber, Leimkuhler and McLachlan 1997), split
here around the middle moment so that a symmetric top is exact: RATTLE's drift for
orientations.

With L the world-frame angular momentum, Lb = R^T L its body-frame components and I the
principal moments with I_a the middle one,

    T = |L|^2 / (2 I_a) + c_lo Lb_lo^2 + c_hi Lb_hi^2,    c_k = 1 / (2 I_k) - 1 / (2 I_a).

Each term's flow is an exact rotation leaving L fixed: the first turns the body about the
world axis L at |L| / I_a (and commutes with the other two), the others turn it about its
own axis k at 2 c_k Lb_k. The step is lo(h/2) hi(h) lo(h/2) iso(h): a symmetric
composition of exact flows, so it is symplectic, time-reversible and second order; L is
untouched, so a free body keeps it to round-off; the energy error stays bounded, O(h^2);
a symmetric top (two equal moments, one c zero) is integrated exactly.

The three body-axis turns are composed in closed form on (N,) arrays, in a right-handed
frame per body whose axes are (lo, mid, hi) (a signed permutation of the body's), so a
step is one body-frame transform, some scalar arithmetic and two quaternion products.
"""

from __future__ import annotations

import numpy as np

from engine.math import quat


def velocity(r: np.ndarray, lm: np.ndarray, inv_inertia: np.ndarray) -> np.ndarray:
    """World angular velocity R I^-1 R^T L (N, 3) of angular momenta L; `inv_inertia` (N, 3)
    is zero where a body cannot turn (a fixed one)."""
    return np.einsum("nij,nj->ni", r, inv_inertia * np.einsum("nji,nj->ni", r, lm))


class Split:
    """Per body, the splitting's frame (lo, mid, hi) as flat indices and signs into the
    body-frame components, and its coefficients, fixed by the principal moments (N, 3)."""

    def __init__(self, inertia: np.ndarray) -> None:
        n = len(inertia)
        order = np.argsort(inertia, axis=1, kind="stable")
        rows = np.arange(n)
        even = order[:, 1] == (order[:, 0] + 1) % 3   # a cyclic order of the axes
        self.key = inertia.copy()
        self.order = order.astype(np.int64)   # body axis of each split-frame axis (lo, mid, hi)
        self.sign = np.ones((n, 3))
        self.sign[:, 2] = np.where(even, 1.0, -1.0)   # (lo, mid, +-hi) right-handed
        self.gather = order + 3 * rows[:, None]       # body component of each split-frame axis
        self.scatter = np.argsort(order, axis=1) + 3 * rows[:, None]
        self.scatter_sign = np.take(self.sign.reshape(-1), self.scatter)
        moments = np.take(inertia.reshape(-1), self.gather)
        self.iso = 1.0 / moments[:, 1]
        self.c_lo = 0.5 / moments[:, 0] - 0.5 * self.iso
        self.c_hi = 0.5 / moments[:, 2] - 0.5 * self.iso


def half_turn(half: np.ndarray | float):
    """sin and cos of half a turn, and of the whole turn from them (two calls, not four):
    on arrays here, on floats where engine.physics.rattle_kernel compiles it."""
    sh, ch = np.sin(half), np.cos(half)
    return sh, ch, 2.0 * sh * ch, 1.0 - 2.0 * sh * sh


def _axis_turns(lb: np.ndarray, split: Split, h: float):
    """The flows of c_lo Lb_lo^2 over h/2, c_hi Lb_hi^2 over h and c_lo Lb_lo^2 over h/2, as
    the (sine, cosine) of half of each turn, from Lb in the split frame (columns)."""
    l0, l1, l2 = lb
    a1, b1, s, c = half_turn((0.5 * h) * split.c_lo * l0)   # about lo: Lb turns back as much
    l1, l2 = c * l1 + s * l2, c * l2 - s * l1
    a2, b2, s, c = half_turn(h * split.c_hi * l2)            # about hi (only lo's part matters next)
    t3 = (0.5 * h) * split.c_lo * (c * l0 + s * l1)          # about lo again
    return (a1, b1), (a2, b2), (np.sin(t3), np.cos(t3))


def turn(q: np.ndarray, lb: np.ndarray, lm: np.ndarray, split: Split, h: float) -> np.ndarray:
    """Orientations (N, 4) after a step h of torque-free rotation with angular momenta lm
    (N, 3, world frame; lb the same in the bodies' frames), which the step leaves as they
    are."""
    lb = (np.take(lb.reshape(-1), split.gather) * split.sign).T
    (a1, b1), (a2, b2), (a3, b3) = _axis_turns(lb, split, h)
    # (a1 i + b1)(a2 k + b2)(a3 i + b3), in the split frame
    x, y, z, w = a1 * b2, -a1 * a2, b1 * a2, b1 * b2
    body = np.empty((len(q), 4))
    vec = np.stack([x * b3 + w * a3, y * b3 + z * a3, z * b3 - y * a3], axis=1)
    body[:, :3] = np.take(vec.reshape(-1), split.scatter) * split.scatter_sign
    body[:, 3] = w * b3 - x * a3
    size = np.sqrt(np.einsum("ij,ij->i", lm, lm))
    half = (0.5 * h) * split.iso * size
    about = np.empty((len(q), 4))
    about[:, :3] = lm * (np.sin(half) / np.where(size > 0.0, size, 1.0))[:, None]
    about[:, 3] = np.cos(half)
    out = quat.mul(about, quat.mul(q, body))
    return out / np.sqrt(np.einsum("ij,ij->i", out, out))[:, None]
