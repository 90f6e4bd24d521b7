"""Equality constraints and their Jacobians, assembled sparsely over all bodies.

Every joint is written with anchor points: p = x + R r for a local anchor r on a body, or
a fixed world point. Kinds:
- `ball` (also `fixed_point` when one side is the world): C = p_a - p_b, 3 rows;
- `distance` (a rod): C = |p_a - p_b| - L, 1 row;
- `align`: body a's axis stays perpendicular to two axes fixed in body b (or the world),
  C = (a . p1, a . p2), 2 rows; a `hinge` is a ball joint plus an align.
Generalised velocities are [v, w] per body (6 N columns); the anchor's velocity is
v + w x (R r), so its Jacobian block is [I, -[R r]x].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.math import quat


@dataclass
class Joints:
    """K joints as arrays: kind code (0 ball, 1 distance), bodies a and b (-1 = world),
    local anchors (world points where the side is the world), and rod lengths."""

    kind: np.ndarray      # (K,)
    a: np.ndarray         # (K,)
    b: np.ndarray         # (K,)
    ra: np.ndarray        # (K, 3)  align: the axis on body a
    rb: np.ndarray        # (K, 3)  align: the first perpendicular on body b
    length: np.ndarray    # (K,)
    rb2: np.ndarray | None = None  # (K, 3)  align: the second perpendicular on body b

    def __post_init__(self) -> None:
        if self.rb2 is None:
            self.rb2 = np.zeros_like(self.rb)

    @property
    def rows(self) -> np.ndarray:
        return np.select([self.kind == BALL, self.kind == ALIGN], [3, 2], 1)


BALL, DISTANCE, ALIGN = 0, 1, 2


def _axes(j: Joints, q: np.ndarray):
    """World axes of the align joints: a (on body a), p1 and p2 (on body b or the world)."""
    def turn(body, v):
        return np.where((body < 0)[:, None], v, quat.rotate(q[np.maximum(body, 0)], v))
    return turn(j.a, j.ra), turn(j.b, j.rb), turn(j.b, j.rb2)


def anchors(j: Joints, x: np.ndarray, q: np.ndarray):
    """World anchor points and lever arms (R r) on both sides."""
    def side(body, r):
        world = body < 0
        idx = np.maximum(body, 0)
        lever = quat.rotate(q[idx], r)
        p = np.where(world[:, None], r, x[idx] + lever)
        return p, np.where(world[:, None], 0.0, lever)
    pa, la = side(j.a, j.ra)
    pb, lb = side(j.b, j.rb)
    return pa, la, pb, lb


def _directions(j: Joints, d: np.ndarray):
    """Per joint, its constraint rows' directions: (K, 3, 3), unused rows zero, and the
    row offsets of each joint in the stacked system."""
    dirs = np.zeros((len(j.kind), 3, 3))
    ball = j.kind == BALL
    dirs[ball] = np.eye(3)
    length = np.linalg.norm(d, axis=1)
    n = d / np.maximum(length, 1e-12)[:, None]
    dirs[~ball, 0] = n[~ball]
    offsets = np.concatenate([[0], np.cumsum(j.rows)])
    return dirs, offsets


def _used(j: Joints) -> np.ndarray:
    """(K, 3) which of a joint's three row slots it uses."""
    used = np.zeros((len(j.kind), 3), dtype=bool)
    used[:, 0] = True
    used[j.kind == BALL] = True
    used[j.kind == ALIGN, 1] = True
    return used


def violation(j: Joints, x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The stacked constraint values C (ball: 3 numbers, distance: 1, align: 2)."""
    pa, _, pb, _ = anchors(j, x, q)
    d = pa - pb
    ball, dist, align = j.kind == BALL, j.kind == DISTANCE, j.kind == ALIGN
    out = np.where(ball[:, None], d, 0.0)
    out[dist, 0] = np.linalg.norm(d[dist], axis=1) - j.length[dist]
    if np.any(align):
        a, p1, p2 = _axes(j, q)
        out[align, 0] = np.sum(a * p1, axis=1)[align]
        out[align, 1] = np.sum(a * p2, axis=1)[align]
    return out[_used(j)]


def joint_gaps(j: Joints, x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Per joint, how far it is from holding: metres (ball, distance; an align joint's
    axis error counts as 0 here, its ball half carries the gap)."""
    pa, _, pb, _ = anchors(j, x, q)
    d = np.linalg.norm(pa - pb, axis=1)
    return np.select([j.kind == BALL, j.kind == DISTANCE], [d, np.abs(d - j.length)], 0.0)


def jacobian(j: Joints, x: np.ndarray, q: np.ndarray, n_bodies: int):
    """The (rows, 6 N) sparse Jacobian dC/d[v, w] at (x, q), assembled without Python loops:
    row e of a joint gives e . v + (lever x e) . w on side a, minus the same on side b."""
    pa, la, pb, lb = anchors(j, x, q)
    dirs, offsets = _directions(j, pa - pb)
    used = _used(j)
    align = j.kind == ALIGN
    if np.any(align):  # rows (w_a - w_b) . (a x p): no translation part
        a, p1, p2 = _axes(j, q)
        align_rot = np.stack([np.cross(a, p1), np.cross(a, p2), np.zeros_like(a)], axis=1)
    row_of = offsets[:-1, None] + np.arange(3)[None, :]             # (K, 3)
    rows, cols, vals = [], [], []
    for body, lever, sign in ((j.a, la, 1.0), (j.b, lb, -1.0)):
        live = used & (body >= 0)[:, None]                             # (K, 3)
        rot = np.cross(lever[:, None, :], dirs)                        # (K, 3 rows, 3)
        trans = dirs.copy()
        if np.any(align):
            rot[align] = align_rot[align]
            trans[align] = 0.0
        block = sign * np.concatenate([trans, rot], axis=2)            # (K, 3, 6)
        col = 6 * np.maximum(body, 0)[:, None, None] + np.arange(6)[None, None, :]
        rows.append(np.broadcast_to(row_of[:, :, None], block.shape)[live].reshape(-1))
        cols.append(np.broadcast_to(col, block.shape)[live].reshape(-1))
        vals.append(block[live].reshape(-1))
    import scipy.sparse as sp  # only physics scenes pay for importing scipy

    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(int(offsets[-1]), 6 * n_bodies))
