"""engine.physics.World from a plain script (no App, no window): bodies, joints, the step,
the state read back by id, the contacts, per-body friction, and bad input as one line."""

from __future__ import annotations

import re

import numpy as np
import pytest
from helpers import python

from engine.math import quat
from engine.physics import World

DT = 1 / 60


def test_world_needs_no_app_and_no_window():
    """A script that imports only engine.physics steps a World without pyglet or the App."""
    code = ("import sys\nfrom engine.physics import World\nw = World()\nb = w.add_body('sphere', radius=0.1, "
            "position=(0, 1, 0))\nw.step(1 / 60)\nprint(sorted(m for m in sys.modules if m.startswith('pyglet') "
            "or m.startswith('engine.run') or m.startswith('engine.builtins')))")
    out = python(code)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_free_fall_then_rest_on_the_floor():
    """A 0.1 m ball dropped from 1 m follows y0 + g t^2 / 2 exactly (to 1e-9 m) until it
    touches, then rests on the floor at its radius with four sub-steps a frame; the
    contacts name it and the floor (None), normal +y."""
    w = World(substeps=4, sleep=False)
    ball = w.add_body("sphere", radius=0.1, position=(0, 1, 0))
    for f in range(1, 21):
        w.step(DT)
        assert w.position(ball)[1] == pytest.approx(1 - 0.5 * 9.81 * (f * DT) ** 2, abs=1e-9)
    for _ in range(100):
        w.step(DT)
    assert w.position(ball)[1] == pytest.approx(0.1, abs=2e-4)
    assert np.abs(w.velocity(ball)).max() < 1e-6
    con = w.contacts()
    assert con["a"] == [ball] and con["b"] == [None] and np.allclose(con["normal"], [[0, 1, 0]])


def test_ids_stay_when_a_body_goes_and_joints_come_and_go():
    """Three bodies; the middle one removed: the others keep their ids and state. A rod to
    the world holds its length to 1e-9 m while swinging; removed, the bob falls at g."""
    w = World(substeps=4, sleep=False, floor=False)
    a = w.add_body("box", size=(0.1, 0.1, 0.1), position=(1, 2, 0))
    mid = w.add_body("sphere", radius=0.1, position=(5, 5, 5))
    bob = w.add_body("sphere", radius=0.05, position=(0.6, 2, 0))
    w.remove(mid)
    assert w.position(bob).tolist() == [0.6, 2, 0] and w.position(a).tolist() == [1, 2, 0]
    rod = w.add_joint("distance", bob, None, anchor_b=(0, 2, 0))
    w.remove(a)
    for _ in range(60):
        w.step(DT)
        assert np.linalg.norm(w.position(bob) - [0, 2, 0]) == pytest.approx(0.6, abs=1e-9)
    w.remove_joint(rod)
    x0, v0 = w.position(bob), w.velocity(bob)
    for _ in range(10):
        w.step(DT)
    t = 10 * DT
    assert np.allclose(w.position(bob), x0 + v0 * t + 0.5 * np.array([0, -9.81, 0]) * t * t, atol=1e-9)
    with pytest.raises(ValueError, match="remove: no body 1"):
        w.remove(mid)


def test_each_body_has_its_own_friction():
    """On a 20 degree ramp (world friction 0.5) a box of friction 0.2 slides (the pair's
    geometric mean, 0.316, is under tan 20 = 0.364) at g (sin 20 - 0.316 cos 20), to 1 mm
    over 2 s; a box of friction 0.5 holds."""
    def run(mu):
        w = World(substeps=4, sleep=False, floor=False, friction=0.5)
        q = quat.from_axis_angle([0.0, 0.0, 1.0], np.radians(20))
        r = quat.to_matrix(q[None])[0]
        w.add_body("box", size=(6, 0.2, 1), fixed=True, position=(0, 1, 0), rotation=q)
        box = w.add_body("box", size=(0.2, 0.2, 0.2), position=np.array([0, 1, 0]) + r @ [2.7, 0.2, 0],
                         rotation=q, friction=mu)
        x0 = w.position(box)
        for _ in range(120):
            w.step(DT)
        return -(w.position(box) - x0) @ r[:, 0]

    mu = np.sqrt(0.2 * 0.5)
    a = 9.81 * (np.sin(np.radians(20)) - mu * np.cos(np.radians(20)))
    assert run(0.2) == pytest.approx(0.5 * a * 4.0, abs=1e-3)
    assert abs(run(0.5)) < 1e-6


@pytest.mark.parametrize("call, message", [
    (lambda w: w.add_body("cone"), "add_body: shape must be one of box, sphere, capsule"),
    (lambda w: w.add_body("box", mass=0), re.escape("add_body: mass must lie in [1e-06, 1e+09] kg (got 0)")),
    (lambda w: w.add_body("box", mass=1e12), re.escape("add_body: mass must lie in [1e-06, 1e+09] kg (got 1e+12)")),
    (lambda w: w.add_body("box", size=(1, 0, 1)), "add_body: a box's size must be above 0"),
    (lambda w: w.add_body("sphere", position=(0, np.nan, 0)), "add_body: position must be 3 finite numbers"),
    (lambda w: w.add_body("box", rotation=(0, 0, 0, 2)), "add_body: rotation must be a unit quaternion"),
    (lambda w: w.add_body("box", friction=-1), "add_body: friction must be 0 or more"),
    (lambda w: w.add_joint("ball", 7), "add_joint: no body 7"),
    (lambda w: w.add_joint("weld", 0), "add_joint: joint.type:"),
    (lambda w: w.remove_joint(3), "remove_joint: no joint 3"),
    (lambda w: w.add_body("box", size="big"), re.escape("add_body: size must be 3 finite numbers (got 'big')")),
    (lambda w: w.add_body("box", mass="heavy"), re.escape("add_body: mass must be a number (got 'heavy')")),
    (lambda w: w.add_body("sphere", radius="x"), re.escape("add_body: radius must be a number (got 'x')")),
    (lambda w: w.set_shape(0, "cone"), "set_shape: shape must be one of box, sphere, capsule"),
    (lambda w: World(gravity="down"), re.escape("World: gravity must be 3 finite numbers (got 'down')")),
    (lambda w: World(substeps=2.5), re.escape("World: substeps must be a whole number, 1 or more (got 2.5)")),
    (lambda w: World(friction=-0.1), re.escape("World: friction must be 0 or more (got -0.1)")),
    (lambda w: w.step(-1 / 60), "step: dt must be a positive, finite number of seconds"),
    (lambda w: w.step(float("nan")), "step: dt must be a positive, finite number of seconds"),
    (lambda w: w.step(0), "step: dt must be a positive, finite number of seconds"),
    (lambda w: w.position(9), "position: no body 9"),
    (lambda w: w.velocity(9), "velocity: no body 9"),
    (lambda w: w.joint_error(4), re.escape("joint_error: no joint 4 (joints now: none)")),
    (lambda w: w.set_motor(2, angle=1.0), re.escape("set_motor: no joint 2 (joints now: none)")),
    (lambda w: w.set_motors([2], angle=[1.0]), re.escape("set_motors: no joint 2 (joints now: none)")),
    (lambda w: (w.add_joint("ball", 0, None), w.motor_torque(0)), "motor_torque: joint 0 has no motor"),
])
def test_bad_input_is_one_line(call, message):
    w = World()
    w.add_body("box")
    with pytest.raises(ValueError, match=message) as err:
        call(w)
    assert "\n" not in str(err.value)


def test_a_scene_gives_friction_and_bullet_per_body(tmp_path):
    """`rigid_body: {bullet: true}` in a scene: a 60 m/s ball hits the free box (the World
    underneath is the scene's resource); `friction: 0.2` reaches the World's per-body
    array; a negative friction is a one-line error."""
    from helpers import assert_one_line_error, engine

    from engine.run.app import App

    text = ("physics: {gravity: [0, 0, 0], floor: false, substeps: 4, sleep: false}\nentities:\n"
            "  - name: box\n    transform: {position: [1, 0, 0]}\n    shape: {kind: box, size: [0.2, 0.2, 0.2]}\n"
            "    rigid_body: {mass: 1.0, friction: 0.2}\n"
            "  - name: ball\n    transform: {position: [0, 0, 0]}\n    shape: {kind: sphere, radius: 0.05}\n"
            "    rigid_body: {mass: 0.1, linear_velocity: [60, 0, 0], bullet: true}\n")
    (tmp_path / "s.yaml").write_text(text)
    app = App.load(str(tmp_path / "s.yaml"))
    ps = app.resources.physics
    assert isinstance(ps, World) and ps.colliders.mu.tolist() == [0.2, 0.5]
    for _ in range(10):
        app.step()
    box, ball = ps.keys
    assert ps.position(ball)[0] < ps.position(box)[0] and ps.velocity(box)[0] == pytest.approx(6 / 1.1)
    (tmp_path / "bad.yaml").write_text(text.replace("friction: 0.2", "friction: -1"))
    assert_one_line_error(engine("validate", str(tmp_path / "bad.yaml")), "friction must be 0 or more")


def test_removing_a_body_keys_the_never_colliding_pairs_once_and_right(monkeypatch):
    """Three boxes in a chain (0-1, 1-2 jointed) and a fourth: taking out box 0 keys the
    broadphase's never-colliding pairs once (not again on the reset after the joints'
    refresh), and for the new count: the one joint left, (0, 1) now, keyed as 0 * 3 + 1."""
    from engine.physics.broadphase import SweepAndPrune

    w = World(floor=False, gravity=(0, 0, 0))
    ids = [w.add_body("box", size=(0.2, 0.2, 0.2), position=(0.3 * k, 0, 0)) for k in range(4)]
    w.add_joint("ball", ids[0], ids[1], anchor_a=(0.15, 0, 0))
    w.add_joint("ball", ids[1], ids[2], anchor_a=(0.15, 0, 0))
    calls = []
    real = SweepAndPrune.set_skip
    monkeypatch.setattr(SweepAndPrune, "set_skip", lambda self, skip: (calls.append(len(skip)), real(self, skip)))
    w.remove(ids[0])
    broad = w.colliders.broad
    assert calls == [1] and broad.n == 3 and broad.skip_keys.tolist() == [1]
    w.step(DT)
    assert not any({int(a), int(b)} == {0, 1} for a, b in zip(w.contacts()["a"], w.contacts()["b"], strict=True))


def test_a_joints_list_loads_whole_and_names_its_bad_entry():
    """engine.physics.joints_load on a plain World: a 1 m rod whose bob starts 1.2 m out
    is moved onto the rod (returns 0.2 m off), swings on it at the rod's length; an entry
    naming no body is a JointLoadError naming that entry."""
    from engine.physics.joint_spec import JointSpec
    from engine.physics.joints_load import JointLoadError, load_joints

    w = World(floor=False, sleep=False)
    bob = w.add_body("sphere", radius=0.05, position=(1.2, 2.0, 0.0))
    rod = JointSpec("distance", w.bodies.names[bob], anchor_b=(0.0, 2.0, 0.0), length=1.0)
    assert load_joints(w, [rod]) == pytest.approx(0.2, abs=1e-9)
    assert np.linalg.norm(w.position(bob) - [0, 2, 0]) == pytest.approx(1.0, abs=1e-9)
    for _ in range(30):
        w.step(DT)
    assert np.linalg.norm(w.position(bob) - [0, 2, 0]) == pytest.approx(1.0, abs=1e-9)
    assert w.position(bob)[1] < 2.0 - 1e-3   # it swung down
    w2 = World(floor=False)
    w2.add_body("sphere", radius=0.05, position=(1.0, 2.0, 0.0))
    with pytest.raises(JointLoadError, match="joints.1: no rigid body named 'nobody'") as err:
        load_joints(w2, [JointSpec("distance", "body0", length=1.0), JointSpec("ball", "nobody")])
    assert err.value.where == (1,)


@pytest.mark.parametrize("extra", [1, 2])
def test_a_body_added_after_a_joint_falls_freely(extra):
    """A still pendulum bob on a ball joint, then `extra` free boxes added far from it: each
    falls g t^2 / 2 in 0.5 s (a joints' Jacobian cached for the old body count was once
    reused while the bob stayed still: its world row, padded as body N, held the first
    added box in the air, and two added boxes failed the step; the joint solver is now
    kept per body count)."""
    w = World(substeps=4, sleep=False, floor=False)
    bob = w.add_body("box", size=(1, 0.2, 1), mass=20.0, position=(0, 1, 0))
    w.add_joint("ball", bob, None, anchor_b=(0, 1, 0))
    boxes = [w.add_body("box", size=(0.2, 0.2, 0.2), position=(5 + k, 3, 0)) for k in range(extra)]
    for _ in range(30):
        w.step(DT)
    for box in boxes:
        assert w.position(box)[1] == pytest.approx(3 - 0.5 * 9.81 * 0.25, abs=1e-3)
    assert np.abs(w.position(bob) - [0, 1, 0]).max() < 1e-9


def test_round_shapes_touch_where_geometry_says():
    """The compiled sphere and capsule pairs against closed forms: two crossed capsules
    (axes 0.25 m apart, radii 0.1 and 0.2) overlap 0.05 m along the line between their
    axes, at the midpoint of the overlap; a sphere by a capsule's end cap; two spheres
    apart by more than the margin give nothing; a box and a sphere still go by the box."""
    from engine.physics import collide

    w = World(floor=False, collisions=True)
    w.add_body("capsule", radius=0.1, height=1.0, position=(0, 0, 0))                       # along y
    w.add_body("capsule", radius=0.2, height=1.0, position=(0.25, 0.1, 0),
               rotation=quat.from_axis_angle([1.0, 0, 0], np.pi / 2))                        # along z
    w.add_body("sphere", radius=0.1, position=(0, 0.5 + 0.15, 0))                            # into capsule 0's cap
    w.add_body("sphere", radius=0.1, position=(5, 0, 0))
    w.add_body("sphere", radius=0.1, position=(5.2 + 0.01, 0, 0))                            # 1 cm apart
    w.add_body("box", size=(0.2, 0.2, 0.2), position=(-5, 0, 0))
    w.add_body("sphere", radius=0.1, position=(-5, 0.18, 0))                                 # 2 cm into the box's top
    con = collide.find(w.colliders, w.bodies)
    got = {(int(a), int(b)): (p, n, d) for a, b, p, n, d in zip(con.a, con.b, con.point, con.normal, con.depth,
                                                                  strict=True)}
    assert set(got) == {(0, 1), (0, 2), (6, 5)}
    p, n, d = got[(0, 1)]
    assert d == pytest.approx(0.05, abs=1e-12) and np.allclose(n, [-1, 0, 0], atol=1e-12)
    assert np.allclose(p, [0.25 - 0.2 + 0.025, 0.1, 0], atol=1e-12)
    p, n, d = got[(0, 2)]
    assert d == pytest.approx(0.05, abs=1e-12) and np.allclose(n, [0, -1, 0], atol=1e-12)
    assert np.allclose(p, [0, 0.575, 0], atol=1e-12)
    _, n, d = got[(6, 5)]
    assert d == pytest.approx(0.02, abs=1e-12) and np.allclose(n, [0, 1, 0], atol=1e-12)


def test_joints_added_one_by_one_project_the_velocities_once(monkeypatch):
    """add_joint defers its velocity projection (the inelastic catch) to the next read or
    step, so a chain of N joints added one by one builds the joints' solver once, not N
    times over ever more joints; what a read sees equals projecting at each add (nested
    projections: the last one's answer), to roundoff."""
    from engine.physics import integrators, joint_solver

    def chain() -> tuple[World, list[int]]:
        w = World(floor=False, sleep=False)
        ids = [w.add_body("box", size=(0.1, 0.1, 0.1), position=(0.2 * k, 1.0, 0.0),
                          velocity=(0.3 * k, -0.5, 0.1 * (-1) ** k), angular_velocity=(0.0, 0.2 * k, 0.0))
               for k in range(8)]
        return w, ids

    built = []
    real = joint_solver.JointSolver.__init__

    def counted(self, *args, **kwargs):
        built.append(1)
        real(self, *args, **kwargs)

    monkeypatch.setattr(joint_solver.JointSolver, "__init__", counted)
    w, ids = chain()
    w.add_joint("ball", ids[0], None, anchor_a=(0.0, 0.0, 0.0), anchor_b=(0.0, 1.0, 0.0))
    for k in range(1, 8):
        w.add_joint("ball", ids[k], ids[k - 1], anchor_a=(-0.1, 0.0, 0.0), anchor_b=(0.1, 0.0, 0.0))
    assert not built   # nothing projected yet
    deferred = np.array([np.concatenate([w.velocity(k), w.angular_velocity(k)]) for k in ids])
    assert len(built) == 1
    ref, rids = chain()
    for k in range(8):
        b = None if k == 0 else rids[k - 1]
        anchors = ({"anchor_a": (0.0, 0.0, 0.0), "anchor_b": (0.0, 1.0, 0.0)} if k == 0
                   else {"anchor_a": (-0.1, 0.0, 0.0), "anchor_b": (0.1, 0.0, 0.0)})
        ref.add_joint("ball", rids[k], b, **anchors)
        integrators.project_velocities(ref.bodies, ref.joints)   # at each add, as before
        ref.unprojected = False
    each = np.concatenate([ref.bodies.v, ref.bodies.w], axis=1)
    assert np.abs(deferred - each).max() < 1e-12 * max(1.0, np.abs(each).max())
    assert np.abs(deferred).max() > 0.1   # the chain still moves: the projection took out only what the joints forbid


def test_a_long_step_is_split_and_gains_no_energy():
    """step(dt) with dt / substeps over MAX_SUBSTEP takes more sub-steps (the fewest
    multiple of `substeps` no longer than it): a ball dropped from 1 m and stepped at
    0.5 s never rises above where it started and rests on the floor within the contacts'
    resting offset at that sub-step (g h^2 / 2), as at 1/30 s. Unsplit, it climbed to
    1.33 m and stayed there."""
    from engine.physics.world import MAX_SUBSTEP, substeps_for

    assert substeps_for(1 / 60, 1) == 1 and substeps_for(1 / 30, 1) == 1 and substeps_for(1 / 60, 4) == 4
    assert substeps_for(0.5, 1) == 15 and substeps_for(0.5, 4) == 16 and substeps_for(0.1, 2) == 4
    for dt in (1 / 30, 0.5, 2.0):
        w = World(substeps=1, sleep=False)
        ball = w.add_body("sphere", radius=0.1, mass=1.0, position=(0.0, 1.0, 0.0))
        heights = []
        for _ in range(max(3, int(3.0 / dt))):
            w.step(dt)
            heights.append(w.position(ball)[1])
        h = dt / substeps_for(dt, 1)
        assert h <= MAX_SUBSTEP + 1e-12
        assert max(heights) <= 1.0
        assert abs(heights[-1] - 0.1) <= 9.81 * h * h / 2 + 1e-4
        assert abs(w.velocity(ball)[1]) < 1e-6


def test_joint_error_is_the_gap_between_anchors():
    """joint_error: 0 where the joints hold (RATTLE keeps them to 1e-10 m), the moved
    anchor's distance after a set_pose pulls one body off, per joint or over all."""
    w = World(floor=False, sleep=False)
    a = w.add_body("box", size=(0.1, 0.1, 0.1), position=(0.0, 1.0, 0.0))
    b = w.add_body("box", size=(0.1, 0.1, 0.1), position=(0.0, 0.8, 0.0))
    top = w.add_joint("ball", a, None, anchor_a=(0.0, 0.1, 0.0), anchor_b=(0.0, 1.1, 0.0))
    low = w.add_joint("ball", b, a, anchor_a=(0.0, 0.1, 0.0), anchor_b=(0.0, -0.1, 0.0))
    w.set_velocity(b, velocity=(1.0, 0.0, 0.0))
    for _ in range(120):
        w.step(1 / 240)
    assert w.joint_error() < 1e-9
    w.set_pose(b, position=w.position(b) + np.array([0.03, 0.0, 0.04]))
    assert w.joint_error(low) == pytest.approx(0.05, abs=1e-9)
    assert w.joint_error(top) < 1e-9 and w.joint_error() == pytest.approx(0.05, abs=1e-9)


def test_a_step_that_fails_leaves_the_world_where_it_began():
    """A step whose forces() makes a body non-finite (a NaN force), or raises, keeps
    nothing: the bodies are bit for bit where the step began, the line names the body,
    and the World goes on from there once the cause is gone, as a twin that never took
    the failed step does (to 1e-6 m: only the dropped warm starts differ)."""
    def made() -> tuple[World, int, int]:
        w = World(substeps=4, sleep=False)
        box = w.add_body("box", size=(0.2, 0.2, 0.2), mass=1.0, position=(0.0, 0.3, 0.0))
        bob = w.add_body("sphere", radius=0.05, mass=0.5, position=(0.5, 1.0, 0.0))
        w.add_joint("ball", bob, None, anchor_b=(0.0, 1.0, 0.0))
        return w, box, bob

    w, box, bob = made()
    twin = made()[0]
    for _ in range(30):
        w.step(1 / 60)
        twin.step(1 / 60)
    state = [a.copy() for a in (w.bodies.x, w.bodies.q, w.bodies.v, w.bodies.w)]

    def nan_force():
        w.params.extra_force = np.full((len(w.bodies), 3), np.nan)
        w.params.extra_torque = np.zeros((len(w.bodies), 3))

    with pytest.raises(ValueError, match="step: body 'body0' went non-finite; the World is back where this step"):
        w.step(1 / 60, forces=nan_force)

    def broken():
        raise RuntimeError("a plugin's bug")

    with pytest.raises(RuntimeError, match="a plugin's bug"):
        w.step(1 / 60, forces=broken)
    for a, b in zip(state, (w.bodies.x, w.bodies.q, w.bodies.v, w.bodies.w), strict=True):
        np.testing.assert_array_equal(a, b)
    for _ in range(60):
        w.step(1 / 60)
        twin.step(1 / 60)
    assert np.all(np.isfinite(w.bodies.x))
    assert np.abs(w.bodies.x - twin.bodies.x).max() < 1e-6
    assert w.joint_error() < 1e-9


def test_a_resting_body_sleeps_after_a_second_whatever_the_frame_time():
    """Sleep counts still frames, as many as make STILL_FOR (1 s) at the frame time: a box
    resting on the floor sleeps 1 s in at 1/60, 1/240 and 1/30 s frames (it slept after
    60 frames, 0.25 s at 1/240 s and 2 s at 1/30 s)."""
    from engine.physics.sleep import STILL_FOR, frames_for

    assert frames_for(1 / 60) == 60 and frames_for(1 / 240) == 240 and frames_for(0.5) == 2 and frames_for(5.0) == 1
    for dt in (1 / 60, 1 / 240, 1 / 30):
        w = World(substeps=1)
        box = w.add_body("box", size=(0.2, 0.2, 0.2), position=(0.0, 0.1, 0.0))
        frames = 0
        while w.awake(box) and frames < 1000:
            w.step(dt)
            frames += 1
        assert abs(frames * dt - STILL_FOR) <= dt + 1e-9
