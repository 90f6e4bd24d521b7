"""engine.physics.iterative_kernel.step (the iterative islands' sub-step in one call where
every island converges) against the three calls it stands for (contact_rules.iterative,
solve, settle): a ball rolling on the floor and a tower of boxes, whose sweeps do not
always converge (then the three calls run, with the tower's exact redo between them),
run the same bit for bit either way."""

from __future__ import annotations

import numpy as np
import pytest

from engine.physics import iterative_kernel
from engine.physics.world import World


def _scene(steps: int, one_call: bool):
    w = World(substeps=2, friction=0.6)
    ball = w.add_body("sphere", radius=0.2, mass=2.0, position=(3.0, 0.2, 0.0), velocity=(1.0, 0.0, 0.5))
    tower = [w.add_body("box", size=(0.4, 0.2, 0.4), mass=1.0, position=(0.0, 0.1 + 0.2 * k, 0.01 * k))
             for k in range(8)]
    seen = {"unsettled": 0}
    real = iterative_kernel.step

    def counted(*args):
        out = real(*args)
        seen["unsettled"] += not out[0]
        return out

    def declined(*args):   # the one call never taken: the three calls every sub-step
        return False, np.empty(0, dtype=np.int64), np.empty((0, 3)), np.empty((0, 3)), args[15], np.empty(0, int)

    mp = pytest.MonkeyPatch()
    mp.setattr(iterative_kernel, "step", counted if one_call else declined)
    try:
        for _ in range(steps):
            w.step(1 / 60)
    finally:
        mp.undo()
    return w, ball, tower, seen["unsettled"]


def test_one_call_or_three_the_same_run():
    one, ball, tower, unsettled = _scene(90, True)
    three, *_ = _scene(90, False)
    b1, b3 = one.bodies, three.bodies
    for f in ("x", "q", "v", "w"):
        assert np.array_equal(getattr(b1, f), getattr(b3, f)), f
    assert np.linalg.norm(b1.v[ball]) > 0.1   # the ball still rolls: its island converged and moved
    assert unsettled > 0   # and the tower's sweeps ran out at least once, so the three calls ran too
    assert abs(b1.x[tower[-1], 1] - (0.1 + 0.2 * 7)) < 0.05   # the tower stands
