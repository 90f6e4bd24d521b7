"""engine.physics.sleep_kernel.count_still (sleep's per-frame count, compiled) against the
numpy rule it replaced, kept here as the oracle: random speeds around and exactly at the
thresholds, sleepers, bodies that cannot sleep, counts just under and at FRAMES."""

from __future__ import annotations

import numpy as np
import pytest

from engine.physics.sleep import ANGULAR, FRAMES, LINEAR, speed2
from engine.physics.sleep_kernel import count_still


@pytest.mark.parametrize("seed", range(5))
def test_the_compiled_count_is_the_numpy_rule(seed):
    rng = np.random.default_rng(seed)
    n = 40
    l2, a2 = LINEAR * LINEAR, ANGULAR * ANGULAR
    v, w = np.zeros((n, 3)), np.zeros((n, 3))   # exactly at the threshold too: not slow
    v[np.arange(n), rng.integers(0, 3, n)] = rng.choice([0.0, 0.5, 1.0, 1.5], n) * LINEAR
    w[np.arange(n), rng.integers(0, 3, n)] = rng.choice([0.0, 0.5, 1.0, 1.5], n) * ANGULAR
    v[::7] += rng.normal(size=v[::7].shape) * LINEAR   # and speeds on every axis
    vv, ww = speed2(v), speed2(w)
    can_sleep, asleep = rng.random(n) < 0.8, rng.random(n) < 0.2
    still = rng.choice([0, 5, FRAMES - 2, FRAMES - 1, FRAMES], n).astype(np.int64)
    before = still.copy()
    slow, out, ready = count_still(v, w, l2, a2, can_sleep, asleep, still, FRAMES)
    want_slow = (vv < l2) & (ww < a2) & can_sleep & ~asleep
    want = np.where(want_slow, still + 1, 0)
    assert np.array_equal(slow, want_slow) and np.array_equal(out, want) and out.dtype == want.dtype
    assert ready == bool(np.count_nonzero(want_slow & (want >= FRAMES)))
    assert out is not still and np.array_equal(still, before)   # a new array: the caller's is not written


def test_arrays_of_different_lengths_are_refused():
    z = np.zeros((3, 3))
    with pytest.raises(ValueError, match="differ in length"):
        count_still(z, np.zeros((2, 3)), 1.0, 1.0, np.ones(3, bool), np.zeros(3, bool), np.zeros(3, np.int64), FRAMES)
