"""One exact island's rows as a system: the contacts' and limits' row triples (normal
and two tangents, as engine.physics.pgs.prepare builds them) and the joints' rows
after them, held as the solver's one row structure (engine.physics.rows.Rows: each
row's two sides, body, J's part and W J^T's part, and its bounds) with their Delassus
matrix K = J W J^T over the island's own bodies (the world padded as the last). The
direct solve, the Gauss-Seidel passes and the push-out on it are compiled
(engine.physics.island_kernel); engine.physics.contacts_exact decides what to solve (a
ragdoll's island, engine.physics.coupled_kernel.island, holds the same fields inside
its one compiled call).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.physics import rows as rw

ITERATIONS = 30      # Gauss-Seidel passes at most, where the direct answer of contacts alone slides
TOLERANCE = 1e-9     # ... until no impulse changes by more than this (N s)


@dataclass
class IslandSystem:
    """An island's rows (engine.physics.rows.Rows in the sides form, the world padded as
    body N) and their K."""

    rows: rw.Rows      # contacts' and limits' triples (NORMAL, FRICTION / LIMIT), then JOINT rows
    k: np.ndarray      # (R, R) J W J^T
    m: int             # contacts and limits, three rows each, before the joints' rows
    bodies: int        # N + 1

    @property
    def body(self) -> np.ndarray:
        """(R, 2) the body on each side."""
        return self.rows.body

    @property
    def jac(self) -> np.ndarray:
        """(R, 2, 6) J's part on each side."""
        return self.rows.jac

    @property
    def wjt(self) -> np.ndarray:
        """(R, 2, 6) W J^T's part on each side."""
        return self.rows.wjt

    @property
    def mu(self) -> np.ndarray:
        """(m,) each contact's friction (a limit's 0), as its tangent rows' bounds hold it."""
        return self.rows.mu[1:3 * self.m:3]

    def speeds(self, u: np.ndarray) -> np.ndarray:
        """J u: every row's velocity from the bodies' stacked (6 (N + 1),) velocities."""
        from engine.physics.island_kernel import speeds

        return speeds(self.body, self.jac, u.reshape(-1, 6))

    def change(self, lam: np.ndarray) -> np.ndarray:
        """W J^T lambda: the impulses' velocity change, stacked (6 (N + 1),)."""
        from engine.physics.island_kernel import change

        return change(self.body, self.wjt, lam, self.bodies).reshape(-1)

    def settle(self, target: np.ndarray, u: np.ndarray, strict: bool) -> np.ndarray | None:
        """The velocity change that brings the contacts' rows (no joints' rows) to
        `target` from u (kept as the rows' targets, the impulses as their lam): the direct
        answer where it stays inside every friction disc, else Gauss-Seidel from it
        clipped (ITERATIONS passes), or None where `strict`."""
        from engine.physics import island_kernel as ik

        self.rows.target[:len(target)] = target
        rhs = target - self.speeds(u)
        lam = ik.direct(self.k, rhs, self.m, 3, 0)
        mu = np.ascontiguousarray(self.mu)
        if not ik.in_cones(lam, self.m, mu):
            if strict:
                return None
            lam = ik.clip(lam, self.m, mu)
            ik.gauss_seidel(self.body, self.jac, self.wjt, self.k, rhs, lam, self.m, mu, ITERATIONS, TOLERANCE,
                            self.bodies)
        self.rows.lam[:] = lam
        return self.change(lam)

    def push(self, bias: np.ndarray) -> np.ndarray:
        """Split impulses: pseudo-velocities (N + 1, 6) that move each contact's (and
        limit's) normal row by `bias`, the joints' rows held at 0."""
        from engine.physics.island_kernel import push

        return push(self.body, self.wjt, self.k, np.ascontiguousarray(bias, dtype=float), self.m, self.bodies)


def system(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m: np.ndarray, inv_i: np.ndarray, n_b: int,
           joint_rows=None) -> IslandSystem:
    """The contacts' and limits' rows (as engine.physics.contacts_exact._rows lays them
    out) with the joints' (`joint_rows`: blocks (R, 2, 6) and bodies (R, 2), -1 the
    world; None: none) after them, over n_b bodies and the world padded as body n_b."""
    from engine.physics import island_kernel as ik

    jb, body = joint_rows if joint_rows is not None else (np.zeros((0, 2, 6)), np.zeros((0, 2), dtype=np.int64))
    side = np.where(body < 0, n_b, body).astype(np.int64)
    rows = ik.sides(ia.astype(np.int64), ib.astype(np.int64), lin, ang_a, ang_b, resp_a, resp_b, inv_m,
                    np.ascontiguousarray(jb), side, np.ascontiguousarray(inv_i))
    return of(*rows, ik.delassus(*rows), len(ia), len(ia), np.zeros(len(ia)), n_b + 1)


def of(body: np.ndarray, jac: np.ndarray, wjt: np.ndarray, k: np.ndarray, nc: int, m: int, mu: np.ndarray,
       bodies: int) -> IslandSystem:
    """The IslandSystem of rows' sides (nc contacts' triples, then m - nc limits', then
    the joints' rows) and their K: kinds, and the bounds (row_sweep.contact_bounds: a
    normal pushing only, its tangents in the disc of mu (m,) times it, the joints free)."""
    from engine.physics.row_sweep import contact_bounds

    n = len(body)
    kind = np.full(n, rw.JOINT, dtype=np.int64)
    kind[0:3 * nc:3] = rw.NORMAL
    kind[1:3 * nc:3] = kind[2:3 * nc:3] = rw.FRICTION
    kind[3 * nc:3 * m] = rw.LIMIT
    lo, hi, bound, mus = contact_bounds(n, m, np.ascontiguousarray(mu, dtype=float))
    return IslandSystem(rw.Rows(kind, body, jac, wjt, np.zeros(n), np.zeros(n), lo, hi, bound, mus, np.zeros(n)), k,
                        m, bodies)
