"""Arc-length table (the seed's BuildArcLengthTable): the curve is sampled, the lengths
of the finite differences between samples summed, consecutive pieces that lie on one
straight line concatenated, and both lengths and parameters normalised to [0, 1]. Either
direction is looked up by binary search (searchsorted) with linear interpolation inside
the bracketing entry, for one query or many at once."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.geom.bezier import Spline

STRAIGHT_COS = 1.0 - 1e-12  # pieces this aligned are one straight piece


@dataclass
class ArcLengthTable:
    """Normalised spline parameter (u / S) and normalised length, both increasing."""

    params: np.ndarray     # (M,) in [0, 1]
    lengths: np.ndarray    # (M,) in [0, 1]
    total: float           # metres
    segments: int

    def length_at(self, u: np.ndarray) -> np.ndarray:
        """Arc length in metres from the start to spline parameter u in [0, S]."""
        x = np.clip(np.asarray(u, dtype=np.float64) / self.segments, 0.0, 1.0)
        return _interp(x, self.params, self.lengths) * self.total

    def param_at(self, s: np.ndarray) -> np.ndarray:
        """Spline parameter u in [0, S] at arc length s metres from the start (clamped)."""
        x = np.clip(np.asarray(s, dtype=np.float64) / self.total, 0.0, 1.0)
        return _interp(x, self.lengths, self.params) * self.segments


def _interp(x: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Binary search for the bracketing entry, then a straight line inside it."""
    i = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, len(xs) - 2)
    x0, x1 = xs[i], xs[i + 1]
    w = (x - x0) / np.where(x1 > x0, x1 - x0, 1.0)
    return ys[i] + w * (ys[i + 1] - ys[i])


def build(spline: Spline, samples_per_segment: int = 256) -> ArcLengthTable:
    """The table for `spline` from `samples_per_segment` finite differences per segment."""
    n = spline.segments * samples_per_segment
    u = np.linspace(0.0, spline.segments, n + 1)
    pts = spline.point(u)
    d = np.diff(pts, axis=0)
    piece = np.linalg.norm(d, axis=1)
    # drop the sample between two pieces that continue in exactly the same direction
    unit = d / np.where(piece > 0, piece, 1.0)[:, None]
    straight = np.einsum("ij,ij->i", unit[1:], unit[:-1]) >= STRAIGHT_COS
    keep = np.concatenate([[True], ~straight, [True]])
    cum = np.concatenate([[0.0], np.cumsum(piece)])
    total = float(cum[-1])
    if total <= 0:
        raise ValueError("the curve has zero length")
    return ArcLengthTable(params=u[keep] / spline.segments, lengths=cum[keep] / total, total=total,
                          segments=spline.segments)
