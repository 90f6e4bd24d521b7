"""A number or a vector checked as a user gives it (World calls, motor specs): a bad one
is one ValueError line naming what it is for, never numpy's message or a traceback. It
imports nothing of the engine, so any physics module may use it."""

from __future__ import annotations

import numpy as np


def vector(value, n: int, what: str) -> np.ndarray:
    """`value` as n finite floats (ValueError, one line, naming `what`, for anything else)."""
    try:
        out = np.asarray(value, dtype=float).reshape(-1)
    except (ValueError, TypeError):
        out = np.zeros(0)
    if out.shape != (n,) or not np.all(np.isfinite(out)):
        raise ValueError(f"{what} must be {n} finite numbers (got {value!r})")
    return out


def number(value, what: str) -> float:
    """`value` as a float (ValueError, one line, naming `what`, where it is not a number)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{what} must be a number (got {value!r})")
    return float(value)
