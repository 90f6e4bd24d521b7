"""Cone (swing) and twist limits of ball joints: one-sided rows on the relative turn.

Each limit joins body a (the child) to body b (the parent, -1 the world) and carries a
twist axis fixed in each body (`axis_a`, `axis_b`: the same world direction at load)
and a reference perpendicular to it in each (`ref_a`, `ref_b`). With u_a, u_b the axes
in the world and p_a, p_b the references:
- swing theta = acos(u_a . u_b), the angle between the two axes, limited to `swing`
  (a circular cone about the parent's axis); its rate is (w_a - w_b) . n with
  n = unit(u_b x u_a);
- twist psi: the angle about u_a from p_b, carried onto u_a by the shortest turn that
  takes u_b to u_a (the swing-twist split), to p_a, limited to [`twist_lo`,
  `twist_hi`]; its rate is (w_a - w_b) . (u_a + u_b) / (1 + u_a . u_b).
Near a limit (within MARGIN) the contact solver gets a row (w_a - w_b) . axis >= -gap /
h, as engine.physics.limits does for hinges; a limit already passed is pushed back like a
penetration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.math import quat
from engine.math.vec import cross
from engine.physics.bodies import pad_q, pad_zero
from engine.physics.limits import MARGIN

_EMPTY = (np.zeros(0, dtype=int), np.zeros(0, dtype=int), np.zeros((0, 3)), np.zeros(0))


@dataclass
class ConeTwistLimits:
    a: np.ndarray        # (L,) body a, the child
    b: np.ndarray        # (L,) body b, the parent (-1 the world)
    axis_a: np.ndarray   # (L, 3) the twist axis in a's frame
    axis_b: np.ndarray   # (L, 3) ... and in b's (the world's where b is -1)
    ref_a: np.ndarray    # (L, 3) a unit perpendicular to axis_a in a's frame
    ref_b: np.ndarray    # (L, 3) ... and to axis_b in b's, the same world direction at load
    swing: np.ndarray    # (L,) the cone's half angle, radians
    twist_lo: np.ndarray  # (L,) radians
    twist_hi: np.ndarray  # (L,)

    def __len__(self) -> int:
        return len(self.a)

    def rows(self, q: np.ndarray):
        """The rows to solve now (engine.physics.contacts)."""
        return rows(self, q)


def measure(lim: ConeTwistLimits, q: np.ndarray):
    """Each limit's swing (0 to pi), twist (-pi to pi), the swing's push axis
    unit(u_b x u_a) and the twist's rate axis (u_a + u_b) / (1 + u_a . u_b), (L,) and
    (L, 3) (engine.physics.cone_twist_kernel, compiled)."""
    from engine.physics.cone_twist_kernel import measure as kernel

    return kernel(lim.a.astype(np.int64), lim.b.astype(np.int64), *(np.ascontiguousarray(v, dtype=float) for v in (
        lim.axis_a, lim.axis_b, lim.ref_a, lim.ref_b)), pad_q(q))


def angles(lim: ConeTwistLimits, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each limit's swing (0 to pi) and twist (-pi to pi), radians."""
    swing, twist, _, _ = measure(lim, q)
    return swing, twist


def violation(lim: ConeTwistLimits, q: np.ndarray) -> np.ndarray:
    """How far past its limits each joint is (radians, 0 within them)."""
    if not len(lim):
        return np.zeros(0)
    swing, twist = angles(lim, q)
    return np.maximum.reduce([np.zeros(len(lim)), swing - lim.swing, twist - lim.twist_hi, lim.twist_lo - twist])


def rows(lim: ConeTwistLimits, q: np.ndarray):
    """The limit rows to solve now: bodies a, b, the world axis to push along (sign and
    scale included: the angle's rate is (w_a - w_b) . axis), and the gap left
    (negative: passed)."""
    if not len(lim):
        return _EMPTY
    swing, twist, n, t = measure(lim, q)
    gaps = (lim.swing - swing, twist - lim.twist_lo, lim.twist_hi - twist)
    axes = (-n, t, -t)
    near = [g < MARGIN for g in gaps]
    return (np.concatenate([lim.a[k] for k in near]), np.concatenate([lim.b[k] for k in near]),
            np.concatenate([ax[k] for ax, k in zip(axes, near, strict=True)]),
            np.concatenate([g[k] for g, k in zip(gaps, near, strict=True)]))


def at_start(a: np.ndarray, b: np.ndarray, axis_a: np.ndarray, q: np.ndarray, swing: np.ndarray,
             twist_lo: np.ndarray, twist_hi: np.ndarray) -> ConeTwistLimits:
    """Limits whose zero is the present pose `q`: the twist axis given in a's frame
    (`axis_a`, (L, 3)), carried into b's; a reference perpendicular picked in the world."""
    a, b = np.asarray(a, dtype=int), np.asarray(b, dtype=int)
    qp = pad_q(q)
    ax = np.asarray(axis_a, dtype=float).reshape(-1, 3)
    ax = ax / np.linalg.norm(ax, axis=1, keepdims=True)
    u = quat.rotate(qp[a], ax)
    other = np.where((np.abs(u[:, 0]) < 0.9)[:, None], np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    p = cross(u, other)
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    back_a, back_b = quat.conj(qp[a]), quat.conj(qp[b])
    return ConeTwistLimits(a, b, ax, quat.rotate(back_b, u), quat.rotate(back_a, p), quat.rotate(back_b, p),
                           *(np.asarray(v, dtype=float).reshape(-1) for v in (swing, twist_lo, twist_hi)))


def check(swing: float | None, twist) -> None:
    """A ValueError unless 0 < swing < 180 and -180 < twist lowest <= 0 <= highest < 180
    (degrees; None: that side unlimited)."""
    if swing is not None and not (np.isfinite(swing) and 0.0 < float(swing) < 180.0):
        raise ValueError(f"swing must lie in (0, 180) degrees (got {swing:g})")
    if twist is not None:
        lo, hi = (float(v) for v in twist)
        if not (np.isfinite(lo) and np.isfinite(hi) and -180.0 < lo <= 0.0 <= hi < 180.0):
            raise ValueError(f"twist limits must satisfy -180 < lowest <= 0 <= highest < 180 degrees "
                             f"(the start pose is 0; got [{lo:g}, {hi:g}])")


def radians(swing: list, twist: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Degrees (None: unlimited) as the arrays the limits hold: swing, twist lowest, highest."""
    s = np.array([np.inf if v is None else np.radians(float(v)) for v in swing])
    lo = np.array([-np.inf if t is None else np.radians(float(t[0])) for t in twist])
    hi = np.array([np.inf if t is None else np.radians(float(t[1])) for t in twist])
    return s, lo, hi


def near_rows(hinges, cones, q: np.ndarray, w: np.ndarray | None = None, reach: float = 0.0):
    """Both kinds' limit rows to solve now (engine.physics.limits.rows' then rows' here,
    in that order), measured and picked in one compiled call (cone_twist_kernel): those
    within MARGIN, and those the bodies' angular velocities w (N, 3) close on faster
    than the gap over `reach` seconds."""
    from engine.physics.cone_twist_kernel import near_rows as kernel

    return kernel(*limit_arrays(hinges, cones), pad_q(q), MARGIN, pad_zero(np.zeros((len(q), 3)) if w is None else w),
                  float(reach))


def limit_arrays(hinges, cones) -> tuple:
    """Both kinds' fields as the compiled near_rows takes them (None: none of that kind):
    the hinge limits' six, then the cone-twist limits' nine."""
    f = np.ascontiguousarray
    h = _NONE_HINGE if hinges is None else (
        f(hinges.a, dtype=np.int64), f(hinges.b, dtype=np.int64), f(hinges.axis_b, dtype=float),
        f(hinges.rest, dtype=float), f(hinges.lo, dtype=float), f(hinges.hi, dtype=float))
    c = _NONE_CONE if cones is None else (
        f(cones.a, dtype=np.int64), f(cones.b, dtype=np.int64), f(cones.axis_a, dtype=float),
        f(cones.axis_b, dtype=float), f(cones.ref_a, dtype=float), f(cones.ref_b, dtype=float),
        f(cones.swing, dtype=float), f(cones.twist_lo, dtype=float), f(cones.twist_hi, dtype=float))
    return h + c


_NONE_HINGE = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros((0, 4)),
               np.zeros(0), np.zeros(0))
_NONE_CONE = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), *(np.zeros((0, 3)) for _ in range(4)),
              np.zeros(0), np.zeros(0), np.zeros(0))
