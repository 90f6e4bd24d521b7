"""The direct solve both exact contact paths share (engine.physics.contacts_exact per
island, engine.physics.contacts_coupled with the joints' rows): K lambda = rhs on the
active rows with an active set for contacts that would pull, and the friction disc's
test (the clip into it: engine.physics.solver.clip)."""

from __future__ import annotations

import numpy as np

REGULARISE = 1e-9    # of the mean diagonal: picks the least-norm share of redundant rows


def direct(kmat: np.ndarray, rhs: np.ndarray, m: int, normal_only: bool = False, extra: int = 0) -> np.ndarray:
    """lambda with K lambda = rhs on the active rows, normal impulses >= 0: contacts whose
    normal impulse comes out negative are dropped and the rest solved again. `extra`
    rows after the contacts' are equalities (joints: engine.physics.contacts_coupled),
    always active."""
    per = 1 if normal_only else 3
    active = np.ones(m, dtype=bool)
    lam = np.zeros(per * m + extra)
    eps = REGULARISE * max(float(np.trace(kmat)) / len(kmat), 1e-30)
    for _ in range(m + 1):
        rows = np.flatnonzero(np.concatenate([np.repeat(active, per), np.ones(extra, dtype=bool)]))
        lam[:] = 0.0
        if not len(rows):
            break
        sub = kmat[np.ix_(rows, rows)] + eps * np.eye(len(rows))
        try:
            lam[rows] = np.linalg.solve(sub, rhs[rows])
        except np.linalg.LinAlgError:  # exactly singular (or non-finite): the least-squares answer
            lam[rows] = np.linalg.lstsq(sub, rhs[rows], rcond=None)[0]
        pulling = active & (lam[0:per * m:per] < 0.0)
        if not np.any(pulling):
            break
        active &= ~pulling
    return lam


def in_cones(lam: np.ndarray, mu: np.ndarray) -> bool:
    """Every contact's friction inside its disc, |lambda_t| <= mu lambda_n (with a hair of
    tolerance)."""
    return bool(np.all(np.hypot(lam[1::3], lam[2::3]) <= mu * lam[0::3] + 1e-12))
