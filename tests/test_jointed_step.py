"""engine.physics.jointed_step (a jointed world's sub-step without limits or a floor in one
compiled call: RATTLE, the fast bodies' tests, the broadphase) against the stages run
apart (engine.physics.step with _one_call off), bit for bit: a hanging chain with nothing
near; one swinging thin links into a fixed post (fast links near it: the sweep; pairs
found: the contacts' stages after the call); a whip whose SHAKE fails (the step split by
integrators.rattle, and the split remembered: the stages from then on); the hanging
chain, the post and the whip with a torque-limited servo on every joint (the motors
inside the call where nothing is near, motor_kernel.stage, against the stages'
motor_step.prepare and rest; after the contacts' stages where pairs were found; the
whip's split sub-step redone by the stages, its motors with it)."""

from __future__ import annotations

import collections

import numpy as np
import pytest
from helpers import no_sub_step_calls, spy, world_state

from engine.physics import jointed_step
from engine.physics.world import World


def _chain(post: bool, radius: float = 0.02, speed: float = 4.0, substeps: int = 4, servo: bool = False) -> World:
    """Eight capsule links on ball joints hanging from the world, released sideways (the
    lowest at `speed` m/s), and (where `post`) a fixed box in their swing; `servo`: a
    torque-limited servo to the straight pose on every joint."""
    w = World(gravity=(0.0, -9.81, 0.0), substeps=substeps, floor=False, sleep=False)
    links = []
    for k in range(8):
        links.append(w.add_body("capsule", radius=radius, height=0.08, mass=0.1,
                                position=(0.0, 2.0 - 0.1 * k - 0.05, 0.0), velocity=(speed * (k + 1) / 8, 0.0, 0.0)))
    motor = {"motor": {"target": [0, 0, 0, 1], "stiffness": 2.0, "damping": 0.1, "max_torque": 0.05}} if servo else {}
    w.add_joint("ball", links[0], None, anchor_a=(0.0, 0.05, 0.0), anchor_b=(0.0, 2.0, 0.0), **motor)
    for a, b in zip(links, links[1:], strict=False):
        w.add_joint("ball", a, b, anchor_a=(0.0, -0.05, 0.0), anchor_b=(0.0, 0.05, 0.0), **motor)
    if post:
        w.add_body("box", size=(0.05, 0.6, 0.3), fixed=True, position=(0.45, 1.5, 0.0))
    return w


CASES = {"hanging": dict(post=False), "post": dict(post=True, radius=0.01),
         "whip": dict(post=False, speed=16.0, substeps=2)}
CASES.update({f"{k} servo": dict(v, servo=True) for k, v in list(CASES.items())})


def _run(case: str, one_call: bool, seen: collections.Counter | None = None) -> list:
    mp = pytest.MonkeyPatch()
    if not one_call:
        no_sub_step_calls(mp)
    outcomes = spy(mp, jointed_step, "sub_step", lambda out: out[0]) if seen is not None else []
    try:
        w = _chain(**CASES[case])
        states = []
        for _ in range(120):
            w.step(1 / 60)
            states.append(world_state(w))
    finally:
        mp.undo()
    if seen is not None:
        seen.update(outcomes)
    return states


@pytest.mark.parametrize("case", list(CASES))
def test_a_chain_runs_the_same_with_its_sub_step_in_one_call(case):
    seen = collections.Counter()
    one, apart = _run(case, True, seen), _run(case, False)
    assert all(np.array_equal(a, b) for a, b in zip(one, apart, strict=True))
    if case.startswith("hanging"):
        assert seen[jointed_step.NOTHING] > 400 and not seen[jointed_step.FAST]
    elif case.startswith("post"):   # the links hit the post: the sweep and the contacts' stages ran after the call
        assert min(seen[jointed_step.NOTHING], seen[jointed_step.FAST], seen[jointed_step.PAIRS]) > 20
    else:   # SHAKE failed once in the call, the split then remembered: the stages step it
        assert seen[jointed_step.SPLIT] > 0 and sum(seen.values()) < 20
