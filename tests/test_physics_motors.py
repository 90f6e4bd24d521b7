"""Joint motors as rows of the one solver (engine.physics.motors): a hinge servo holds a
rod where its stiffness balances gravity (k theta_err = m g l sin theta, solved by
brentq); a velocity motor of torque T spins a body up at exactly T / I and then holds
the speed; the torque never exceeds max_torque; joints still hold (SHAKE's 1e-9 m line); set_motor
switches targets; a scene's `motor:` does what World.add_joint's does; bad values are
one-line errors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from engine.physics import World
from engine.physics.constraints import joint_gaps
from engine.run.app import App

G, L, M = 9.81, 1.0, 1.0   # a 1 m rod of 1 kg hinged at its top end


def hinged_rod(motor: dict, substeps: int = 4):
    w = World(gravity=(0, -G, 0), substeps=substeps, floor=False, sleep=False)
    rod = w.add_body("box", size=(0.05, L, 0.05), mass=M, position=(0, -L / 2, 0))
    j = w.add_joint("hinge", rod, None, anchor_a=(0, L / 2, 0), anchor_b=(0, 0, 0), axis_a=(0, 0, 1),
                    axis_b=(0, 0, 1), motor=motor)
    return w, rod, j


def angle_of(w, rod) -> float:
    q = w.rotation(rod)
    return 2.0 * np.arctan2(q[2], q[3])


@pytest.mark.parametrize("k,c,goal", [(50.0, 5.0, 1.0), (400.0, 20.0, 2.0), (1e6, 1e3, 0.5)])
def test_hinge_servo_settles_where_stiffness_balances_gravity(k, c, goal):
    """Driven from hanging straight down to `goal` rad, the rod settles at the angle where
    k (goal - theta) = m g (l / 2) sin theta, to 1e-9 rad; 1e6 N m/rad is as stable as 50
    (the implicit PD); the joint holds to SHAKE's 1e-9 m line throughout."""
    w, rod, j = hinged_rod({"angle": goal, "stiffness": k, "damping": c})
    worst, last = 0.0, []
    for _ in range(600):
        w.step(1 / 60)
        worst = max(worst, float(joint_gaps(w.joints, w.bodies.x, w.bodies.q).max()))
        last.append(angle_of(w, rod))
    exact = brentq(lambda t: k * (goal - t) - M * G * (L / 2) * np.sin(t), 0.0, goal)
    assert abs(angle_of(w, rod) - exact) < 1e-9
    assert np.ptp(last[-60:]) < 1e-10   # still
    # the reported velocity is the sub-step's end (velocity Verlet): the unbalanced load's
    # last half kick, at most g h / 2, is in it while the pose stands (docs/physics_api.md)
    assert np.linalg.norm(w.velocity(rod)) <= 0.5 * G / 240 + 1e-9
    assert worst < 1e-9   # SHAKE's tolerance 1e-10, its acceptance line 1e-9 (as hw4's chains)
    torque = w.motor_torque(j)
    assert abs(torque[2] - M * G * (L / 2) * np.sin(exact)) < 1e-6   # the motor carries gravity's torque


def test_torque_limit_caps_the_servo():
    """A servo too weak for the load (max 2 N m against up to 4.9 N m of gravity; it wants
    1.5 rad) pushes with exactly 2 N m the whole time, never more: the rod swings as a
    pendulum under a constant 2 N m, up to the angle where m g (l / 2) (1 - cos theta) = 2
    theta (energy, to 1e-3 rad) and back."""
    w, rod, j = hinged_rod({"angle": 1.5, "stiffness": 1e4, "damping": 100.0, "max_torque": 2.0})
    torques, angles = [], []
    for _ in range(300):
        w.step(1 / 60)
        torques.append(w.motor_torque(j))
        angles.append(angle_of(w, rod))
    torques = np.array(torques)
    assert np.abs(np.linalg.norm(torques, axis=1) - 2.0).max() < 1e-12
    top = brentq(lambda t: M * G * (L / 2) * (1 - np.cos(t)) - 2.0 * t, 0.1, 1.5)
    assert abs(max(angles) - top) < 1e-3


@pytest.mark.parametrize("joint", ["ball", "hinge"])
def test_velocity_motor_spins_up_at_torque_over_inertia(joint):
    """A 0.4 x 0.2 x 0.1 m box of 2 kg held at its centre, a velocity motor of 10 rad/s
    about z and 0.5 N m: w_z(t) = (T / I) t exactly until 10 rad/s (at t = I w / T =
    0.667 s), then 10 rad/s; the torque stays within 0.5 N m."""
    w = World(gravity=(0, -G, 0), substeps=4, floor=False, sleep=False)
    box = w.add_body("box", size=(0.4, 0.2, 0.1), mass=2.0, position=(0, 1, 0))
    inertia, torque, speed = 2.0 * (0.4 ** 2 + 0.2 ** 2) / 12, 0.5, 10.0
    motor = {"velocity": [0, 0, speed] if joint == "ball" else speed, "max_torque": torque}
    extra = {"axis_a": (0, 0, 1), "axis_b": (0, 0, 1)} if joint == "hinge" else {}
    j = w.add_joint(joint, box, None, anchor_b=(0, 1, 0), motor=motor, **extra)
    spin, peak = [], 0.0
    for _ in range(60):
        w.step(1 / 60)
        spin.append(w.angular_velocity(box)[2])
        peak = max(peak, float(np.linalg.norm(w.motor_torque(j))))
    t = np.arange(1, 61) / 60
    ramp = t < inertia * speed / torque - 1e-9
    assert np.allclose(np.array(spin)[ramp], torque / inertia * t[ramp], rtol=0, atol=1e-9)
    assert np.allclose(np.array(spin)[t > 0.7], speed, atol=1e-9)
    assert peak <= torque + 1e-12
    assert np.allclose(w.angular_velocity(box)[:2], 0.0, atol=1e-9)


def test_ball_servo_reaches_a_target_rotation():
    """A ball joint's servo turns a free-floating box (no gravity) to a target relative
    rotation 90 degrees about an oblique axis and holds it (to 1e-8)."""
    w = World(gravity=(0, 0, 0), substeps=4, floor=False, sleep=False)
    box = w.add_body("box", size=(0.4, 0.2, 0.1), mass=2.0, position=(0, 1, 0))
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    goal = np.r_[axis * np.sin(np.pi / 4), np.cos(np.pi / 4)]
    w.add_joint("ball", box, None, anchor_b=(0, 1, 0), motor={"target": goal, "stiffness": 20.0, "damping": 2.0})
    for _ in range(600):
        w.step(1 / 60)
    q = w.rotation(box)
    assert min(np.linalg.norm(q - goal), np.linalg.norm(q + goal)) < 1e-8


def test_set_motor_switches_between_velocity_and_position():
    """A hinge spun at -3 rad/s, then sent to 0.5 rad: each target is met (1e-9)."""
    w = World(gravity=(0, -G, 0), substeps=4, floor=False, sleep=False)
    box = w.add_body("box", size=(0.4, 0.2, 0.1), mass=2.0, position=(0, 1, 0))
    j = w.add_joint("hinge", box, None, anchor_b=(0, 1, 0), axis_a=(0, 1, 0), axis_b=(0, 1, 0),
                    motor={"velocity": 2.0, "max_torque": 1.0})
    w.set_motor(j, velocity=-3.0)
    for _ in range(120):
        w.step(1 / 60)
    assert abs(w.angular_velocity(box)[1] + 3.0) < 1e-9
    w.set_motor(j, angle=0.5, stiffness=20.0, damping=4.0, max_torque=50.0)
    for _ in range(600):
        w.step(1 / 60)
    q = w.rotation(box)
    assert abs(np.angle(np.exp(1j * (2.0 * np.arctan2(q[1], q[3]) - 0.5)))) < 1e-9   # 0.5 rad, whole turns aside


def test_scene_motor_matches_the_world_call(tmp_path):
    """`joints: [{..., motor: {...}}]` in a scene drives the rod as World.add_joint does."""
    (tmp_path / "s.yaml").write_text(
        "physics: {substeps: 4, floor: false, sleep: false}\n"
        "joints:\n  - {type: hinge, a: rod, b: world, anchor_a: [0, 0.5, 0], anchor_b: [0, 0, 0],\n"
        "     axis_a: [0, 0, 1], axis_b: [0, 0, 1], motor: {angle: 1.0, stiffness: 50, damping: 5}}\n"
        "entities:\n  - name: rod\n    transform: {position: [0, -0.5, 0]}\n"
        "    shape: {kind: box, size: [0.05, 1.0, 0.05]}\n    rigid_body: {mass: 1.0}\n")
    app = App.load(str(tmp_path / "s.yaml"))
    w, rod, _ = hinged_rod({"angle": 1.0, "stiffness": 50.0, "damping": 5.0})
    for _ in range(120):
        app.step()
        w.step(1 / 60)
    ps = app.resources["physics"]
    assert np.allclose(ps.bodies.q[0], w.rotation(rod), atol=1e-12)
    assert np.allclose(ps.motor_torque(0), w.motor_torque(0), atol=1e-9)


def test_removing_the_joint_or_body_takes_the_motor():
    w, rod, j = hinged_rod({"angle": 1.0, "stiffness": 50.0})
    w.remove_joint(j)
    assert len(w.motors) == 0
    w, rod, j = hinged_rod({"angle": 1.0, "stiffness": 50.0})
    w.remove(rod)
    assert len(w.motors) == 0
    with pytest.raises(ValueError, match=r"motor_torque: no joint 0 \(joints now: none\)"):   # it went with its body
        w.motor_torque(j)


def test_add_motor_alone_drives_a_pair():
    """A motor added on its own (as a ragdoll's joints need) works like a joint's."""
    w = World(gravity=(0, -G, 0), substeps=4, floor=False, sleep=False)
    rod = w.add_body("box", size=(0.05, L, 0.05), mass=M, position=(0, -L / 2, 0))
    w.add_joint("hinge", rod, None, anchor_a=(0, L / 2, 0), axis_a=(0, 0, 1), axis_b=(0, 0, 1))
    k = w.add_motor(rod, None, axis_b=(0, 0, 1), angle=1.0, stiffness=50.0, damping=5.0)
    for _ in range(600):
        w.step(1 / 60)
    exact = brentq(lambda t: 50.0 * (1.0 - t) - M * G * (L / 2) * np.sin(t), 0.0, 1.0)
    assert abs(angle_of(w, rod) - exact) < 1e-9
    w.remove_joint(k)
    assert len(w.motors) == 0


@pytest.mark.parametrize("motor,message", [
    ({"angle": 1.0}, "a position target needs stiffness"),
    ({"angle": 1.0, "stiffness": -1}, "stiffness and damping must be 0 or more"),
    ({"velocity": 1.0, "max_torque": 0}, "max_torque must be above 0"),
    ({"velocity": 1.0, "stiffness": 3}, "a velocity motor takes no stiffness"),
    ({"target": [0, 0, 0, 2], "stiffness": 3}, "target must be a unit quaternion"),
    ({"angle": 1.0, "velocity": 2.0, "stiffness": 1}, "a position target .* or a velocity, one of them"),
    ({"speed": 1.0}, "unknown key 'speed'"),
])
def test_bad_motor_is_one_line(motor, message):
    w = World(floor=False)
    box = w.add_body("box", size=(0.2, 0.2, 0.2), position=(0, 1, 0))
    with pytest.raises(ValueError, match=message) as err:
        w.add_joint("hinge", box, None, anchor_b=(0, 1, 0), motor=motor)
    assert "\n" not in str(err.value)
    assert not w.owners.specs   # nothing half-added


def test_motor_on_a_distance_joint_is_refused():
    w = World(floor=False)
    box = w.add_body("box", size=(0.2, 0.2, 0.2), position=(0, 1, 0))
    with pytest.raises(ValueError, match="a motor belongs to a hinge or a ball joint"):
        w.add_joint("distance", box, None, anchor_b=(0, 2, 0), motor={"velocity": 1.0})
    with pytest.raises(ValueError, match="a ball joint's velocity is"):
        w.add_joint("ball", box, None, anchor_b=(0, 1, 0), motor={"velocity": 1.0})


def _servo_chain(velocity: bool = False):
    """Four links: a ball servo on the world, a hinge servo by rotation, two hinges by
    angle, the last a velocity motor with `velocity` (set_motors cannot make it a position
    one: no stiffness, as set_motor)."""
    w = World(gravity=(0, -G, 0), substeps=2, floor=False, sleep=False)
    top, ids, prev = np.array([0.0, 2.0, 0.0]), [], None
    for i, motor in enumerate([{"target": [0, 0, 0, 1], "stiffness": 30.0, "damping": 1.0},
                               {"target": [0, 0, 0, 1], "stiffness": 20.0, "damping": 1.0, "max_torque": 4.0},
                               {"angle": 0.0, "stiffness": 20.0, "damping": 1.0},
                               {"angle": 0.0, "stiffness": 10.0, "max_torque": 2.0} if not velocity else
                               {"velocity": 1.0, "max_torque": 2.0}]):
        body = w.add_body("box", size=(0.05, 0.3, 0.05), mass=0.5, position=top - [0.0, 0.15 + 0.3 * i, 0.0])
        kind, axis = ("ball", {}) if i == 0 else ("hinge", {"axis_a": (0, 0, 1), "axis_b": (0, 0, 1)})
        if prev is None:
            ids.append(w.add_joint(kind, body, None, anchor_a=(0, 0.15, 0), anchor_b=top, motor=motor, **axis))
        else:
            ids.append(w.add_joint(kind, body, prev, anchor_a=(0, 0.15, 0), anchor_b=(0, -0.15, 0), motor=motor,
                                   **axis))
        prev = body
    w.bodies.v[:, 0] = [0.3, 0.6, 0.9, 1.2]
    return w, ids


def test_set_motors_is_set_motor_on_each():
    """World.set_motors (one call a frame for a whole ragdoll) steps bit for bit as set_motor
    on each joint: rotations on a ball and a hinge, angles on hinges, over frames of
    changing targets."""
    from engine.math import quat

    one, ids = _servo_chain()
    many, _ = _servo_chain()
    for frame in range(90):
        turn = [quat.from_axis_angle(np.array([0.3, 0.0, 1.0]) / np.hypot(0.3, 1.0), 0.02 * frame),
                quat.from_axis_angle(np.array([0.0, 0.0, 1.0]), -0.01 * frame)]
        if frame % 2:
            for j, q in zip(ids[:2], turn, strict=True):
                one.set_motor(j, target=q)
            many.set_motors(ids[:2], target=np.array(turn))
        else:
            for j, a in zip(ids[2:], (0.3, -0.2 - 0.001 * frame), strict=True):
                one.set_motor(j, angle=a)
            many.set_motors(ids[2:], angle=[0.3, -0.2 - 0.001 * frame])
        one.step(1 / 60)
        many.step(1 / 60)
        for a, b in ((one.bodies.x, many.bodies.x), (one.bodies.q, many.bodies.q), (one.bodies.w, many.bodies.w)):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("kwargs,message", [
    ({"target": [[0, 0, 0, 1]]}, r"target must be 2 finite rotations \(x, y, z, w\), shape \(2, 4\)"),
    ({"target": [[0, 0, 0, 1], [0, 0, 0, 3]]}, "target 1 must be a unit quaternion"),
    ({"angle": [0.1, np.nan]}, "angle must be 2 finite numbers"),
    ({}, "give target .* or angle"),
    ({"target": [[0, 0, 0, 1]] * 2, "angle": [0, 0]}, "give target .* or angle"),
])
def test_bad_set_motors_is_one_line(kwargs, message):
    w, ids = _servo_chain()
    before = [s for s in w.motors.specs]
    with pytest.raises(ValueError, match=message) as err:
        w.set_motors(ids[:2], **kwargs)
    assert "\n" not in str(err.value) and str(err.value).startswith("set_motors: ")
    assert w.motors.specs == before   # nothing half-set
    with pytest.raises(ValueError, match=r"set_motors: no joint 99 \(joints now: 0, 1, "):
        w.set_motors([ids[0], 99], target=[[0, 0, 0, 1]] * 2)
    with pytest.raises(ValueError, match="set_motors: motor: an angle target belongs to a hinge"):
        w.set_motors(ids[:1], angle=[0.2])
    w, ids = _servo_chain(velocity=True)
    before = [s for s in w.motors.specs]
    with pytest.raises(ValueError, match="set_motors: motor: a position target needs stiffness"):
        w.set_motors(ids[2:], angle=[0.1, 0.2])   # the velocity motor has none: as set_motor, refused
    assert w.motors.specs == before


def _watch_taken(monkeypatch, taken: list) -> None:
    """Record in `taken`, at each sub-step's motors, whether a direct island took every
    motor row into its system (motor_step.rest sees what is left)."""
    from engine.physics import motor_step

    rest = motor_step.rest

    def watched(w, rows):
        taken.append(bool(rows.took.all()))
        rest(w, rows)

    monkeypatch.setattr(motor_step, "rest", watched)


def _pressed_rod(monkeypatch=None, taken=None, **limit):
    """A 0.5 m, 1 kg rod lying on the floor, hinged to the world at one end, its servo
    driving it 0.3 rad down into the floor (k 20 N m/rad): 2 s of frames; `taken`
    collects, per sub-step, whether the direct island took every motor row (the stages
    apart, through `monkeypatch`)."""
    if monkeypatch is not None:
        from helpers import the_stages_apart

        the_stages_apart(monkeypatch)
        _watch_taken(monkeypatch, taken)
    w = World(substeps=4, sleep=False)
    rod = w.add_body("box", size=(0.5, 0.04, 0.1), mass=1.0, position=(0.25, 0.02, 0.0))
    j = w.add_joint("hinge", rod, None, anchor_a=(-0.25, 0.0, 0.0), anchor_b=(0.0, 0.02, 0.0),
                    motor={"angle": -0.3, "stiffness": 20.0, "damping": 1.0, **limit})
    for _ in range(120):
        w.step(1 / 60)
    return w, rod, j


def test_a_servo_pressing_a_limb_on_the_floor_is_solved_with_its_contacts(monkeypatch):
    """A powered joint whose body rests on the floor is one island with motors and
    contacts: its motor rows are solved in the island's one direct system with the
    contacts and the hinge (every sub-step after the first contact), not in a stage of
    their own. At rest the floor holds the rod level and the servo's torque is the PD
    law's k (goal - angle) = 20 x 0.3 = 6 N m, the contacts taking the rest, less what its
    rows take off for the load's half kick through the hinge alone (h k + c) h / 2 alpha,
    alpha = m g (L / 2) / I_pivot (0.066 N m: the floor, not the servo, holds that share):
    with the stages apart and in the frame's one call, the same state bit for bit."""
    from helpers import world_state

    taken: list[bool] = []
    w, rod, j = _pressed_rod(monkeypatch, taken)
    assert len(taken) == 480 and all(taken[8:]), taken[:12]
    tilt = 2.0 * np.arcsin(w.rotation(rod)[2])
    assert abs(tilt) < 2e-3 and abs(w.position(rod)[1] - 0.02) < 1e-3, (tilt, w.position(rod))
    torque = w.motor_torque(j)
    h, size = 1 / 240, np.array([0.5, 0.04])
    alpha = 9.81 * size[0] / 2 / ((size @ size) / 12 + (size[0] / 2) ** 2)
    law = -20.0 * (0.3 + tilt) + (h * 20.0 + 1.0) * h / 2 * alpha
    assert abs(torque[2] - law) < 0.005 * 6.0 and np.abs(torque[:2]).max() < 1e-9, (torque, law)
    monkeypatch.undo()
    one_call = _pressed_rod()[0]
    np.testing.assert_array_equal(world_state(one_call), world_state(w))


def test_a_motor_alone_spins_a_box_on_the_floor_at_its_rate_against_friction(monkeypatch):
    """A rigid velocity motor on a box lying on the floor, no joint (World.add_motor, b the
    world): its row is solved in one system with the box's four contacts, whose friction
    slides at its disc, so the box turns at the motor's 2 rad/s exactly (a motor solved
    before the contacts would lose friction's share every sub-step), does not wander,
    and the motor's torque is what the sliding friction takes: mu m g times the mean
    distance of the box's base to its centre, here for four corner contacts of a 0.4 m
    square, mu m g 0.2 sqrt 2."""
    taken: list[bool] = []
    _watch_taken(monkeypatch, taken)
    w = World(substeps=4, sleep=False)
    box = w.add_body("box", size=(0.4, 0.2, 0.4), mass=2.0, position=(0.0, 0.1, 0.0), friction=0.5)
    k = w.add_motor(box, None, axis_b=(0, 1, 0), velocity=2.0)
    for _ in range(60):
        w.step(1 / 60)
    assert all(taken[8:]), taken[:12]
    assert abs(w.angular_velocity(box)[1] - 2.0) < 1e-6, w.angular_velocity(box)
    assert np.abs(w.position(box)[[0, 2]]).max() < 1e-6 and np.abs(w.velocity(box)).max() < 1e-6
    friction = 0.5 * 2.0 * 9.81 * 0.2 * np.sqrt(2.0)
    assert abs(w.motor_torque(k)[1] - friction) < 0.01 * friction, (w.motor_torque(k), friction)


def test_a_servo_pressing_on_the_floor_at_its_torque_limit_gives_that_torque(monkeypatch):
    """The pressed rod's servo limited to 2 N m (its PD law asks 6): in the island's one
    system its row is held at the bound (the outer active set, island_motors.bounded), so
    it presses with exactly 2 N m, the floor still holds the rod level, and the frame's
    one call and the stages apart agree bit for bit."""
    from helpers import world_state

    taken: list[bool] = []
    w, rod, j = _pressed_rod(monkeypatch, taken, max_torque=2.0)
    assert all(taken[8:])
    torque = w.motor_torque(j)
    assert abs(torque[2] + 2.0) < 1e-9 and np.abs(torque[:2]).max() < 1e-9, torque
    assert abs(2.0 * np.arcsin(w.rotation(rod)[2])) < 2e-3
    monkeypatch.undo()
    np.testing.assert_array_equal(world_state(_pressed_rod(max_torque=2.0)[0]), world_state(w))
