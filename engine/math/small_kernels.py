"""engine.math.small's quaternion helpers compiled (numba, cached) for the compiled loops
that take quaternions as (x, y, z, w) tuples: the same functions, one dispatcher each,
imported only by those kernels (so engine.math stays free of numba at import)."""

from __future__ import annotations

from numba import njit

from engine.math import small

qmul = njit(cache=True)(small.qmul)
qconj = njit(cache=True)(small.qconj)
rotate = njit(cache=True)(small.rotate)
cross = njit(cache=True)(small.cross)
dot = njit(cache=True)(small.dot)
