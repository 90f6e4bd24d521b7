"""engine.physics.jointed_frame (a ragdoll's sub-steps of a frame in one compiled call,
what contacts.finish does between them carried inside it) against one call a sub-step
and against the stages fully apart, bit for bit, in a scene that makes it hand sub-steps
back: limbs on limited joints falling onto the floor, a ball fired at them (a fast body:
the sweep), a whip whose SHAKE fails (the step split), a column of balls beside them (an
iterative island of its own)."""

from __future__ import annotations

import collections

import numpy as np
import pytest
from helpers import a_call_a_sub_step, spy, the_stages_apart, world_state

from engine.physics import jointed_frame, jointed_step
from engine.physics.world import World


def _scene(kind: str) -> tuple[World, list]:
    """Two capsule limbs on a ball joint with a swing limit dropped onto the floor, and:
    "fast", a 10 cm ball fired at them at 60 m/s (a bullet: swept against moving bodies
    too) and a column of four balls beside them; "whip", an eight-link whip on a post
    flung hard enough that SHAKE cannot hold it whole (the step split, and the split
    remembered: the stages from then on); "tower", a column of eight balls each half
    the one above's mass (the iterations leave it unsettled: solved apart, in three
    calls); "long", a 40-link limited chain lying on the floor (past the direct solve's
    size bound); "powered", "fast" with a torque-limited servo on the limbs' joint, and
    "powered whip", the whip with one on every joint but the post's too (the motors inside
    the frame's call, motor_kernel.prepared, the direct solve and rest, against the
    stages' motor_step.prepare, contacts.solve and motor_step.rest)."""
    w = World(substeps=4, sleep=False)
    a = w.add_body("capsule", radius=0.05, height=0.3, mass=2.0, position=(0.0, 0.6, 0.0),
                   angular_velocity=(0.0, 0.0, 3.0))
    b = w.add_body("capsule", radius=0.05, height=0.3, mass=2.0, position=(0.0, 0.2, 0.0))
    servo = {"motor": {"target": [0, 0, 0, 1], "stiffness": 40.0, "damping": 2.0, "max_torque": 1.5}}
    motor = servo if kind.startswith("powered") else {}
    w.add_joint("ball", a, b, anchor_a=(0.0, -0.2, 0.0), anchor_b=(0.0, 0.2, 0.0), swing=35.0, **motor)
    if kind == "tower":
        for k in range(8):
            w.add_body("sphere", radius=0.1, mass=2.0 ** k, position=(0.6, 0.1 + 0.2 * k, 0.0))
        return w, []
    if kind == "long":
        turned = (0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4))
        chain = [w.add_body("capsule", radius=0.03, height=0.1, mass=0.3, position=(0.5 + 0.16 * k, 0.04, 0.0),
                            rotation=turned) for k in range(40)]
        for p, q in zip(chain, chain[1:], strict=False):
            w.add_joint("ball", p, q, anchor_a=(0.0, -0.08, 0.0), anchor_b=(0.0, 0.08, 0.0), swing=30.0)
        return w, []
    if kind in ("fast", "powered"):
        w.add_body("sphere", radius=0.05, mass=0.5, position=(-3.0, 0.3, 0.0), velocity=(60.0, 0.0, 0.0),
                   bullet=True)
        for k in range(4):
            w.add_body("sphere", radius=0.1, mass=1.0, position=(1.0, 0.1 + 0.2 * k, 0.0))
        return w, []
    links = [w.add_body("capsule", radius=0.02, height=0.08, mass=0.1, position=(-1.5, 2.0 - 0.1 * k - 0.05, 0.0),
                        ) for k in range(8)]
    w.add_joint("ball", links[0], None, anchor_a=(0.0, 0.05, 0.0), anchor_b=(-1.5, 2.0, 0.0))
    for p, q in zip(links, links[1:], strict=False):
        w.add_joint("ball", p, q, anchor_a=(0.0, -0.05, 0.0), anchor_b=(0.0, 0.05, 0.0), **motor)
    return w, links


def _run(mode: str, kind: str, seen: list | None = None) -> list:
    """The scene's states over 90 frames with a frame's sub-steps in one call ("many"),
    one call a sub-step ("one") or the stages apart ("apart"); `seen` gets the frame
    call's (sub-steps finished, outcome handed back)."""
    mp = pytest.MonkeyPatch()
    if mode == "one":
        a_call_a_sub_step(mp)
    if mode == "apart":
        the_stages_apart(mp)
    calls = spy(mp, jointed_frame, "sub_steps", lambda out: (out[0], out[1]))
    try:
        w, whip_links = _scene(kind)
        states = []
        for f in range(90):
            if f == 10:   # flung once the frames run in one call
                for k, link in enumerate(whip_links):
                    w.set_velocity(link, velocity=(40.0 * (k + 1) / 8, 0.0, 0.0))
            w.step(1 / 60)
            states.append(world_state(w))
    finally:
        mp.undo()
    if seen is not None:
        seen.extend(calls)
    return states


def _same_three_ways(kind: str) -> collections.Counter:
    """The scene run the three ways, bit for bit the same; the frame call's hand-backs
    counted by outcome, and "whole" its frames finished in it."""
    calls: list = []
    many = _run("many", kind, calls)
    one, apart = _run("one", kind), _run("apart", kind)
    for f, (x, y, z) in enumerate(zip(many, one, apart, strict=True)):
        assert np.array_equal(x, y), f"frame {f}: a frame's call differs from a call a sub-step"
        assert np.array_equal(y, z), f"frame {f}: a call a sub-step differs from the stages apart"
    return collections.Counter("whole" if done == 4 else last for done, last in calls)   # (calls of four)


def test_a_frame_in_one_call_hands_back_a_fast_body_and_is_the_same():
    seen = _same_three_ways("fast")
    assert seen["whole"] > 40 and seen[jointed_step.FAST] >= 1, seen


def test_a_frame_in_one_call_hands_back_a_failed_shake_and_is_the_same():
    seen = _same_three_ways("whip")
    assert seen[jointed_step.SPLIT] == 1, seen   # then the split is remembered: a call a sub-step no more


@pytest.mark.parametrize("kind", ["tower", "long"])
def test_a_frame_in_one_call_hands_back_what_the_stages_solve_apart_and_is_the_same(kind):
    """An unsettled tower's iterative island (solved in three calls, its redo between
    them) and a chain past the direct solve's size bound: sub-steps handed back after the
    front (SOLVED), the runs bit for bit the same three ways."""
    seen = _same_three_ways(kind)
    assert seen[jointed_step.SOLVED] >= 3, seen


@pytest.mark.parametrize("kind", ["powered", "powered whip"])
def test_a_powered_frame_in_one_call_is_the_same(kind):
    """Motors inside the frame's call (their rows made after each sub-step's RATTLE, solved
    in the direct island or after it) give the stages' answers bit for bit, torques too:
    the fast ball's sub-step and the whip's split one handed back before the motors' rows
    were made (the stages make and solve them)."""
    seen = _same_three_ways(kind)
    if kind == "powered":
        assert seen["whole"] > 40 and seen[jointed_step.FAST] >= 1, seen
    else:
        assert seen["whole"] >= 5 and seen[jointed_step.SPLIT] >= 1, seen


def test_a_powered_frame_with_a_force_between_sub_steps_is_the_same():
    """A force and torque set before each sub-step (as the mouse spring does: a call a
    sub-step) reach the motors' loads inside the call as the stages' motor_step.prepare
    takes them: bit for bit, torques too."""
    from engine.physics import step

    def run(apart: bool) -> list:
        mp = pytest.MonkeyPatch()
        if apart:
            the_stages_apart(mp)
        try:
            w, _ = _scene("powered")
            states = []
            for f in range(60):
                def forces(w=w, f=f):
                    push, turn = np.zeros_like(w.bodies.x), np.zeros_like(w.bodies.x)
                    push[0], turn[0] = (3.0 * np.sin(f), 5.0, 0.0), (0.0, 0.0, 0.4)
                    w.params.extra_force, w.params.extra_torque = push, turn
                step.frame(w, 1 / 60, 4, forces)
                states.append(world_state(w))
        finally:
            mp.undo()
        return states

    for f, (x, y) in enumerate(zip(run(False), run(True), strict=True)):
        assert np.array_equal(x, y), f"frame {f}"
