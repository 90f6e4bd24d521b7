"""Hinge angle limits: one-sided rows on the relative turn about the hinge axis.

A hinge's angle is how far body a has turned about the axis relative to body b since the
scene's start pose: theta = 2 atan2(d . axis_b, d_w) with d = (q_b* q_a)(q_b0* q_a0)*,
so it is 0 at load and lies in (-180, 180] degrees. Near a limit (within MARGIN) the
contact solver gets a row: (w_a - w_b) . axis >= -gap / h on the lower side (the door
may close the gap this step but not pass it), the same with -axis on the upper side;
a limit already passed is pushed back like a penetration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.math import quat
from engine.physics.bodies import pad_q

MARGIN = 0.05   # radians: a limit this close gets its row (so a fast swing cannot jump it)


@dataclass
class HingeLimits:
    a: np.ndarray        # (L,) body a
    b: np.ndarray        # (L,) body b, -1 the world
    axis_b: np.ndarray   # (L, 3) the hinge axis in b's frame (the world's where b is -1)
    rest: np.ndarray     # (L, 4) q_b* q_a at load
    lo: np.ndarray       # (L,) radians
    hi: np.ndarray       # (L,)

    def __len__(self) -> int:
        return len(self.a)

    def rows(self, q: np.ndarray):
        """The rows to solve now (engine.physics.contacts)."""
        return rows(self, q)


def relative(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    """q_b* q_a for body pairs (-1: the world, which does not turn)."""
    qp = pad_q(q)
    return quat.mul(quat.conj(qp[b]), qp[a])


def measure(lim: HingeLimits, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each hinge's angle (radians) from its start pose and its axis in the world, (L,)
    and (L, 3) (engine.physics.cone_twist_kernel.hinge_measure, compiled)."""
    from engine.physics.cone_twist_kernel import hinge_measure

    f = np.ascontiguousarray
    return hinge_measure(f(lim.a, dtype=np.int64), f(lim.b, dtype=np.int64), f(lim.axis_b, dtype=float),
                         f(lim.rest, dtype=float), pad_q(q))


def angles(lim: HingeLimits, q: np.ndarray) -> np.ndarray:
    """Each hinge's angle (radians) from its start pose."""
    return measure(lim, q)[0]


def rows(lim: HingeLimits, q: np.ndarray):
    """The limit rows to solve now: bodies a, b, the world axis to push along (sign
    included), and the gap left (negative: passed)."""
    if not len(lim):
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int), np.zeros((0, 3)), np.zeros(0)
    theta, axis = measure(lim, q)
    gap_lo, gap_hi = theta - lim.lo, lim.hi - theta
    near_lo, near_hi = gap_lo < MARGIN, gap_hi < MARGIN
    a = np.concatenate([lim.a[near_lo], lim.a[near_hi]])
    b = np.concatenate([lim.b[near_lo], lim.b[near_hi]])
    ax = np.concatenate([axis[near_lo], -axis[near_hi]])
    gap = np.concatenate([gap_lo[near_lo], gap_hi[near_hi]])
    return a, b, ax, gap


def concat_limits(old, new):
    """Two limit sets of one kind (HingeLimits, or cone_twist's ConeTwistLimits) as one,
    their arrays end to end (`old` None or empty: `new`)."""
    if old is None or not len(old):
        return new
    fields = list(type(new).__dataclass_fields__)
    return type(new)(*(np.concatenate([getattr(old, k), getattr(new, k)]) for k in fields))
