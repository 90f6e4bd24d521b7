"""The solver's rows: one struct-of-arrays for every kind of constraint row (contact
normal, friction, joint, limit, motor), so one solver (engine.physics.solver) reads
them all by the same fields.

A row r acts on bodies a[r] and b[r] (-1: the world). Its velocity is
    lin_a . v_a + ang_a . w_a + lin_b . v_b + ang_b . w_b
(the Jacobian's four 3-vector parts). The solver drives it to `target` (m/s or rad/s)
with compliance `soft` (impulse per unit of velocity error: 0 is rigid; a spring's
implicit softness from its stiffness and damping, engine.physics.motors), keeping the
accumulated impulse `lam` in [lo, hi], or, where `bound` names another row, within
mu times that row's impulse (friction bounded by its contact's normal row).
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
    a: np.ndarray        # (R,) body a
    b: np.ndarray        # (R,) body b, -1 the world
    lin_a: np.ndarray    # (R, 3)
    ang_a: np.ndarray    # (R, 3)
    lin_b: np.ndarray    # (R, 3)
    ang_b: np.ndarray    # (R, 3)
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
    """n rows of nothing: rigid, unbounded, no impulse (fill the fields that matter)."""
    z3 = np.zeros((n, 3))
    return Rows(np.full(n, JOINT, dtype=np.int64), np.full(n, -1, dtype=np.int64), np.full(n, -1, dtype=np.int64),
                z3, z3.copy(), z3.copy(), z3.copy(), np.zeros(n), np.zeros(n), np.full(n, -np.inf),
                np.full(n, np.inf), np.full(n, -1, dtype=np.int64), np.zeros(n), np.zeros(n))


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
