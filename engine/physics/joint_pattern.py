"""The sparsity pattern of the joints' linear system (J W J^T) x = rhs, fixed at load.

Rows that share a body couple; everything else is zero. The rows' elimination order and
the factor's entries are fixed here once (engine.physics.elimination: least fill, so a
tree of joints fills nothing and factors in O(n), as a chain or a bridge does). Each step
the compiled kernels (engine.physics.joint_kernels) sum one product per pair of coupled
row sides into those entries and factor there: Cholesky for J W J^T, and LU on the same
entries for SHAKE's Newton matrix J(now) W J(then)^T, which shares its pattern. Nothing is
rebuilt per step.

The Jacobian is kept as blocks: `jb[r, s]` is row r's 6-vector on its side s (0: body
a, 1: body b) over that body's generalised velocity [v, w]; `body[r, s]` names the body,
-1 the world (the world's padded row of velocities and inverse masses is zero).
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from engine.core.system import log
from engine.physics import elimination
from engine.physics.elimination import Shape

_warned = {"singular": False}


@contextmanager
def quiet():
    """No singular-system warning inside (a caller that reports the outcome itself)."""
    was = _warned["singular"]
    _warned["singular"] = True
    try:
        yield
    finally:
        _warned["singular"] = was


@dataclass
class Pattern:
    """Which row sides meet on a body, and which factor entry each product adds into."""

    body: np.ndarray       # (R, 2) body per row side, -1 the world
    n_bodies: int
    pairs: tuple           # every ordered pair of row sides on one body: (row i, side, row j, side)
    factor: Shape          # the factor's order and entries
    slot: np.ndarray       # per pair, its factor entry (L's below the diagonal, U's above it, by the rows' order)

    @property
    def rows(self) -> int:
        return len(self.body)

    @cached_property
    def jointed(self) -> np.ndarray:
        """The bodies any row acts on."""
        return np.unique(self.body[self.body >= 0])


def singular() -> None:
    """Warn once per run (not inside `quiet`) that a system was regularised."""
    if not _warned["singular"]:
        log.warning("physics: the constraint system is singular or over-constrained; regularised")
        _warned["singular"] = True


def pattern(body: np.ndarray, n_bodies: int) -> Pattern:
    """Build the pattern for rows whose sides act on `body` (R, 2)."""
    body = np.asarray(body, dtype=int).reshape(-1, 2)
    sides = [[] for _ in range(n_bodies)]
    for r in range(len(body)):
        for s in (0, 1):
            if body[r, s] >= 0:
                sides[body[r, s]].append((r, s))
    pairs = [(r1, s1, r2, s2) for entries in sides for (r1, s1) in entries for (r2, s2) in entries]
    pr = np.array(pairs, dtype=int).reshape(-1, 4)
    shape = elimination.shape(body)
    return Pattern(body, n_bodies, (pr[:, 0], pr[:, 1], pr[:, 2], pr[:, 3]), shape,
                   elimination.entries(shape, pr[:, 0], pr[:, 2]))
