"""Path point files: one `x y z` point a line (metres), `#` starts a comment. A line that
is not three numbers is an error naming the line; fewer than 2 points, or NaN, too.
A point equal to the one before it is skipped with a warning (it would make a segment of
zero length)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from engine.core.system import log
from engine.errors import EngineError


def load_points(path: str | Path) -> np.ndarray:
    """(n, 3) points from a path file."""
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise EngineError("path points file not found", file) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise EngineError(f"cannot read path points: {exc}", file) from None
    pts: list[tuple[float, float, float]] = []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.replace(",", " ").split()
        try:
            xyz = tuple(float(v) for v in parts)
        except ValueError:
            raise EngineError(f"expected three numbers 'x y z', got {line!r}", file, lineno) from None
        if len(xyz) != 3:
            raise EngineError(f"expected three numbers 'x y z', got {len(xyz)}", file, lineno)
        if not all(math.isfinite(v) for v in xyz):
            raise EngineError(f"NaN or infinite coordinate in {line!r}", file, lineno)
        if pts and np.allclose(xyz, pts[-1], atol=1e-9, rtol=0):
            log.warning("%s:%d: point repeats the one before it; skipped", file, lineno)
            continue
        pts.append(xyz)
    if len(pts) < 2:
        raise EngineError(f"a path needs at least 2 distinct points, found {len(pts)}", file)
    return np.array(pts)
