"""The one solver of engine.physics.rows' rows: the system (J W J^T + soft) lambda = rhs
of an island's rows, bounded row by row (lo <= lambda <= hi, or a contact's two
friction rows inside the disc of radius mu times its normal row's impulse: the one
friction model of every contact solve, iterative or direct).

Solved directly first (a dense factor of the whole system: exact where no bound is
active, as a jointed chain or a motor inside its torque needs); where the direct
answer leaves a bound, projected Gauss-Seidel on the same matrix takes over, started
from the direct answer clipped into the bounds (engine.physics.solver_kernels, compiled).
"""

from __future__ import annotations

import numpy as np

ITERATIONS = 200   # Gauss-Seidel passes at most, where the direct answer leaves a bound
TOLERANCE = 1e-10  # impulse change (N s) under which the passes stop
REGULARISE = 1e-12  # of the mean diagonal: rows the joints block entirely stay solvable


def clip(lam: np.ndarray, lo: np.ndarray, hi: np.ndarray, bound: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """lambda inside its bounds: [lo, hi], or, for the rows bound to one row (a contact's
    two friction rows), inside the disc of radius mu times that row's impulse (the
    sweeps' projection, engine.physics.row_sweep.project)."""
    from engine.physics.row_sweep import project

    f = np.ascontiguousarray
    return project(f(lam, dtype=float), f(lo, dtype=float), f(hi, dtype=float), f(bound, dtype=np.int64),
                   f(mu, dtype=float))


def bounded(k: np.ndarray, rhs: np.ndarray, lo: np.ndarray, hi: np.ndarray, bound: np.ndarray, mu: np.ndarray,
            iterations: int = ITERATIONS, tol: float = TOLERANCE) -> np.ndarray:
    """lambda with K lambda = rhs under the bounds: the direct answer where it is inside
    them, else Gauss-Seidel from it clipped (compiled: engine.physics.solver_kernels.
    direct_then_pgs, which the motors' compiled stage calls too)."""
    from engine.physics.solver_kernels import direct_then_pgs

    f = np.ascontiguousarray
    return direct_then_pgs(f(k, dtype=float), f(rhs, dtype=float), f(lo, dtype=float), f(hi, dtype=float),
                           f(bound, dtype=np.int64), f(mu, dtype=float), REGULARISE, iterations, tol)
