"""The solver's rows: one struct-of-arrays for every kind of constraint row (contact
normal, friction, joint, limit, motor), so the solvers (engine.physics.solver's dense
one for the motors, engine.physics.row_sweep's sparse sweep for the iterative contact
islands, engine.physics.pgs, and the direct islands' solve and sweep, engine.physics.
island_kernel) read them all by the same fields. The compiled sub-steps
(engine.physics.iterative_kernel, engine.physics.coupled_kernel.island) pass the same
fields as arrays, without building the object.

Rows are held in the sides form, the contact islands' layout (engine.physics.
island_kernel.sides): row r acts on bodies body[r, 0] and body[r, 1] (the world -1,
or, where the solver pads the velocities with the world's zero row, that row's index N:
the contact islands', engine.physics.pgs.rows),
with J's six numbers jac[r, s] (linear, then angular) on each side s, so its velocity
is jac[r, 0] . u[body[r, 0]] + jac[r, 1] . u[body[r, 1]] for the bodies' (N, 6)
velocities; wjt[r, s] is W J^T's part on the same side (a unit impulse's velocity
change of that body; `weigh` fills it). The solver drives a row to `target` (m/s or
rad/s) with compliance `soft` (impulse per unit of velocity error: 0 is rigid; a
spring's implicit softness from its stiffness and damping, engine.physics.motors),
keeping the accumulated impulse `lam` in [lo, hi], or, where `bound` names another row,
within mu times that row's impulse (friction bounded by its contact's normal row; two
neighbouring friction rows bound to one normal row share a disc: row_sweep.project).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

NORMAL, FRICTION, JOINT, LIMIT, MOTOR = range(5)
KIND_NAMES = ("contact normal", "friction", "joint", "limit", "motor")


@dataclass
class Rows:
    """R rows of the solver, field by field (see the module's docstring)."""

    kind: np.ndarray     # (R,) NORMAL, FRICTION, JOINT, LIMIT or MOTOR
    body: np.ndarray     # (R, 2) the body on each side, -1 (or the padded N) the world
    jac: np.ndarray      # (R, 2, 6) J's part on each side: linear, angular
    wjt: np.ndarray      # (R, 2, 6) W J^T's part on each side (zero on the world's)
    target: np.ndarray   # (R,) the velocity the row is driven to
    soft: np.ndarray     # (R,) compliance, added to the row's diagonal of J W J^T
    lo: np.ndarray       # (R,) impulse bounds (N s or N m s)
    hi: np.ndarray       # (R,)
    bound: np.ndarray    # (R,) the row whose impulse times mu bounds this one, -1: lo and hi
    mu: np.ndarray       # (R,) friction coefficient of a bounded row
    lam: np.ndarray      # (R,) accumulated impulse

    def __len__(self) -> int:
        return len(self.kind)


def empty(n: int = 0) -> Rows:
    """n rows of nothing: rigid, unbounded, no impulse, on the world (fill the fields
    that matter)."""
    return Rows(np.full(n, JOINT, dtype=np.int64), np.full((n, 2), -1, dtype=np.int64), np.zeros((n, 2, 6)),
                np.zeros((n, 2, 6)), np.zeros(n), np.zeros(n), np.full(n, -np.inf), np.full(n, np.inf),
                np.full(n, -1, dtype=np.int64), np.zeros(n), np.zeros(n))


def concat(parts: list[Rows]) -> Rows:
    """Rows of several sets end to end (a `bound` index shifted with its set)."""
    if not parts:
        return empty()
    shift = np.cumsum([0] + [len(p) for p in parts[:-1]])
    out = {}
    for f in fields(Rows):
        vals = [getattr(p, f.name) for p in parts]
        if f.name == "bound":
            vals = [np.where(v >= 0, v + s, -1) for v, s in zip(vals, shift, strict=True)]
        out[f.name] = np.concatenate(vals)
    return Rows(**out)
