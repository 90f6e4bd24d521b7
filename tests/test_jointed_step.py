"""engine.physics.jointed_step (a jointed world's sub-step without limits or a floor in one
compiled call: RATTLE, the fast bodies' tests, the broadphase) against the stages run
apart (engine.physics.step with _one_call off): a hanging chain runs bit for bit the same
with nothing near, and so does one swinging into a fixed post (fast links near it, pairs
found, the contacts' stages after the call), each outcome seen."""

from __future__ import annotations

import collections
from pathlib import Path

import numpy as np
import pytest

from engine.physics import jointed_step, step
from engine.physics.world import World

ROOT = Path(__file__).resolve().parents[1]


def _chain(post: bool) -> World:
    """Eight capsule links on ball joints hanging from the world, released sideways at 4 m/s,
    and (where `post`) a fixed box in their swing."""
    w = World(gravity=(0.0, -9.81, 0.0), substeps=4, floor=False, sleep=False)
    links = []
    for k in range(8):
        links.append(w.add_body("capsule", radius=0.02, height=0.08, mass=0.1,
                                position=(0.0, 2.0 - 0.1 * k - 0.05, 0.0),
                                velocity=(4.0 * (k + 1) / 8, 0.0, 0.0)))
    w.add_joint("ball", links[0], None, anchor_a=(0.0, 0.05, 0.0), anchor_b=(0.0, 2.0, 0.0))
    for a, b in zip(links, links[1:], strict=False):
        w.add_joint("ball", a, b, anchor_a=(0.0, -0.05, 0.0), anchor_b=(0.0, 0.05, 0.0))
    if post:
        w.add_body("box", size=(0.05, 0.6, 0.3), fixed=True, position=(0.45, 1.5, 0.0))
    return w


def _run(post: bool, one_call: bool, seen: collections.Counter | None = None) -> list:
    mp = pytest.MonkeyPatch()
    if not one_call:
        mp.setattr(step, "_one_call", lambda *a: False)
    if seen is not None:
        real = jointed_step.sub_step

        def counted(*a):
            out = real(*a)
            seen.update([out[0]])
            return out

        mp.setattr(jointed_step, "sub_step", counted)
    try:
        w = _chain(post)
        states = []
        for _ in range(120):
            w.step(1 / 60)
            states.append(np.concatenate([w.bodies.x.ravel(), w.bodies.q.ravel(), w.bodies.v.ravel()]))
    finally:
        mp.undo()
    return states


@pytest.mark.parametrize("post", [False, True])
def test_a_chain_runs_the_same_with_its_sub_step_in_one_call(post):
    seen = collections.Counter()
    one, apart = _run(post, True, seen), _run(post, False)
    assert all(np.array_equal(a, b) for a, b in zip(one, apart, strict=True))
    assert seen[jointed_step.NOTHING] > 100
    if post:   # the links hit the post: the sweep's or the contacts' stages ran after the call
        assert seen[jointed_step.FAST] + seen[jointed_step.PAIRS] > 0
        assert np.abs(one[-1][:24] - _run(False, True)[-1][:24]).max() > 0.01   # the links x: the post moved them
