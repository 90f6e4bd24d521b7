"""engine.physics.contact_rules (each contact's friction, restitution, bounce threshold
and push-out speed, compiled) against the numpy rules they stand in for, bit for bit:
restitution.thresholds, contact_tuning.push_speed, Colliders.pair_friction and the
larger of the two bodies' restitution, on random contacts (some against the world,
some deep, some apart, some exactly at the slop)."""

from __future__ import annotations

import numpy as np

from engine.physics.collide import Colliders
from engine.physics.contact_rules import iterative, pairs, speeds
from engine.physics.contact_tuning import BETA, BOUNCE_SPEED, PUSH_SPEED, SLOP, push_speed
from engine.physics.restitution import thresholds

TUNE = np.array([BOUNCE_SPEED, SLOP, BETA, PUSH_SPEED])


def test_the_compiled_rules_are_numpys_bit_for_bit():
    rng = np.random.default_rng(5)
    n, m, h = 30, 400, 1 / 240
    depth = rng.normal(scale=0.01, size=m)
    depth[:20] = SLOP
    depth[20:40] = 0.0
    c = Colliders(np.zeros(n, dtype=int), np.ones((n, 3)), np.ones(n), np.ones(n), friction=0.7,
                  restitution=rng.uniform(0.0, 0.9, size=n), mu=rng.uniform(0.1, 1.2, size=n))
    a = rng.integers(0, n, size=m)
    b = np.where(rng.uniform(size=m) < 0.3, -1, rng.integers(0, n, size=m))
    fast, bias = speeds(depth, h, TUNE, PUSH_SPEED)
    assert np.array_equal(fast, thresholds(depth, h)) and np.array_equal(bias, push_speed(depth, h))
    assert bias.max() == PUSH_SPEED and (bias == 0).sum() >= 40
    _, open_bias = speeds(depth, h, TUNE, np.inf)
    assert np.array_equal(open_bias, push_speed(depth, h, np.inf)) and open_bias.max() > PUSH_SPEED
    mu, e = pairs(a, b, c.mu, 0.7, c.restitution)
    assert np.array_equal(mu, c.pair_friction(a, b))
    assert np.array_equal(e, np.maximum(c.restitution[a], np.append(c.restitution, 0.0)[b]))
    label = rng.integers(0, n, size=n)
    point, normal = rng.normal(size=(m, 3)), rng.normal(size=(m, 3))
    for skip in (np.zeros(0, dtype=bool), rng.uniform(size=m) < 0.3):
        keep = np.ones(m, dtype=bool) if not len(skip) else ~skip
        ia, ib, p, nrm, d, lab, mu2, e2, fast2, bias2, touched = iterative(skip, a, b, point, normal, depth, n, label,
                                                                       c.mu, 0.7, c.restitution, h, TUNE)
        assert np.array_equal(ia, a[keep]) and np.array_equal(ib, np.where(b < 0, n, b)[keep])
        assert np.array_equal(lab, label[a[keep]]) and np.array_equal(p, point[keep])
        assert np.array_equal(nrm, normal[keep]) and np.array_equal(d, depth[keep])
        assert np.array_equal(mu2, mu[keep]) and np.array_equal(e2, e[keep]) and np.array_equal(fast2, fast[keep])
        assert np.array_equal(bias2, bias[keep])
        want = np.unique(np.concatenate([a[keep], b[keep]]))
        assert np.array_equal(touched, want[want >= 0]) and len(ia) == keep.sum() > 100
