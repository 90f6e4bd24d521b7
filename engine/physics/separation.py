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
    row's max is the separating-axis gap, negative where they overlap. The contacts' own
    separating-axis test (engine.physics.box_box.gaps, compiled) computes them."""
    return gaps_to(xa, ra, ha, targets(xb, rb, hb))


def targets(xb: np.ndarray, rb: np.ndarray, hb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Boxes B (as box_gaps takes them) in the compiled test's form, axes as rows: made
    once where one box A is measured against the same targets many times."""
    f = np.ascontiguousarray
    return f(xb, dtype=float), f(np.swapaxes(rb, 1, 2), dtype=float), f(hb, dtype=float)


def gaps_to(xa: np.ndarray, ra: np.ndarray, ha: np.ndarray, b: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
    """box_gaps of box A from the boxes `b` (made by targets)."""
    from engine.physics.box_box import gaps

    f = np.ascontiguousarray
    return gaps(f(xa, dtype=float), f(ra.T, dtype=float), f(ha, dtype=float), *b)


def floor_gap(xa: np.ndarray, ra: np.ndarray, ha: np.ndarray) -> float:
    """The height of box A's lowest point above the floor (y = 0)."""
    return float(xa[1] - np.abs(ra[1]) @ ha)
