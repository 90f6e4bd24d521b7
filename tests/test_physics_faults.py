"""Issue 23's fault corpus on engine.physics.World (no App): friction that holds on a
slope and slides by the analytic distance, dumped velocities that match the motion,
overlaps pushed apart at a bounded speed, continuous collision of fast bodies, and a
100:0.1 mass ratio standing with sleep off. Each number is the issue's target."""

from __future__ import annotations

import numpy as np
import pytest

from engine.math import quat
from engine.physics import World
from engine.physics.contact_tuning import PUSH_SPEED

G = 9.81
DT = 1 / 60


def _slope(deg: float, length: float = 4.0, mu: float = 0.5, jointed: bool = False):
    """A 0.2 m thick ramp turned `deg` about z (no floor) with a 0.2 m box resting on its
    top face near the upper end; returns the world, the box, the ramp's downhill-negative
    direction (its local +x) and the ramp. The ramp is fixed, or (`jointed`) a dynamic
    20 kg body held by a hinge to the world with limits [0, 0]."""
    w = World(substeps=4, sleep=False, floor=False, friction=mu)
    q = quat.from_axis_angle([0.0, 0.0, 1.0], np.radians(deg))
    r = quat.to_matrix(q[None])[0]
    if jointed:
        ramp = w.add_body("box", size=(length, 0.2, 1.0), mass=20.0, position=(0, 1, 0), rotation=q)
        w.add_joint("hinge", ramp, None, anchor_b=(0, 1, 0), limits=(0, 0))
    else:
        ramp = w.add_body("box", size=(length, 0.2, 1.0), fixed=True, position=(0, 1, 0), rotation=q)
    box = w.add_body("box", size=(0.2, 0.2, 0.2), position=np.array([0, 1, 0]) + r @ [length / 2 - 0.3, 0.2, 0],
                     rotation=q)
    return w, box, r[:, 0], ramp


def _hold(w, box, along) -> tuple[float, float]:
    """5.5 s of the box on its ramp: its creep along the ramp from 0.5 s on (m) and the
    largest |dx/dt - v| of a frame (m/s)."""
    xs, vs = [], []
    for _ in range(330):
        w.step(DT)
        xs.append(w.position(box))
        vs.append(w.velocity(box))
    xs, vs = np.array(xs), np.array(vs)
    return abs((xs[-1] - xs[30]) @ along), np.abs(np.diff(xs, axis=0) / DT - vs[1:]).max()


def test_a_box_on_20_degrees_with_friction_half_holds_and_reports_its_true_speed():
    """tan 20 deg = 0.36 < 0.5: the box must hold. With sleep off it creeps at most 0.1 mm
    over 5 s (was 7 mm/s), and each frame's dx/dt agrees with its velocity to 1 mm/s."""
    w, box, along, _ = _slope(20)
    creep, truth = _hold(w, box, along)
    print(f"\n  20 deg: creep {creep * 1e3:.2e} mm over 5 s, |dx/dt - v| {truth * 1e3:.2e} mm/s")
    assert creep <= 1e-4 and truth <= 1e-3


def test_a_box_on_a_jointed_20_degree_ramp_holds_like_one_on_a_fixed_slope():
    """The same 20 deg ramp, but a dynamic body held by a hinge with limits [0, 0] (its
    island is solved exactly, with the joints): the box (friction 0.5) creeps at most
    0.1 mm over 5 s with sleep off (was 35 mm: the exact path took no gravity drift back),
    its dumped velocity matches its motion to 1 mm/s, and the ramp stays put."""
    w, box, along, ramp = _slope(20, jointed=True)
    creep, truth = _hold(w, box, along)
    turned = abs(quat.to_matrix(w.rotation(ramp)[None])[0][:, 0] @ np.cross([0, 0, 1], along))
    print(f"\n  jointed 20 deg: creep {creep * 1e3:.2e} mm over 5 s, |dx/dt - v| {truth * 1e3:.2e} mm/s, "
          f"ramp turned {turned:.1e} rad")
    assert creep <= 1e-4 and truth <= 1e-3 and turned < 1e-3


def test_a_box_slides_down_30_degrees_by_the_analytic_distance():
    """tan 30 deg > 0.5: it slides with a = g (sin 30 - 0.5 cos 30); after 3 s it has gone
    a t^2 / 2 to 1 mm (was 2.65 cm ahead)."""
    w, box, along, _ = _slope(30, length=8.0)
    x0 = w.position(box)
    for _ in range(180):
        w.step(DT)
    a = G * (np.sin(np.radians(30)) - 0.5 * np.cos(np.radians(30)))
    gone = -(w.position(box) - x0) @ along
    print(f"\n  30 deg: {gone:.6f} m against {0.5 * a * 9:.6f} m")
    assert abs(gone - 0.5 * a * 9.0) <= 1e-3


def test_overlapping_boxes_are_pushed_apart_at_a_bounded_speed_and_gain_no_energy():
    """20 boxes spawned inside each other: no body moves further in a frame than its
    speed allows plus PUSH_SPEED (never a teleport), and once the overlaps are undone the
    energy only falls."""
    w = World(substeps=4, sleep=False)
    rng = np.random.default_rng(1)
    ids = [w.add_body("box", size=(0.2, 0.2, 0.2),
                      position=(rng.uniform(-0.1, 0.1), 0.1 + 0.05 * k, rng.uniform(-0.1, 0.1))) for k in range(20)]
    prev, speed0 = np.array([w.position(i) for i in ids]), np.zeros(20)
    beyond, energy, deep = [], [], []
    for _ in range(150):
        w.step(DT)
        x = np.array([w.position(i) for i in ids])
        speed = np.linalg.norm([w.velocity(i) for i in ids], axis=1)
        spin = np.array([w.angular_velocity(i) for i in ids])
        beyond.append((np.linalg.norm(x - prev, axis=1) - np.maximum(speed, speed0) * DT).max())
        energy.append(0.5 * np.sum(speed ** 2) + 0.5 * np.sum(spin ** 2) * (0.2 ** 2 / 6) + G * np.sum(x[:, 1]))
        deep.append(w.contacts()["depth"].max())
        prev, speed0 = x, speed
    apart = int(np.argmax(np.array(deep) < 3e-3))
    rise = np.diff(energy[apart:]).max()
    print(f"\n  overlaps: beyond v dt {max(beyond):.4f} m/frame (bound {PUSH_SPEED * DT:.4f}), apart at frame "
          f"{apart}, energy rises by at most {rise:.2e} J after")
    assert max(beyond) <= PUSH_SPEED * DT + 1e-4 and 0 < apart < 60
    assert rise <= 1e-3 and energy[-1] < energy[apart]


@pytest.mark.parametrize("speed", [200.0, 500.0, 1000.0])
def test_a_fast_ball_never_passes_a_fixed_thin_wall(speed):
    """A 10 cm ball at up to 1,000 m/s against a fixed 5 cm wall 1 m away: it stops at the
    wall's face (its time of impact), never beyond it."""
    w = World(substeps=4, sleep=False, floor=False, gravity=(0, 0, 0))
    w.add_body("box", size=(0.05, 2, 2), fixed=True, position=(1, 0, 0))
    ball = w.add_body("sphere", radius=0.05, position=(0, 0, 0), velocity=(speed, 0, 0))
    for _ in range(30):
        w.step(DT)
    assert w.position(ball)[0] <= 1 - 0.025 - 0.05 + 1e-3
    assert w.position(ball)[0] > 0.9


def test_a_bullet_hits_a_free_box_instead_of_passing_it():
    """A 0.1 kg, 10 cm ball at 60 m/s marked `bullet` at a free 1 kg, 20 cm box: they
    collide (the box takes the ball's momentum, inelastic: 60 * 0.1 / 1.1 m/s) and the
    ball stays behind the box."""
    def run(bullet: bool):
        w = World(substeps=4, sleep=False, floor=False, gravity=(0, 0, 0))
        box = w.add_body("box", size=(0.2, 0.2, 0.2), position=(1, 0, 0))
        ball = w.add_body("sphere", radius=0.05, mass=0.1, position=(0, 0, 0), velocity=(60, 0, 0), bullet=bullet)
        for _ in range(10):
            w.step(DT)
        return w.position(ball)[0], w.position(box)[0], w.velocity(box)[0]

    ball, box, v = run(True)
    assert ball < box and v == pytest.approx(6.0 / 1.1, rel=1e-6)


def test_a_heavy_box_stands_on_a_light_one_for_10_s_with_sleep_off():
    """100 kg on 0.1 kg (a ratio of 1000), sleep off: after 10 s the top box is still on,
    within 1 mm of where it started (was: the light box walks out at 3.8 s)."""
    w = World(substeps=4, sleep=False)
    lo = w.add_body("box", size=(0.2, 0.2, 0.2), mass=0.1, position=(0, 0.1, 0))
    hi = w.add_body("box", size=(0.2, 0.2, 0.2), mass=100.0, position=(0, 0.3, 0))
    for _ in range(600):
        w.step(DT)
    assert np.abs(w.position(hi) - [0, 0.3, 0]).max() < 1e-3
    assert np.abs(w.position(lo) - [0, 0.1, 0]).max() < 1e-3
