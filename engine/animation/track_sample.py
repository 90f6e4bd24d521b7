"""One track sampled in numpy at any times, of any width: a morph clip's weights (M per
key) and the few blend-slot tracks the packed sampler does not read one by one. Poses of
whole clips go through the compiled sampler (`pool_kernels.sample_clip`)."""

from __future__ import annotations

import numpy as np

from engine.animation.sampling import Track
from engine.math import quat


def sample_track(tr: Track, t: np.ndarray) -> np.ndarray:
    """(C, *t.shape, dim) values of one track at times t (clamped to its keys)."""
    keys = tr.times
    n = len(keys)
    if n == 1:
        v = tr.values[:, 0, 1] if tr.interpolation == "CUBICSPLINE" else tr.values[:, 0]
        return np.repeat(v[:, None], t.size, axis=1).reshape(v.shape[:1] + t.shape + v.shape[1:])
    tc = np.minimum(np.maximum(t, keys[0]), keys[-1])
    i = np.minimum(np.searchsorted(keys, tc, side="right") - 1, n - 2)
    if tr.interpolation == "STEP":
        return tr.values[:, np.where(tc >= keys[-1], n - 1, i)]
    t0 = keys[i]
    dt = keys[i + 1] - t0
    u = ((tc - t0) / dt)[..., None]
    if tr.interpolation == "LINEAR":
        a, b = tr.values[:, i], tr.values[:, i + 1]
        if tr.path == "rotation":  # slerp with the precomputed angle: exact at u = 0 and 1
            theta, inv = tr.theta[:, i], tr.inv_sin[:, i]
            return np.sin((1.0 - u) * theta) * inv * a + np.sin(u * theta) * inv * b
        return a + (b - a) * u
    return _cubic(tr, i, u, dt)


def _cubic(tr: Track, i, u, dt) -> np.ndarray:
    """CUBICSPLINE: p(u) = h00 v0 + h10 dt b0 + h01 v1 + h11 dt a1 (glTF appendix C)."""
    v0, b0 = tr.values[:, i, 1], tr.values[:, i, 2]
    v1, a1 = tr.values[:, i + 1, 1], tr.values[:, i + 1, 0]
    u2, u3 = u * u, u * u * u
    d = dt[..., None]
    p = ((2 * u3 - 3 * u2 + 1) * v0 + (u3 - 2 * u2 + u) * d * b0 + (-2 * u3 + 3 * u2) * v1
         + (u3 - u2) * d * a1)
    if tr.path == "rotation":
        p = quat.normalize(p)
    return p
