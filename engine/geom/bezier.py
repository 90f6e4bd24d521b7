"""Cubic Bezier segments and the C1 spline through a list of points (the seed's
BezierSpline).

For points P_0..P_n the spline has one cubic per span P_i -> P_{i+1} with control points
    B0 = P_i,  B1 = P_i + T_i,  B2 = P_{i+1} - T_{i+1},  B3 = P_{i+1},
where the tangent handle at each point is T_i = f * (P_{i+1} - P_{i-1}) with tangent factor
f (default 0.15; the seed's choice: 0.5 would make the handles reach a whole span and
bulge on short spans). At the ends of an open path the missing neighbour is the point
itself: T_0 = f * (P_1 - P_0), T_n = f * (P_n - P_{n-1}). A closed path wraps around.
Both sides of a point share T_i, so the tangent is continuous (C1) at every point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Spline:
    """Control points of every segment: (S, 4, 3)."""

    control: np.ndarray
    closed: bool = False

    @property
    def segments(self) -> int:
        return len(self.control)

    def point(self, u: np.ndarray) -> np.ndarray:
        """Positions at spline parameters u in [0, S] (segment index + local t)."""
        seg, t = self._split(u)
        return bezier_point(self.control[seg], t)

    def derivative(self, u: np.ndarray) -> np.ndarray:
        """dP/du at spline parameters u (per unit of a segment's local parameter)."""
        seg, t = self._split(u)
        return bezier_derivative(self.control[seg], t)

    def _split(self, u):
        u = np.asarray(u, dtype=np.float64)
        seg = np.clip(np.floor(u).astype(np.int64), 0, self.segments - 1)
        return seg, u - seg


def bezier_point(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    """B(t) for control points c (..., 4, 3) at t (...)."""
    t = np.asarray(t, dtype=np.float64)[..., None]
    s = 1.0 - t
    return s * s * s * c[..., 0, :] + 3 * s * s * t * c[..., 1, :] + 3 * s * t * t * c[..., 2, :] \
        + t * t * t * c[..., 3, :]


def bezier_derivative(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    """B'(t) = 3 [(1-t)^2 (c1 - c0) + 2 (1-t) t (c2 - c1) + t^2 (c3 - c2)]."""
    t = np.asarray(t, dtype=np.float64)[..., None]
    s = 1.0 - t
    return 3 * (s * s * (c[..., 1, :] - c[..., 0, :]) + 2 * s * t * (c[..., 2, :] - c[..., 1, :])
                + t * t * (c[..., 3, :] - c[..., 2, :]))


def spline_through(points: np.ndarray, tangent_factor: float = 0.15, closed: bool = False) -> Spline:
    """The C1 cubic spline through `points` (n >= 2, no two consecutive equal)."""
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if closed:
        prev, nxt = np.roll(p, 1, axis=0), np.roll(p, -1, axis=0)
    else:
        prev = np.concatenate([p[:1], p[:-1]])
        nxt = np.concatenate([p[1:], p[-1:]])
    tangents = tangent_factor * (nxt - prev)
    idx = np.arange(n if closed else n - 1)
    j = (idx + 1) % n
    control = np.stack([p[idx], p[idx] + tangents[idx], p[j] - tangents[j], p[j]], axis=1)
    return Spline(control, closed)
