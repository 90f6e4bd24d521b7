"""Equality constraints and their Jacobians, as arrays over all joints.

Every joint is written with anchor points: p = x + R r for a local anchor r on a body, or
a fixed world point. Kinds:
- `ball` (also `fixed_point` when one side is the world): C = p_a - p_b, 3 rows;
- `distance` (a rod): C = |p_a - p_b| - L, 1 row;
- `align`: body a's axis stays perpendicular to two axes fixed in body b (or the world),
  C = (a . p1, a . p2), 2 rows; a `hinge` is a ball joint plus an align.
Generalised velocities are [v, w] per body (6 N columns); the anchor's velocity is
v + w x (R r), so its Jacobian block is [I, -[R r]x]; `blocks` gives the Jacobian in the
form engine.physics.joint_pattern solves with.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.math import quat
from engine.physics.bodies import padded


@dataclass
class Joints:
    """K joints as arrays: kind code (0 ball, 1 distance, 2 align), bodies a and b (-1 =
    the world), local anchors (world points where the side is the world), rod lengths."""

    kind: np.ndarray      # (K,)
    a: np.ndarray         # (K,)
    b: np.ndarray         # (K,)
    ra: np.ndarray        # (K, 3)  align: the axis on body a
    rb: np.ndarray        # (K, 3)  align: the first perpendicular on body b
    length: np.ndarray    # (K,)
    rb2: np.ndarray | None = None  # (K, 3)  align: the second perpendicular on body b
    cache: dict = field(default_factory=dict, repr=False)  # built once: the solver's pattern

    def __post_init__(self) -> None:
        if self.rb2 is None:
            self.rb2 = np.zeros_like(self.rb)
        self.ball, self.dist, self.align = self.kind == BALL, self.kind == DISTANCE, self.kind == ALIGN
        self.rows = np.where(self.ball, 3, np.where(self.align, 2, 1))   # each joint's rows


BALL, DISTANCE, ALIGN = 0, 1, 2


def joint_rows(kind: str, ia: int, ib: int, anchor_a, anchor_b, axis_a=None, axis_b=None,
               length: float = np.nan) -> list[tuple]:
    """The Joints entries (kind, a, b, ra, rb, length, rb2) of one `ball`, `distance` or
    `hinge` joint between bodies ia and ib (-1: the world); a hinge is a ball plus an
    align keeping a's axis perpendicular to two axes across b's. A NaN length is filled in
    by `from_rows` (the anchors' distance then)."""
    rows = [(DISTANCE if kind == "distance" else BALL, ia, ib, np.asarray(anchor_a, dtype=float),
             np.asarray(anchor_b, dtype=float), length, np.zeros(3))]
    if kind == "hinge":
        ax_b = np.asarray(axis_b, dtype=float) / np.linalg.norm(axis_b)
        p1 = np.cross(ax_b, [1.0, 0.0, 0.0] if abs(ax_b[0]) < 0.9 else [0.0, 1.0, 0.0])
        p1 /= np.linalg.norm(p1)
        rows.append((ALIGN, ia, ib, np.asarray(axis_a, dtype=float) / np.linalg.norm(axis_a), p1, 0.0,
                     np.cross(ax_b, p1)))
    return rows


def from_rows(rows: list[tuple], x: np.ndarray, q: np.ndarray) -> Joints:
    """Joints from `joint_rows` entries, each NaN length set to its anchors' distance at (x, q)."""
    cols = list(zip(*rows, strict=True)) if rows else [()] * 7
    kind, a, b, ra, rb, length, rb2 = cols
    j = Joints(np.array(kind, dtype=int), np.array(a, dtype=int), np.array(b, dtype=int),
               np.array(ra, dtype=float).reshape(-1, 3), np.array(rb, dtype=float).reshape(-1, 3),
               np.array(length, dtype=float), np.array(rb2, dtype=float).reshape(-1, 3))
    if len(j.kind):
        pa, _, pb, _ = anchors(j, x, q)
        j.length = np.where(np.isnan(j.length), np.linalg.norm(pa - pb, axis=1), j.length)
    return j


def concat(old: Joints, new: Joints) -> Joints:
    """Two sets of joints as one (a new Joints: its pattern is built afresh)."""
    return Joints(*(np.concatenate([getattr(old, f), getattr(new, f)]) for f in FIELDS))


FIELDS = ("kind", "a", "b", "ra", "rb", "length", "rb2")


def anchors(j: Joints, x: np.ndarray, q: np.ndarray, rp: np.ndarray | None = None):
    """World anchor points and lever arms R r on both sides (a world side's lever is its
    point; nothing moves it). `rp`: the padded rotation matrices, if already made."""
    xp, qp = padded(x, q)
    if rp is None:
        rp = quat.to_matrix(qp)
    la = np.einsum("kij,kj->ki", rp[j.a], j.ra)
    lb = np.einsum("kij,kj->ki", rp[j.b], j.rb)
    return xp[j.a] + la, la, xp[j.b] + lb, lb


def arrays(j: Joints) -> tuple:
    """The joints in the compiled kernels' form (engine.physics.joint_kernels): kind, a, b,
    ra, rb, rb2, length and each joint's first stacked row; kept with them."""
    if "arrays" not in j.cache:
        f = np.ascontiguousarray
        first = np.concatenate([[0], np.cumsum(j.rows)[:-1]]).astype(np.int64)
        j.cache["arrays"] = (j.kind.astype(np.int64), j.a.astype(np.int64), j.b.astype(np.int64),
                             *(f(getattr(j, k), dtype=float) for k in ("ra", "rb", "rb2", "length")), first)
    return j.cache["arrays"]


def _state(x: np.ndarray, q: np.ndarray) -> tuple:
    """Positions and rotation matrices as the kernels take them."""
    from engine.physics import joint_kernels as jk

    return np.ascontiguousarray(x, dtype=float), jk.rotations(np.ascontiguousarray(q, dtype=float))


def violation(j: Joints, x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The stacked constraint values C (ball: 3 numbers, distance: 1, align: 2)."""
    from engine.physics import joint_kernels as jk

    out = np.empty(int(j.rows.sum()))
    if len(out):
        jk.violation(arrays(j), *_state(x, q), out)
    return out


def joint_gaps(j: Joints, x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Per joint, how far it is from holding: metres (ball, distance; an align joint's
    axis error counts as 0 here, its ball half carries the gap)."""
    pa, _, pb, _ = anchors(j, x, q)
    d = np.linalg.norm(pa - pb, axis=1)
    return np.select([j.ball, j.dist], [d, np.abs(d - j.length)], 0.0)


def row_bodies(j: Joints) -> np.ndarray:
    """(R, 2): the body on each side of every stacked row (-1 the world)."""
    return np.repeat(np.stack([j.a, j.b], axis=1), j.rows, axis=0)


def blocks(j: Joints, x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The Jacobian dC/d[v, w] at (x, q) as (R, 2, 6) blocks, one 6-vector per row side
    (see engine.physics.joint_pattern): row e of a joint gives e . v + (lever x e) . w on
    side a, minus the same on side b; an align row is (w_a - w_b) . (a x p)."""
    from engine.physics import joint_kernels as jk

    out = np.empty((int(j.rows.sum()), 2, 6))
    if len(out):
        jk.blocks(arrays(j), *_state(x, q), out)
    return out
