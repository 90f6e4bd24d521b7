"""Lower bounds on the distance between one oriented box and many: the largest gap along
the 15 separating axes (the boxes' faces and their edges' crosses) is never more than the
true distance and positive exactly when the boxes are apart; the gap along the second
box's own 3 face axes alone changes no faster than the first box's points move (its axes
stay fixed while the first box turns), so it also measures how deep an overlap may go.
Conservative advancement (engine.physics.ccd) steps by them without passing through.
"""

from __future__ import annotations

import numpy as np


def box_gaps(xa: np.ndarray, ra: np.ndarray, ha: np.ndarray,
             xb: np.ndarray, rb: np.ndarray, hb: np.ndarray) -> np.ndarray:
    """(M, 15) the gaps of box A (centre xa, rotation ra (3, 3) with its axes as columns,
    half extents ha) from each box B (xb (M, 3), rb (M, 3, 3), hb (M, 3)) along A's face
    axes, B's (columns 3:6) and their crosses; -inf for a cross of parallel edges. The
    row's max is the separating-axis gap, negative where they overlap."""
    a = np.broadcast_to(ra.T[None], (len(xb), 3, 3))             # A's axes as rows
    b = np.swapaxes(rb, 1, 2)                                    # B's axes as rows
    cross = np.cross(a[:, :, None, :], b[:, None, :, :]).reshape(len(xb), 9, 3)
    size = np.linalg.norm(cross, axis=2, keepdims=True)
    parallel = size[..., 0] < 1e-9
    cross = cross / np.where(size < 1e-9, 1.0, size)
    n = np.concatenate([a, b, cross], axis=1)                    # (M, 15, 3)
    reach_a = np.abs(np.einsum("mkj,ij->mki", n, ra.T)) @ ha      # (M, 15)
    reach_b = np.einsum("mki,mi->mk", np.abs(np.einsum("mkj,mij->mki", n, b)), hb)
    gap = np.abs(np.einsum("mkj,mj->mk", n, xb - xa)) - reach_a - reach_b
    gap[:, 6:][parallel] = -np.inf                               # parallel edges give no axis
    return gap


def floor_gap(xa: np.ndarray, ra: np.ndarray, ha: np.ndarray) -> float:
    """The height of box A's lowest point above the floor (y = 0)."""
    return float(xa[1] - np.abs(ra[1]) @ ha)
