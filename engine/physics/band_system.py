"""The joints' linear system (J W J^T) x = rhs on a sparsity pattern fixed at load.

Rows that share a body couple; everything else is zero. The rows are reordered once by
reverse Cuthill-McKee so a chain, a bridge or any graph of joints with few neighbours
gives a narrow band, and each step fills the band with numpy (one product per pair of
coupled row sides) and solves it with LAPACK's banded Cholesky. Nothing sparse is
rebuilt per step, and the cost grows linearly with the number of joints.

The Jacobian is kept as blocks: `jb[r, s]` is row r's 6-vector on its side s (0: body
a, 1: body b) over that body's generalised velocity [v, w]; `body[r, s]` names the body,
-1 the world (the world's padded row of velocities and inverse masses is zero).
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.linalg import lapack

from engine.core.system import log
from engine.physics.bodies import pad_zero

_PBTRF, _PBTRS, _GBSV = lapack.dpbtrf, lapack.dpbtrs, lapack.dgbsv   # LAPACK itself: the wrappers cost more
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
    order: np.ndarray      # (R,) band position -> row
    where: np.ndarray      # (R,) row -> band position
    band: int              # lower bandwidth
    ri: np.ndarray         # per coupled pair: the later row and its side ...
    si: np.ndarray
    rj: np.ndarray         # ... and the earlier row (or the same) and its side
    sj: np.ndarray
    flat: np.ndarray       # index into the (band + 1, R) lower band storage
    full: tuple            # every ordered pair (row i, side, row j, side, index into the
                           # (2 band + 1, R) general band storage), for unsymmetric products

    @property
    def rows(self) -> int:
        return len(self.body)

    @cached_property
    def jointed(self) -> np.ndarray:
        """The bodies any row acts on."""
        return np.unique(self.body[self.body >= 0])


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
    full_band = int(np.abs(pi - pj).max()) if len(pi) else 0
    full = (pr[:, 0], pr[:, 1], pr[:, 2], pr[:, 3], (full_band + pi - pj) * n_rows + pj)
    lower = pi >= pj
    pr, pi, pj = pr[lower], pi[lower], pj[lower]
    band = int((pi - pj).max()) if len(pi) else 0
    return Pattern(body, n_bodies, order, where, band, pr[:, 0], pr[:, 1], pr[:, 2], pr[:, 3],
                   (pi - pj) * n_rows + pj, full)


def weighted(p: Pattern, jb: np.ndarray, inv_mass: np.ndarray, inv_inertia: np.ndarray) -> np.ndarray:
    """W J^T as blocks: each row side's 6-vector through its body's inverse mass and
    world-frame inverse inertia (zero on the world side)."""
    im = pad_zero(inv_mass)[p.body]                                     # (R, 2)
    ii = pad_zero(inv_inertia)[p.body]                                  # (R, 2, 3, 3)
    out = np.empty_like(jb)
    out[..., :3] = im[..., None] * jb[..., :3]
    out[..., 3:] = np.einsum("rsij,rsj->rsi", ii, jb[..., 3:])
    return out


def times(p: Pattern, jb: np.ndarray, u: np.ndarray) -> np.ndarray:
    """J u for generalised velocities u (N, 6)."""
    return np.einsum("rsk,rsk->r", jb, pad_zero(u)[p.body])


def spread(p: Pattern, blocks: np.ndarray, x: np.ndarray) -> np.ndarray:
    """sum_r blocks[r, s] x[r] onto each body: J^T x (or W J^T x from weighted blocks), (N, 6)."""
    n = p.n_bodies
    target = np.where(p.body < 0, n, p.body)[:, :, None] * 6 + np.arange(6)
    vals = blocks * x[:, None, None]
    return np.bincount(target.ravel(), vals.ravel(), minlength=6 * (n + 1)).reshape(n + 1, 6)[:n]


def factor(p: Pattern, jb: np.ndarray, wjb: np.ndarray):
    """Factorise J W J^T; returns solve(rhs) in row order. A singular or over-constrained
    system (a pivot under 1e-10 of its diagonal) is regularised, with one warning."""
    n = p.rows
    if n == 0:
        return lambda rhs: np.zeros(0)
    vals = np.einsum("pk,pk->p", jb[p.ri, p.si], wjb[p.rj, p.sj])
    ab = np.bincount(p.flat, vals, minlength=(p.band + 1) * n).reshape(p.band + 1, n)
    diag = ab[0].copy()
    chol, info = _PBTRF(ab, lower=1)
    ok = info == 0 and bool(np.all(chol[0] ** 2 > 1e-10 * np.maximum(diag, 1e-300)))
    if not ok:
        if not _warned["singular"]:
            log.warning("physics: the constraint system is singular or over-constrained; regularised")
            _warned["singular"] = True
        ab = ab.copy()
        ab[0] += 1e-9 * max(float(np.abs(diag).max()), 1e-30) + 1e-300
        chol, info = _PBTRF(ab, lower=1)
        if info != 0:  # non-finite input: the NaN stop reports it
            return lambda rhs: np.full(n, np.nan)

    def solve(rhs: np.ndarray) -> np.ndarray:
        return _PBTRS(chol, rhs[p.order], lower=1)[0][p.where]

    return solve


def factor_general(p: Pattern, jl: np.ndarray, wjr: np.ndarray):
    """Solve with the unsymmetric J_l W J_r^T (two Jacobians on the same pattern: Newton's
    matrix when the rows have moved since J_r), by banded LU; returns solve(rhs)."""
    n = p.rows
    ri, si, rj, sj, flat = p.full
    vals = np.einsum("pk,pk->p", jl[ri, si], wjr[rj, sj])
    ab = np.bincount(flat, vals, minlength=(2 * p.band + 1) * n).reshape(2 * p.band + 1, n)

    def solve(rhs: np.ndarray) -> np.ndarray:
        # dgbsv wants kl extra rows above the band for the LU's fill-in
        work = np.zeros((3 * p.band + 1, n))
        work[p.band:] = ab
        x, info = _GBSV(p.band, p.band, work, rhs[p.order])[2:4]
        return x[p.where] if info == 0 else np.full(n, np.nan)

    return solve
