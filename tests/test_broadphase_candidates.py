"""The broadphase's one compiled call a step (SweepAndPrune.candidates: bounds, the kept
order, the sweep, the never-colliding pairs left out inside it) against brute force over
every pair's bounds, kept between calls while the bodies move, with one margin for all
and one per body (sleep's wake test grows each body's by its travel)."""

from __future__ import annotations

import numpy as np

from engine.math import quat
from engine.physics.broadphase import SweepAndPrune, bounds
from engine.physics.shapes import BOX, CAPSULE, SPHERE


def _brute(kind, half, radius, height, x, rot, margin, inv_mass, group, skip) -> list[tuple[int, int]]:
    lo, hi = bounds(kind, half, radius, height, x, rot, margin)
    i, j = np.triu_indices(len(kind), 1)
    over = np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)
    moving = inv_mass > 0
    ok = over & (moving[i] | moving[j]) & ~((group[i] >= 0) & (group[i] == group[j]))
    return sorted({(a, b) for a, b in zip(i[ok].tolist(), j[ok].tolist(), strict=True)} - skip)


def test_candidates_are_the_overlapping_bounds_in_key_order():
    n = 120
    rng = np.random.default_rng(11)
    kind = rng.choice([SPHERE, BOX, CAPSULE], n)
    half, radius = rng.uniform(0.05, 0.3, (n, 3)), rng.uniform(0.05, 0.2, n)
    height, x = rng.uniform(0.0, 0.4, n), rng.uniform(-1.2, 1.2, (n, 3))
    inv_mass = np.where(rng.uniform(size=n) < 0.15, 0.0, 1.0)
    group = np.where(np.arange(n) < 8, 0, -1)
    sap = SweepAndPrune(n, frozenset())
    rot = quat.to_matrix(quat.normalize(rng.normal(size=(n, 4))))
    first = _brute(kind, half, radius, height, x, rot, 1e-3, inv_mass, group, frozenset())
    skip = frozenset(first[::3])   # a third of the touching pairs never collide (joined)
    sap.set_skip(skip)
    seen = 0
    for step in range(6):
        margin = 1e-3 if step % 2 == 0 else rng.uniform(0.0, 0.05, n)
        got = sap.candidates(kind, half, radius, height, x, rot, margin, inv_mass, group)
        want = _brute(kind, half, radius, height, x, rot, margin, inv_mass, group, skip)
        assert got.dtype == np.int64 and got.shape == (len(want), 2)
        assert [tuple(p) for p in got.tolist()] == want   # the same pairs, sorted by (i, j)
        seen += len(want)
        x = x + rng.normal(scale=0.15, size=x.shape)   # bodies pass each other: the kept order re-sorts
        rot = quat.to_matrix(quat.normalize(rng.normal(size=(n, 4))))
    assert seen > 100 and len(skip) > 10


def test_no_pairs_when_every_touching_pair_is_joined():
    """A hanging chain's links touch only their joined neighbours: nothing comes out."""
    n = 10
    kind = np.full(n, CAPSULE)
    x = np.zeros((n, 3))
    x[:, 1] = -0.1 * np.arange(n)
    rot = np.tile(np.eye(3), (n, 1, 1))
    args = (kind, np.zeros((n, 3)), np.full(n, 0.012), np.full(n, 0.076), x, rot, 0.01, np.ones(n), np.full(n, -1))
    joined = frozenset((k, k + 1) for k in range(n - 1))
    assert len(SweepAndPrune(n, frozenset()).candidates(*args)) == n - 1
    assert SweepAndPrune(n, joined).candidates(*args).shape == (0, 2)
