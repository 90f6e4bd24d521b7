"""The sparsity pattern of the joints' linear system (J W J^T) x = rhs, fixed at load.

Rows that share a body couple; everything else is zero. The rows are reordered once by
reverse Cuthill-McKee so a chain, a bridge or any graph of joints with few neighbours
gives a narrow band; each step the compiled kernels (engine.physics.joint_kernels) fill
the band (one product per pair of coupled row sides) and solve it by Cholesky within
the band's envelope (each row from its first coupled column), or banded LU for SHAKE's
unsymmetric Newton matrix. Nothing sparse is rebuilt per step, and the cost grows
linearly with the number of joints.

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
    """Which row sides meet on a body, and where their products land in the band."""

    body: np.ndarray       # (R, 2) body per row side, -1 the world
    n_bodies: int
    where: np.ndarray      # (R,) row -> band position
    band: int              # lower bandwidth
    ri: np.ndarray         # per coupled pair: the later row and its side ...
    si: np.ndarray
    rj: np.ndarray         # ... and the earlier row (or the same) and its side
    sj: np.ndarray
    full: tuple            # every ordered pair (row i, side, row j, side), for unsymmetric products
    first: np.ndarray      # (R,) per band row, its first coupled band column: the factor's envelope
    last: np.ndarray       # (R,) per band column, the last band row whose envelope reaches it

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
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    body = np.asarray(body, dtype=int).reshape(-1, 2)
    n_rows = len(body)
    sides = [[] for _ in range(n_bodies)]
    for r in range(n_rows):
        for s in (0, 1):
            if body[r, s] >= 0:
                sides[body[r, s]].append((r, s))
    pairs = [(r1, s1, r2, s2) for entries in sides for (r1, s1) in entries for (r2, s2) in entries]
    pr = np.array(pairs, dtype=int).reshape(-1, 4)
    if n_rows:
        graph = csr_matrix((np.ones(len(pr)), (pr[:, 0], pr[:, 2])), shape=(n_rows, n_rows))
        order = np.asarray(reverse_cuthill_mckee(graph, symmetric_mode=True), dtype=int)
    else:
        order = np.zeros(0, dtype=int)
    where = np.empty_like(order)
    where[order] = np.arange(n_rows)
    pi, pj = where[pr[:, 0]], where[pr[:, 2]]
    full = (pr[:, 0], pr[:, 1], pr[:, 2], pr[:, 3])
    lower = pi >= pj
    pr, pi, pj = pr[lower], pi[lower], pj[lower]
    band = int((pi - pj).max()) if len(pi) else 0
    first, last = envelope(pi, pj, n_rows)
    return Pattern(body, n_bodies, where, band, pr[:, 0], pr[:, 1], pr[:, 2], pr[:, 3], full, first, last)


def envelope(pi: np.ndarray, pj: np.ndarray, n_rows: int) -> tuple[np.ndarray, np.ndarray]:
    """The band's envelope from its coupled pairs (band row pi >= column pj): each row's
    first column and each column's last row reaching it. Cholesky fills nothing left of a
    row's first column, so the kernels skip only exact zeros there: a tree of joints (a
    ragdoll) factors in a fraction of its band's cost, with the band loops' answer."""
    first = np.arange(n_rows)
    np.minimum.at(first, pi, pj)
    last = np.arange(n_rows)
    for i in range(n_rows):   # row i reaches columns first[i]..i
        last[first[i]:i] = np.maximum(last[first[i]:i], i)
    return first, last
