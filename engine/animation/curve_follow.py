"""Curve following (the seed's CurveFollowComp): distance along the path from the ease
curve, position from the arc-length table, and heading towards a center of interest a
short arc length ahead.

Endpoint stabilisation: near the end the center of interest would run out of path and
swing onto the walker itself (a spin); instead it continues past the end along the final
tangent, so the heading settles on the end tangent. The body stays upright (yaw only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.geom.arc_length import ArcLengthTable, build
from engine.geom.bezier import Spline, spline_through
from engine.geom.ease import Ease


@dataclass
class Path:
    """A built path: the spline, its arc-length table and its speed curve."""

    points: np.ndarray
    spline: Spline
    table: ArcLengthTable
    ease: Ease
    lookahead: float

    @property
    def length(self) -> float:
        return self.table.total


def make_path(points: np.ndarray, tangent_factor: float, closed: bool, speed: float, t_in: float,
              t_out: float, kind: str, lookahead: float) -> Path:
    spline = spline_through(points, tangent_factor, closed)
    table = build(spline)
    return Path(points, spline, table, Ease(table.total, speed, t_in, t_out, kind), lookahead)


def at_distance(path: Path, s: float) -> np.ndarray:
    """Position at arc length s (clamped to the path)."""
    return path.spline.point(path.table.param_at(s))


def center_of_interest(path: Path, s: float) -> np.ndarray:
    """The point `lookahead` metres further on, continued past the end along its tangent."""
    ahead = s + path.lookahead
    if ahead <= path.length:
        return at_distance(path, ahead)
    end_u = float(path.spline.segments)
    tangent = path.spline.derivative(end_u)
    tangent = tangent / max(float(np.linalg.norm(tangent)), 1e-12)
    return path.spline.point(end_u) + (ahead - path.length) * tangent


def heading_towards(frm: np.ndarray, to: np.ndarray, fallback: float) -> float:
    """Yaw (about +Y, 0 faces +Z) from one point to another on the floor."""
    dx, dz = float(to[0] - frm[0]), float(to[2] - frm[2])
    if dx * dx + dz * dz < 1e-12:
        return fallback
    return math.atan2(dx, dz)
