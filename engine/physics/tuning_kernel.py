"""The position corrections of engine.physics.contact_tuning compiled (numba, cached):
one implementation behind both the numpy callers (through contact_tuning's wrappers)
and the exact islands' compiled sub-step (engine.physics.coupled_kernel)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def drift_into(x, inv_mass, dv, cap, h, moved):
    """x (N, 3) moved by h / 2 of each body's velocity change dv, dv capped at `cap`
    (|g| h) in size; moved[k] set for every body moved (contact_tuning.drift)."""
    for k in range(len(x)):
        size = np.sqrt(dv[k, 0] * dv[k, 0] + dv[k, 1] * dv[k, 1] + dv[k, 2] * dv[k, 2])
        if size > 0.0 and inv_mass[k] > 0.0:
            scale = min(1.0, cap / size)
            for e in range(3):
                x[k, e] += 0.5 * h * dv[k, e] * scale
            moved[k] = True


@njit(cache=True)
def bounded_into(pv, most, out):
    """Each row of pv (N, 3) scaled to at most `most` in size, into out
    (contact_tuning.bounded)."""
    for k in range(len(pv)):
        size = np.sqrt(pv[k, 0] * pv[k, 0] + pv[k, 1] * pv[k, 1] + pv[k, 2] * pv[k, 2])
        scale = min(1.0, most / max(size, 1e-300))
        for e in range(3):
            out[k, e] = pv[k, e] * scale
