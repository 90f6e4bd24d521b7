"""hw4 (so far): the pendulum against the exact large-angle period, energy and rod length;
the seed's damped Euler; chains of ball-jointed capsules; bad input and NaN stops."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import assert_one_line_error, engine
from scipy.special import ellipk

G = 9.81


def run(tmp_path, scene: str, seconds: float, *sets: str) -> list[dict]:
    out = tmp_path / "d.jsonl"
    args = ["run", scene, "--no-render", "--seconds", str(seconds), "--dump-state", str(out)]
    for s in sets:
        args += ["--set", s]
    proc = engine(*args, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return [json.loads(line) for line in out.read_text().splitlines()]


def period(states: list[dict]) -> float:
    t = np.array([s["t"] for s in states])
    x = np.array([s["entities"]["bob"]["position"][0] for s in states])
    i = np.flatnonzero((x[:-1] > 0) & (x[1:] <= 0))
    crossings = t[i] + (t[i + 1] - t[i]) * x[i] / (x[i] - x[i + 1])
    return float(np.diff(crossings).mean())


EXACT = 4 * np.sqrt(1.0 / G) * ellipk(np.sin(np.radians(30) / 2) ** 2)
SWING = G * (1 - np.cos(np.radians(30)))  # the bob's energy above its lowest point, J


@pytest.fixture(scope="module")
def pendulum(tmp_path_factory):
    return run(tmp_path_factory.mktemp("p"), "games/pendulum.yaml", 60)


def test_pendulum_period_energy_rod(pendulum):
    assert abs(period(pendulum) - EXACT) / EXACT < 2e-5
    e = np.array([s["metrics"]["kinetic_energy"] + s["metrics"]["potential_energy"] for s in pendulum])
    assert (e.max() - e.min()) / SWING < 1e-3
    assert max(s["metrics"]["constraint_error"] for s in pendulum) < 1e-6
    assert pendulum[-1]["t"] == pytest.approx(60.0)


def test_damped_euler_stays_finite_and_keeps_the_period(tmp_path):
    """The seed's damped forward Euler: finite for 60 s, the period within 1e-3, and the
    energy falls from each turning point to the next (forward Euler gains h^2 w^2 E every
    step, damping takes 2 c h KE, so within a step near a turning point it cannot fall;
    see engine/physics/integrators.py)."""
    states = run(tmp_path, "games/pendulum.yaml", 60, "physics.integrator=damped_euler", "physics.damping=0.05",
                 "physics.ks=100", "physics.kd=20")
    ke = np.array([s["metrics"]["kinetic_energy"] for s in states])
    e = ke + np.array([s["metrics"]["potential_energy"] for s in states])
    assert np.all(np.isfinite(e)) and e[-1] < e[0]
    turns = np.flatnonzero((ke[1:-1] < ke[:-2]) & (ke[1:-1] <= ke[2:])) + 1
    assert len(turns) > 50 and np.all(np.diff(e[turns]) < 0)
    assert abs(period(states[:400]) - EXACT) / EXACT < 1e-3


@pytest.mark.parametrize("links, seconds", [(10, 10), (50, 10)])
def test_chain_joints_hold(tmp_path, links, seconds):
    states = run(tmp_path, "games/chain.yaml", seconds, f"chain.links={links}")
    assert max(s["metrics"]["constraint_error"] for s in states) < 1e-4
    e = np.array([s["metrics"]["kinetic_energy"] + s["metrics"]["potential_energy"] for s in states])
    assert abs(e[-1] - e[0]) / abs(e[0]) < 0.01
    assert len(states[-1]["entities"]) == links + 2  # the links, the anchor and the camera
    assert "angular_velocity" in states[-1]["entities"]["link000"]


@pytest.mark.parametrize("body, needles", [
    ("rigid_body: {mass: 0}", ["mass must lie in [1e-06, 1e+09] kg"]),
    ("rigid_body: {mass: -1}", ["mass must lie in [1e-06, 1e+09] kg"]),
    ("rigid_body: {mass: 1.0e-320}", ["mass must lie in [1e-06, 1e+09] kg"]),  # found by fuzzing: a division by 0
    ("rigid_body: {mass: 1, inertia: [0, 1, 1]}", ["singular inertia"]),
])
def test_bad_bodies(tmp_path, body, needles):
    text = (tmp_path / "s.yaml")
    text.write_text("joints:\n  - {type: distance, a: bob, b: world, anchor_b: [0, 2, 0]}\nentities:\n  - name: bob\n"
                    f"    transform: {{position: [0.5, 1.0, 0]}}\n    {body}\n")
    assert_one_line_error(engine("validate", str(text)), "s.yaml:6:", *needles)


def test_joint_naming_a_missing_body(tmp_path):
    (tmp_path / "s.yaml").write_text("joints:\n  - {type: ball, a: ghost, b: world}\nentities:\n  - name: bob\n"
                                     "    transform: {position: [0, 1, 0]}\n    rigid_body: {mass: 1}\n")
    assert_one_line_error(engine("validate", str(tmp_path / "s.yaml")), "s.yaml:2:", "no rigid body named 'ghost'")


def test_non_finite_stops_with_the_body_and_frame(tmp_path):
    (tmp_path / "s.yaml").write_text("entities:\n  - name: rocket\n    transform: {position: [0, 1, 0]}\n"
                                     "    rigid_body: {mass: 1, linear_velocity: [1.0e+308, 0, 0]}\n")
    out = tmp_path / "d.jsonl"
    proc = engine("run", str(tmp_path / "s.yaml"), "--no-render", "--frames", "10", "--dump-state", str(out))
    assert_one_line_error(proc, "body 'rocket' went non-finite at frame 1", code=1)  # bad state: exit 1
    assert not out.exists()


def test_mouse_spring_drags_a_body():
    """hw4.yaml: pick mode on, grab the bob, drag it sideways: the spring pulls it there;
    the rod still holds."""
    from helpers import ROOT

    from engine.components import Transform
    from engine.core import camera as cm
    from engine.run.app import App
    from engine.run.input import Event

    app = App.load(str(ROOT / "games" / "hw4.yaml"))
    bob = app.world.by_name("bob")
    w, h = app.input.width, app.input.height

    def screen(p):
        clip = cm.projection_matrix(app.camera, w, h) @ cm.view_matrix(app.camera) @ np.append(p, 1.0)
        ndc = clip[:3] / clip[3]
        return (ndc[0] + 1) / 2 * w, (ndc[1] + 1) / 2 * h

    app.deliver(Event(frame=0, type="key_press", key="SPACE"))
    x, y = screen(app.world.get(bob, Transform).position)
    app.deliver(Event(frame=0, type="mouse_press", x=x, y=y, button="left"))
    assert app.resources.picking.entity == bob
    start = app.world.get(bob, Transform).position.copy()
    for _ in range(60):  # drag 4 px a frame to the left for a second
        x -= 4
        app.deliver(Event(frame=app.frame, type="mouse_drag", x=x, y=y, dx=-4, dy=0, buttons=["left"]))
        app.step()
    end = app.world.get(bob, Transform).position
    drag = app.resources.picking.drag_point
    # pulled most of the way (the rod keeps it from reaching a point beyond its length)
    assert end[0] < start[0] - 0.5
    assert np.linalg.norm(end - drag) < 0.5 * np.linalg.norm(start - drag)
    assert app.plugins.call("dump_metrics", app=app)  # still consistent
    from engine.builtins.physics import PhysicsState
    from engine.physics.constraints import joint_gaps

    ps: PhysicsState = app.resources.physics
    assert joint_gaps(ps.joints, ps.bodies.x, ps.bodies.q).max() < 1e-6
    assert app.camera.frozen


def test_bodies_come_to_rest_on_the_floor(tmp_path):
    """games/boxes.yaml over 10 s: each body settles at its resting height and stays put
    (drift under 1 mm, sink under 2 mm, tilt under 0.5 degrees once at rest)."""
    states = run(tmp_path, "games/boxes.yaml", 10)
    rest = {"box": 0.2, "tilted": 0.1, "ball": 0.15, "pill": 0.08}
    settled = states[120:]  # after 2 s
    for name, height in rest.items():
        pos = np.array([s["entities"][name]["position"] for s in settled])
        assert np.abs(pos[:, 1] - height).max() < 2e-3, name
        assert np.linalg.norm(pos[-1, [0, 2]] - pos[0, [0, 2]]) < 1e-3, name
        q = np.array([s["entities"][name]["rotation"] for s in settled])
        tilt = 2 * np.degrees(np.arccos(np.clip(np.abs(np.sum(q * q[0], axis=1)), 0, 1)))
        assert tilt.max() < 0.5, name
    assert states[-1]["metrics"]["kinetic_energy"] < 1e-8


def test_whip_stays_finite_and_joined(tmp_path):
    """A 10-link chain released horizontally: its end whips past 100 rad/s; the joints
    hold within 1 mm and nothing goes non-finite."""
    states = run(tmp_path, "games/chain.yaml", 3, "chain.links=10", "chain.release_angle=90")
    assert max(s["metrics"]["constraint_error"] for s in states) < 1e-3
    spin = max(np.linalg.norm(e["angular_velocity"]) for s in states for n, e in s["entities"].items()
               if n.startswith("link"))
    assert spin > 100


def test_rk4_pendulum(tmp_path):
    states = run(tmp_path, "games/pendulum.yaml", 6, "physics.integrator=rk4", "physics.ks=100", "physics.kd=20")
    assert abs(period(states) - EXACT) / EXACT < 1e-6
    e = np.array([s["metrics"]["kinetic_energy"] + s["metrics"]["potential_energy"] for s in states])
    assert (e.max() - e.min()) / SWING < 1e-5
    assert max(s["metrics"]["constraint_error"] for s in states) < 1e-7


def _door(tmp_path, joint_extra: str, body_extra: str) -> None:
    """s.yaml: a 0.8 m door on a world hinge along z at (0, 1, 0)."""
    (tmp_path / "s.yaml").write_text(
        "physics: {integrator: rattle, substeps: 4, floor: false}\n"
        "joints:\n  - {type: hinge, a: door, anchor_a: [-0.4, 0, 0], b: world, anchor_b: [0, 1, 0],"
        f" axis_a: [0, 0, 1], axis_b: [0, 0, 1]{joint_extra}}}\n"
        "entities:\n  - name: door\n    transform: {position: [0.4, 1.0, 0.0]}\n"
        f"    shape: {{kind: box, size: [0.8, 0.1, 0.3]}}\n    rigid_body: {{mass: 2.0, {body_extra}}}\n")


def test_hinge_turns_only_about_its_axis(tmp_path):
    _door(tmp_path, "", "angular_velocity: [1.0, 0.5, 0.0]")
    states = run(tmp_path, str(tmp_path / "s.yaml"), 3)
    w = np.array([s["entities"]["door"]["angular_velocity"] for s in states])
    p = np.array([s["entities"]["door"]["position"] for s in states])
    assert np.abs(w[:, :2]).max() < 1e-9 and np.abs(p[:, 2]).max() < 1e-9  # about z only, in its plane
    assert np.abs(w[:, 2]).max() > 3.0  # it swings under gravity
    assert max(s["metrics"]["constraint_error"] for s in states) < 1e-9
    (tmp_path / "bad.yaml").write_text(
        "joints:\n  - {type: hinge, a: door, axis_a: [0, 0, 0]}\nentities:\n  - name: door\n"
        "    transform: {position: [0, 1, 0]}\n    rigid_body: {mass: 1}\n")
    assert_one_line_error(engine("validate", str(tmp_path / "bad.yaml")), "bad.yaml:2:", "hinge axis of zero length")


@pytest.mark.parametrize("sleep", ["true", "false"])
def test_ten_box_stack_stands(tmp_path, sleep):
    """games/stack.yaml: ten 0.2 m boxes on the floor (friction 0.5) over 10 s: horizontal
    drift under 1 mm, tilt under 0.5 degrees, sink under 2 mm (PyBullet slides 1-3 cm);
    with sleeping off too, so the solver itself is what holds it."""
    states = run(tmp_path, "games/stack.yaml", 10, f"physics.sleep={sleep}")
    names = [f"box{k}" for k in range(10)]
    pos = np.array([[s["entities"][n]["position"] for n in names] for s in states])
    rot = np.array([[s["entities"][n]["rotation"] for n in names] for s in states])
    start = 0.1 + 0.2 * np.arange(10)
    drift = np.linalg.norm(pos[:, :, [0, 2]], axis=2).max()
    sink = (start[None, :] - pos[:, :, 1]).max()
    tilt = 2 * np.degrees(np.arccos(np.clip(np.abs(rot[:, :, 3]), 0, 1))).max()
    assert drift < 1e-3 and tilt < 0.5 and sink < 2e-3, (drift, tilt, sink)
    print(f"\n  stack (sleep {sleep}): drift {drift * 1e3:.4f} mm, tilt {tilt:.4f} deg, sink {sink * 1e3:.3f} mm")


def test_newtons_cradle_passes_the_hit_through(tmp_path):
    """games/cradle.yaml: the first ball hits the row; the last one swings out nearly as
    far as the first was pulled back, the three between hardly move."""
    states = run(tmp_path, "games/cradle.yaml", 1.1)
    x = np.array([[s["entities"][f"ball{i}"]["position"][0] for i in range(5)] for s in states])
    rest = np.array([-0.2, -0.1, 0.0, 0.1, 0.2])
    pulled = rest[0] - x[0, 0]
    out = x[:, 4] - rest[4]
    assert out.max() > 0.9 * pulled, (out.max(), pulled)
    peak = int(np.argmax(out))
    assert np.abs(x[peak, 1:4] - rest[1:4]).max() < 0.05 * pulled
    assert abs(x[peak, 0] - rest[0]) < 0.05 * pulled
    print(f"\n  cradle: the last ball swings out {out.max():.3f} m for a {pulled:.3f} m pull")


def test_hinge_limits_stop_the_swing(tmp_path):
    """A door on a world hinge with limits [-45, 10] degrees falls under gravity: it stops
    at -45 (within half a degree on impact, 0.05 degrees at rest), and the hinge holds."""
    _door(tmp_path, ", limits: [-45, 10]", "")
    states = run(tmp_path, str(tmp_path / "s.yaml"), 3)
    q = np.array([s["entities"]["door"]["rotation"] for s in states])
    angle = np.degrees(2 * np.arctan2(q[:, 2], q[:, 3]))
    assert angle.min() > -45.5 and abs(angle[-60:] + 45).max() < 0.05, (angle.min(), angle[-1])
    assert max(s["metrics"]["constraint_error"] for s in states) < 1e-9
    (tmp_path / "bad.yaml").write_text(
        "joints:\n  - {type: hinge, a: door, limits: [20, 40]}\nentities:\n  - name: door\n"
        "    transform: {position: [0, 1, 0]}\n    rigid_body: {mass: 1}\n")
    assert_one_line_error(engine("validate", str(tmp_path / "bad.yaml")), "bad.yaml:2:", "hinge limits must")


def _chain_run(links: int, angle: float, seconds: float) -> tuple[float, float, float]:
    """In process (a 200-link dump is large): the largest joint gap, the total energy's
    largest change relative to its start, and the fastest link spin over the run."""
    from helpers import ROOT

    from engine.builtins.physics import energies
    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "chain.yaml"), [f"chain.links={links}", f"chain.release_angle={angle}"])
    ps = app.resources.physics
    e0 = sum(energies(ps))
    gap = change = spin = 0.0
    for _ in range(round(seconds * 60)):
        app.step()
        m = app.plugins.call("dump_metrics", app=app)[0]
        gap = max(gap, m["constraint_error"])
        change = max(change, abs(m["kinetic_energy"] + m["potential_energy"] - e0) / abs(e0))
        spin = max(spin, float(np.abs(ps.bodies.w).max()))
        assert np.all(np.isfinite(ps.bodies.x))
    return gap, change, spin


def test_200_link_chain_holds():
    """200 links released at 30 degrees, 10 s: joint gap under 1e-4 m, energy change
    under 5% (PyBullet: 0.34 m and -69%)."""
    gap, change, _ = _chain_run(200, 30, 10)
    assert gap < 1e-4 and change < 0.05, (gap, change)
    print(f"\n  200 links: gap {gap:.1e} m, energy change {100 * change:.4f}% over 10 s")


@pytest.mark.parametrize("links", [50, 200])
def test_whip_at_every_size(links):
    """Released horizontally: finite, joint gap under 1e-3 m."""
    gap, _, spin = _chain_run(links, 90, 3)
    assert gap < 1e-3, gap
    print(f"\n  whip {links} links: gap {gap:.1e} m, fastest link {spin:.0f} rad/s")


def test_a_float_in_exponent_form_is_a_number(tmp_path):
    """--set physics.tolerance=1e-10: YAML 1.1 reads 1e-10 as a string; it is a number here."""
    states = run(tmp_path, "games/pendulum.yaml", 0.1, "physics.tolerance=1e-10")
    assert states[-1]["metrics"]["constraint_error"] < 1e-9


def test_playground_combines_the_plugins_bit_identically(tmp_path):
    """games/playground.yaml: the guy walks hw2's path beside hw4's bodies; two runs in two
    processes write byte-identical dumps."""
    out = []
    for k in range(2):
        path = tmp_path / f"d{k}.jsonl"
        proc = engine("run", "games/playground.yaml", "--no-render", "--seconds", "2", "--dump-state", str(path))
        assert proc.returncode == 0, proc.stderr
        out.append(path.read_bytes())
    assert out[0] == out[1]
    last = json.loads(out[0].splitlines()[-1])
    assert last["metrics"]["arc_length"] > 1.0 and last["metrics"]["constraint_error"] < 1e-9
    assert last["entities"]["crate1"]["position"][1] == pytest.approx(0.75, abs=2e-3)  # resting on crate0


def spring_scene(tmp_path, physics: str, spring: str, height: float) -> str:
    """A 2 kg bob at `height` on a 200 N/m spring to the world, no floor."""
    path = tmp_path / "s.yaml"
    path.write_text(f"physics: {{{physics}, floor: false}}\njoints:\n"
                    f"  - {{type: spring, a: bob, b: world, {spring}, stiffness: 200.0}}\n"
                    f"entities:\n  - name: bob\n    transform: {{position: [0, {height}, 0]}}\n"
                    "    shape: {kind: sphere, radius: 0.05}\n    rigid_body: {mass: 2.0}\n")
    return str(path)


def test_spring_rest_length_defaults_to_the_distance_at_load(tmp_path):
    """Without `length`, a spring rests at its length in the start pose (here 0.8 m between
    a body's off-centre anchor and a world point): with no gravity the body stays put."""
    states = run(tmp_path, spring_scene(tmp_path, "gravity: [0, 0, 0]", "anchor_a: [0.1, 0, 0], anchor_b: [0.1, 2, 0]",
                                        1.2), 1)
    assert np.abs(np.array(states[-1]["entities"]["bob"]["position"]) - [0, 1.2, 0]).max() < 1e-12
    assert states[-1]["metrics"]["potential_energy"] == pytest.approx(0.0, abs=1e-12)


def test_spring_oscillates_at_its_frequency(tmp_path):
    """A 2 kg bob on a 200 N/m spring from a world point: it hangs mg/k below the rest
    length and oscillates with period 2 pi sqrt(m/k); undamped, the energy (spring's
    included) holds."""
    states = run(tmp_path, spring_scene(tmp_path, "substeps: 4", "anchor_b: [0, 2, 0], length: 0.5", 1.5), 5)
    t = np.array([s["t"] for s in states])
    y = np.array([s["entities"]["bob"]["position"][1] for s in states])
    rest = 1.5 - 2.0 * G / 200.0
    assert (y.max() + y.min()) / 2 == pytest.approx(rest, abs=1e-4)
    up = np.flatnonzero((y[:-1] < rest) & (y[1:] >= rest))
    crossings = t[up] + (t[up + 1] - t[up]) * (rest - y[up]) / (y[up + 1] - y[up])
    assert np.diff(crossings).mean() == pytest.approx(2 * np.pi * np.sqrt(2.0 / 200.0), rel=1e-3)
    e = np.array([s["metrics"]["kinetic_energy"] + s["metrics"]["potential_energy"] for s in states])
    assert (e.max() - e.min()) / (0.5 * 200.0 * (2.0 * G / 200.0) ** 2) < 1e-2
    (tmp_path / "bad.yaml").write_text("joints:\n  - {type: spring, a: bob, stiffness: 0}\nentities:\n  - name: bob\n"
                                       "    transform: {position: [0, 1, 0]}\n    rigid_body: {mass: 1}\n")
    assert_one_line_error(engine("validate", str(tmp_path / "bad.yaml")), "bad.yaml:2:", "stiffness > 0")


def test_resting_bodies_sleep_and_wake_when_hit(tmp_path):
    """A box at rest falls asleep after a second (no velocity, simulated as fixed); asleep,
    it keeps its place exactly; a ball dropped on its edge wakes it and knocks it away."""
    from engine.run.app import App

    (tmp_path / "s.yaml").write_text(
        "entities:\n  - name: box\n    transform: {position: [0, 0.2, 0]}\n"
        "    shape: {kind: box, size: [0.4, 0.4, 0.4]}\n    rigid_body: {mass: 1.0}\n"
        "  - name: ball\n    transform: {position: [0.27, 10.0, 0.1]}\n    shape: {kind: sphere, radius: 0.1}\n"
        "    rigid_body: {mass: 3.0}\n")
    app = App.load(str(tmp_path / "s.yaml"))
    ps = app.resources.physics
    box = ps.bodies.names.index("box")
    for _ in range(70):
        app.step()
    assert ps.sleep.asleep[box] and ps.bodies.inv_mass[box] == 0.0
    rest = ps.bodies.x[box].copy()
    for _ in range(10):
        app.step()
    assert np.array_equal(ps.bodies.x[box], rest)
    moved = 0.0
    for _ in range(90):  # the ball lands at about 1.4 s
        app.step()
        moved = max(moved, float(np.linalg.norm(ps.bodies.x[box] - rest)))
    assert moved > 1e-2


def test_over_constrained_system_is_regularised_with_one_warning(tmp_path):
    """The same rod given twice (a redundant, singular J W J^T): one warning, the run goes
    on, the rod holds and the pendulum swings as one rod would."""
    (tmp_path / "s.yaml").write_text(
        "physics: {floor: false}\njoints:\n"
        "  - {type: distance, a: bob, b: world, anchor_b: [0, 2, 0], length: 1.0}\n"
        "  - {type: distance, a: bob, b: world, anchor_b: [0, 2, 0], length: 1.0}\n"
        "entities:\n  - name: bob\n    transform: {position: [0.5, 1.1339745962155614, 0]}\n"
        "    shape: {kind: sphere, radius: 0.05}\n    rigid_body: {mass: 1.0}\n")
    out = tmp_path / "d.jsonl"
    proc = engine("run", str(tmp_path / "s.yaml"), "--no-render", "--seconds", "4", "--dump-state", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.count("singular or over-constrained") == 1, proc.stderr
    states = [json.loads(line) for line in out.read_text().splitlines()]
    assert max(s["metrics"]["constraint_error"] for s in states) < 1e-6
    assert abs(period(states) - EXACT) / EXACT < 1e-3


def test_a_box_gone_non_finite_among_contacts_stops_cleanly(tmp_path):
    """A box thrown at 1e200 m/s onto another: the run stops with the body and frame,
    no traceback, no numpy warnings."""
    (tmp_path / "s.yaml").write_text(
        "entities:\n  - name: a\n    transform: {position: [0, 0.3, 0]}\n"
        "    shape: {kind: box, size: [0.4, 0.4, 0.4]}\n"
        "    rigid_body: {mass: 1, linear_velocity: [0, -1.0e+200, 0], angular_velocity: [1.0e+200, 0, 0]}\n"
        "  - name: b\n    transform: {position: [0, 1.0, 0]}\n    shape: {kind: box, size: [0.4, 0.4, 0.4]}\n"
        "    rigid_body: {mass: 1}\n")
    proc = engine("run", str(tmp_path / "s.yaml"), "--no-render", "--frames", "5")
    assert_one_line_error(proc, "body 'a' went non-finite at frame 1", code=1)
    assert "Warning" not in proc.stderr


def test_rope_bridge_carries_its_crates(tmp_path):
    """games/bridge.yaml: twelve planks on rope segments between two posts, two crates on
    it: over 10 s the ropes hold, the crates stay on the bridge, and the energy does not
    grow (contacts on jointed bodies alternate with the joints' projection)."""
    states = run(tmp_path, "games/bridge.yaml", 10)
    assert max(s["metrics"]["constraint_error"] for s in states) < 1e-6
    for crate in ("crate_a", "crate_b"):
        assert states[-1]["entities"][crate]["position"][1] > 0.8, crate  # still up on the planks
    e = np.array([s["metrics"]["kinetic_energy"] + s["metrics"]["potential_energy"] for s in states])
    assert e[120:].max() < e[120] + 0.05  # after the crates settle in: no energy from nowhere


def test_joints_that_do_not_hold_at_load_are_projected_onto(tmp_path, caplog):
    """A rod of 1 m whose bob starts 1.2 m from the pivot: one warning, the bob starts on
    the rod (its transform too), and the run is finite; joints that cannot all hold at
    once (two rods of different lengths to one point) are a one-line error."""
    from engine.components import Transform
    from engine.run.app import App

    (tmp_path / "s.yaml").write_text(
        "physics: {floor: false}\njoints:\n  - {type: distance, a: bob, b: world, anchor_b: [0, 2, 0], length: 1.0}\n"
        "entities:\n  - name: bob\n    transform: {position: [1.2, 2.0, 0]}\n    rigid_body: {mass: 1.0}\n")
    with caplog.at_level("WARNING"):
        app = App.load(str(tmp_path / "s.yaml"))
    assert "did not hold" in caplog.text
    assert np.linalg.norm(app.world.get(app.world.by_name("bob"), Transform).position - [0, 2, 0]) == pytest.approx(1.0)
    for _ in range(60):
        app.step()
    assert app.plugins.call("dump_metrics", app=app)[0]["constraint_error"] < 1e-9
    (tmp_path / "bad.yaml").write_text(
        "physics: {floor: false}\njoints:\n  - {type: distance, a: bob, b: world, anchor_b: [0, 2, 0], length: 1.0}\n"
        "  - {type: distance, a: bob, b: world, anchor_b: [0, 2, 0], length: 0.5}\n"
        "entities:\n  - name: bob\n    transform: {position: [1.0, 2.0, 0]}\n    rigid_body: {mass: 1.0}\n")
    assert_one_line_error(engine("run", str(tmp_path / "bad.yaml"), "--no-render", "--frames", "2"),
                          "joints cannot all hold")


def test_a_loose_tolerance_does_not_split_steps():
    """physics.tolerance above the 1e-9 m acceptance line: SHAKE stops at the tolerance
    and the step is not split (it once split every step, 25x slower)."""
    from helpers import ROOT

    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "chain.yaml"), ["physics.tolerance=1e-6"])
    for _ in range(60):
        app.step()
    assert app.resources.physics.joints.cache.get("level", 0) == 0
    assert app.plugins.call("dump_metrics", app=app)[0]["constraint_error"] < 1e-6
