"""engine.physics.contact_rules (each contact's friction, restitution, bounce threshold
and push-out speed, compiled; restitution.thresholds, contact_tuning.push_speed and
Colliders.pair_friction are its wrappers) against the rules written out in numpy, bit
for bit, on random contacts (some against the world, some deep, some apart, some
exactly at the slop)."""

from __future__ import annotations

import numpy as np

from engine.physics.collide import Colliders
from engine.physics.contact_rules import iterative, pairs, speeds
from engine.physics.contact_tuning import BETA, BOUNCE_SPEED, PUSH_SPEED, SLOP, TUNE, push_speed
from engine.physics.restitution import thresholds


def numpy_rules(depth, h, cap, a, b, mu_body, friction, rest):
    """The rules in numpy: the bounce threshold, the push-out speed, the pair's friction
    (geometric mean, the world's for b < 0) and restitution (the larger, the world's 0)."""
    fast = -np.maximum(BOUNCE_SPEED, np.maximum(-depth, 0.0) / h)
    bias = np.minimum(np.where(depth > SLOP, BETA * (depth - SLOP) / h, 0.0), cap)
    mu = np.sqrt(mu_body[a] * np.where(b < 0, friction, mu_body[np.maximum(b, 0)]))
    return fast, bias, mu, np.maximum(rest[a], np.append(rest, 0.0)[b])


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
    want_fast, want_bias, want_mu, want_e = numpy_rules(depth, h, PUSH_SPEED, a, b, c.mu, 0.7, c.restitution)
    fast, bias = speeds(depth, h, TUNE, PUSH_SPEED)
    assert np.array_equal(fast, want_fast) and np.array_equal(bias, want_bias)
    assert np.array_equal(thresholds(depth, h), want_fast) and np.array_equal(push_speed(depth, h), want_bias)
    assert bias.max() == PUSH_SPEED and (bias == 0).sum() >= 40
    _, open_bias = speeds(depth, h, TUNE, np.inf)
    want_open = numpy_rules(depth, h, np.inf, a, b, c.mu, 0.7, c.restitution)[1]
    assert np.array_equal(open_bias, want_open) and np.array_equal(push_speed(depth, h, np.inf), want_open)
    assert open_bias.max() > PUSH_SPEED
    mu, e = pairs(a, b, c.mu, 0.7, c.restitution)
    assert np.array_equal(mu, want_mu) and np.array_equal(c.pair_friction(a, b), want_mu)
    assert np.array_equal(e, want_e)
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
