"""The crowd's compiled pair loops (engine/animation/steering_kernels.py via
steering_batch) against plain numpy forms of the same rules, and analytic cases."""

from __future__ import annotations

import numpy as np
import pytest

from engine.animation.steering_batch import keep_apart, min_distance, separation
from engine.geom.grid import close_pairs


def _points(n: int = 400, side: float = 12.0, seed: int = 3):
    rng = np.random.default_rng(seed)
    x, z = rng.uniform(0, side, n), rng.uniform(0, side, n)
    return x, z, *close_pairs(x, z, 1.6)


def _separation_numpy(x, z, i, j, radius, gain):
    n = len(x)
    dx, dz = x[i] - x[j], z[i] - z[j]
    d = np.maximum(np.hypot(dx, dz), 1e-9)
    w = gain * np.maximum(0.0, radius - d) / (radius * d)
    return (np.bincount(i, dx * w, n) - np.bincount(j, dx * w, n),
            np.bincount(i, dz * w, n) - np.bincount(j, dz * w, n))


def _keep_apart_numpy(x, z, i, j, gap, iterations=3):
    n = len(x)
    near = np.hypot(x[i] - x[j], z[i] - z[j]) < gap + 0.1
    i, j = i[near], j[near]
    for _ in range(iterations):
        dx, dz = x[i] - x[j], z[i] - z[j]
        d = np.hypot(dx, dz)
        close = d < gap
        if not close.any():
            break
        a, b, dx, dz, d = i[close], j[close], dx[close], dz[close], np.maximum(d[close], 1e-9)
        k = 0.5 * (gap - d) / d
        x = x + np.bincount(a, dx * k, n) - np.bincount(b, dx * k, n)
        z = z + np.bincount(a, dz * k, n) - np.bincount(b, dz * k, n)
    return x, z


def test_separation_matches_numpy_form():
    x, z, i, j = _points()
    assert len(i) > 500
    got, want = separation(x, z, i, j, 1.2, 1.0), _separation_numpy(x, z, i, j, 1.2, 1.0)
    for g, w in zip(got, want, strict=True):
        assert np.abs(g - w).max() < 1e-12
    assert np.abs(got[0]).max() > 0.1   # pushes happened


def test_keep_apart_matches_numpy_form_and_leaves_inputs_alone():
    x, z, i, j = _points()
    x0, z0 = x.copy(), z.copy()
    got, want = keep_apart(x, z, i, j, 0.6), _keep_apart_numpy(x, z, i, j, 0.6)
    assert np.array_equal(x, x0) and np.array_equal(z, z0)
    for g, w in zip(got, want, strict=True):
        assert np.abs(g - w).max() < 1e-12
    assert np.abs(got[0] - x0).max() > 0.01   # some pairs were moved


def test_two_points_are_moved_to_the_gap_in_one_sweep():
    x, z = np.array([0.0, 0.3]), np.array([1.0, 1.0])
    i, j = np.array([0]), np.array([1])
    nx, nz = keep_apart(x, z, i, j, 0.6, iterations=1)
    assert nx.tolist() == pytest.approx([-0.15, 0.45], abs=1e-15) and nz.tolist() == [1.0, 1.0]
    px, pz = separation(x, z, i, j, 1.2, 2.0)   # gain (r - d) / r along the line: 2 * 0.9 / 1.2
    assert px.tolist() == pytest.approx([-1.5, 1.5], abs=1e-12) and pz.tolist() == [0.0, 0.0]


def test_min_distance_is_the_closest_pair_capped():
    x, z, i, j = _points()
    want = float(np.hypot(x[i] - x[j], z[i] - z[j]).min())
    assert min_distance(x, z, i, j, 5.0) == pytest.approx(want, abs=1e-12)
    assert min_distance(x, z, i, j, want / 2) == want / 2
    assert min_distance(x, z, i[:0], j[:0], 1.2) == 1.2
