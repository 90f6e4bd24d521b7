"""engine.physics.exact_pick.pick (which contacts and bodies a step's exact solve takes,
compiled) against the numpy form it replaced, kept here as the oracle: on random scenes
of islands, jointed bodies, near limits, contacts (some against the world) and joints
(some to the world, chains reaching outside the contacts' bodies), the same contacts,
bodies, indices among them and joints."""

from __future__ import annotations

import numpy as np
import pytest

from engine.physics.exact_pick import pick


def numpy_pick(label, held, la, lb, ca, cb, ja, jb):
    n = len(label)
    marked = np.zeros(n, dtype=bool)
    marked[label[held]] = True
    marked[label[la]] = True
    marked[label[lb[lb >= 0]]] = True
    exact = marked[label[ca]] | ((cb >= 0) & marked[label[np.maximum(cb, 0)]])
    ids = np.unique(np.concatenate([ca[exact], cb[exact], la, lb]))
    ids = ids[ids >= 0]
    on = np.zeros(len(ja), dtype=bool)
    if len(ja):
        jb = np.where(jb < 0, n, jb)
        mark = np.zeros(n + 1, dtype=bool)
        mark[ids] = True
        while True:
            on = mark[ja] | mark[jb]
            grown = mark.copy()
            grown[ja[on]] = grown[jb[on]] = True
            grown[-1] = False
            if grown.sum() == mark.sum():
                break
            mark = grown
        ids = np.flatnonzero(mark[:-1])
    where = np.full(n + 1, -1)
    where[ids] = np.arange(len(ids))
    return exact, ids, where, on


@pytest.mark.parametrize("seed", range(10))
def test_pick_is_the_numpy_form(seed):
    rng = np.random.default_rng(seed)
    n = 40
    label = np.minimum(np.arange(n), rng.integers(0, n, size=n))   # each island's id at or below its bodies
    label = label[label]
    held = rng.uniform(size=n) < 0.15
    la = rng.integers(0, n, size=rng.integers(0, 4))
    lb = np.where(rng.uniform(size=len(la)) < 0.5, -1, rng.integers(0, n, size=len(la)))
    m = 30
    ca = rng.integers(0, n, size=m)
    cb = np.where(rng.uniform(size=m) < 0.4, -1, rng.integers(0, n, size=m))
    k = 12
    ja = rng.integers(0, n, size=k)
    jb = np.where(rng.uniform(size=k) < 0.2, -1, rng.integers(0, n, size=k))
    for joints in ((ja, jb), (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))):
        got = pick(label, held, la, lb, ca, cb, *joints)
        want = numpy_pick(label, held, la, lb, ca, cb, *joints)
        for g, w in zip(got, want, strict=True):
            assert np.array_equal(g, w)
    assert pick(label, np.zeros(0, dtype=bool), la, lb, ca, cb, ja, jb)[0].sum() == numpy_pick(
        label, np.zeros(n, dtype=bool), la, lb, ca, cb, ja, jb)[0].sum()
