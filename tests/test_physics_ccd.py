"""Continuous collision of turning bodies (issue 23, item 4): a thin plank spinning or
flying end-first at a fixed 5 cm wall never ends a sub-step with a corner past the wall's
face, where without the sweep it goes through; a slow spinner is left bit for bit alone;
the separating-axis gap is checked against distances worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from engine.math import quat
from engine.physics import World, ccd
from engine.physics.separation import box_gaps, floor_gap

DT = 1 / 60
FACE = 0.3                                   # the wall's near face (x), 5 cm thick
HALF = np.array([0.5, 0.025, 0.1])           # the 1 m x 0.05 m x 0.2 m plank
CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * HALF


def _plank(spin: float, speed: float = 0.0, start: float = 0.0):
    """The wall (x from FACE to FACE + 5 cm, 2 m square) and the plank, its long side along
    y, centred at x = start, spinning about z (which swings its ends through x) and moving
    along +x; no gravity, no floor."""
    w = World(substeps=4, sleep=False, floor=False, gravity=(0, 0, 0))
    w.add_body("box", size=(0.05, 2, 2), fixed=True, position=(FACE + 0.025, 0, 0))
    plank = w.add_body("box", size=2 * HALF, position=(start, 0, 0), velocity=(speed, 0, 0),
                       rotation=quat.from_axis_angle([0, 0, 1.0], np.pi / 2), angular_velocity=(0, 0, spin))
    return w, plank


def _furthest(w: World, plank: int, frames: int = 60) -> tuple[float, float]:
    """The plank's furthest corner x over every sub-step's end for `frames` frames, and its
    largest speed."""
    reach, speed = [], []

    def look() -> None:
        b = w.bodies
        reach.append((b.x[plank] + CORNERS @ quat.to_matrix(b.q[plank][None])[0].T)[:, 0].max())
        speed.append(np.linalg.norm(b.v[plank]))

    for _ in range(frames):
        w.step(DT, look)
    look()
    return max(reach), max(speed)


@pytest.mark.parametrize("spin", [100.0, 200.0, 300.0, 1000.0])
def test_a_spinning_plank_never_ends_a_sub_step_past_the_wall(spin, monkeypatch):
    """Its ends swing to x = 0.5 through a wall whose face is at 0.3: over a second every
    sub-step ends with its corners before the face (they stop within 1 mm of it), and it
    stays finite; with the sweep off (the check can fail) a corner ends 8 cm or more past."""
    w, plank = _plank(spin)
    reach, speed = _furthest(w, plank)
    print(f"\n  {spin:.0f} rad/s: furthest corner {reach:.5f} m (face {FACE})")
    assert FACE - 1e-3 < reach <= FACE and np.isfinite(speed) and speed < 0.5 * spin
    monkeypatch.setattr(ccd, "sweep", lambda *a, **k: np.zeros(0, dtype=int))
    w, plank = _plank(spin)
    assert _furthest(w, plank)[0] > FACE + 0.08


@pytest.mark.parametrize("speed", [60.0, 200.0, 1000.0])
def test_a_plank_flying_and_spinning_never_passes_the_wall(speed):
    """At up to 1,000 m/s and 200 rad/s from 10 m away, the plank ends every sub-step
    before the wall's face and never gains speed."""
    w, plank = _plank(200.0, speed, start=-0.05 * speed)
    reach, fastest = _furthest(w, plank)
    print(f"\n  {speed:.0f} m/s: furthest corner {reach:.5f} m, fastest {fastest:.1f} m/s")
    assert reach <= FACE and fastest <= speed + 1e-9


def test_a_slow_spinner_is_not_swept_and_moves_bit_for_bit_as_without_the_sweep(monkeypatch):
    """2 rad/s and 1 m/s into the wall from 0.4 mm off it (a motion bound of 8.5 mm a
    sub-step, under its 2.5 cm inner radius): the same positions and orientations to the
    last bit as with no sweep, contacts and all."""
    def run() -> np.ndarray:
        w, plank = _plank(2.0, 1.0, start=FACE - HALF[1] - 4e-4)
        out = []
        for _ in range(120):
            w.step(DT)
            out.append(np.concatenate([w.bodies.x[plank], w.bodies.q[plank]]))
        return np.array(out)

    swept = run()
    monkeypatch.setattr(ccd, "sweep", lambda *a, **k: np.zeros(0, dtype=int))
    assert np.array_equal(swept, run())


def test_the_turn_is_wound_the_way_the_body_spins():
    """5 rad about z in one step (more than half a turn): the short path is 2 pi - 5 the
    other way; the turn follows the spin and gives back +5 rad."""
    q1 = quat.from_axis_angle([0, 0, 1.0], 5.0)
    axis, angle = ccd.turn(quat.IDENTITY[None], q1[None], np.array([[0, 0, 5.0]]))
    assert (axis[0] * angle[0]) == pytest.approx([0, 0, 5.0])


def test_separating_axis_gaps_match_distances_by_hand():
    """Two unit cubes 3 m apart along x: gap 2. One turned 45 deg about z, 3 m apart: its
    corner reaches sqrt(0.5), gap 2.5 - sqrt(0.5). Overlapping by half: -0.5. Turned 45 deg
    about z at height 1, its lowest edge is 1 - sqrt(0.5) above the floor."""
    h = np.full((1, 3), 0.5)
    eye = np.eye(3)[None]
    assert box_gaps(np.zeros(3), np.eye(3), h[0], np.array([[3.0, 0, 0]]), eye, h).max() == pytest.approx(2.0)
    rz = quat.to_matrix(quat.from_axis_angle([0, 0, 1.0], np.pi / 4)[None])[0]
    gap = box_gaps(np.zeros(3), rz, h[0], np.array([[3.0, 0, 0]]), eye, h).max()
    assert gap == pytest.approx(2.5 - np.sqrt(0.5))
    assert box_gaps(np.zeros(3), np.eye(3), h[0], np.array([[0.5, 0, 0]]), eye, h).max() == pytest.approx(-0.5)
    assert floor_gap(np.array([0, 1.0, 0]), rz, h[0]) == pytest.approx(1 - np.sqrt(0.5))


def test_the_bounds_test_drops_only_sweeps_that_find_nothing(monkeypatch):
    """A hundred fast boxes, spheres and capsules thrown in all directions, some at a fixed
    wall and the floor, most through empty space: the bounds test (ccd._near) skips the
    far ones, and every body ends each sub-step bit for bit where the full sweep puts it."""
    def run(near):
        monkeypatch.setattr(ccd, "_near", near)
        rng = np.random.default_rng(7)
        w = World(substeps=4, sleep=False, gravity=(0, -9.81, 0))
        w.add_body("box", size=(0.05, 2, 2), fixed=True, position=(FACE + 0.025, 1.0, 0))
        for k in range(100):
            p = rng.uniform([-3, 0.3, -3], [3, 3, 3])
            v = rng.normal(size=3) * rng.uniform(5, 80)
            shape = ("box", "sphere", "capsule")[k % 3]
            size = dict(size=(0.05, 0.08, 0.1)) if shape == "box" else dict(radius=0.03)
            if shape == "capsule":
                size["height"] = 0.1
            w.add_body(shape, **size, mass=1.0, position=p, velocity=v, angular_velocity=rng.normal(size=3) * 20)
        seen = []
        for _ in range(6):
            w.step(DT)
            seen.append(np.concatenate([w.bodies.x.ravel(), w.bodies.q.ravel()]))
        return np.array(seen)

    calls = []
    real = ccd._near
    lean = run(lambda *a: calls.append(real(*a)) or calls[-1])
    assert calls and 0 < sum(int(k.sum()) for k in calls) < sum(len(k) for k in calls)   # some skipped, some kept
    assert np.array_equal(run(lambda c, b, x0, fast, outer: np.ones(len(fast), dtype=bool)), lean)
