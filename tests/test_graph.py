"""The animation graph (engine/animation/graph*.py, engine/builtins/graph.py) on
games/locomotion.yaml: blend-space weights, phase sync, layers, morphs following a
parameter, continuity (no pops), transitions with cross-fades, and bad graphs as one-line
errors. The run is dumped once (12 s, no rendering) and read by the tests."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine

from engine.animation.graph import GraphRuntime, space_weights
from engine.animation.graph_build import build_graph
from engine.animation.local_to_world import world_matrices
from engine.animation.sampling import compile_clip, sample
from engine.assets import load_model
from engine.builtins.graph import AnimGraph
from engine.math import quat

SCENE = "games/locomotion.yaml"
MOVE = ("Idle", "Walking", "Running")


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("loc") / "dump.jsonl"
    proc = engine("run", SCENE, "--no-render", "--seconds", "12", "--dump-state", str(out), timeout=300)
    assert proc.returncode == 0, proc.stderr
    return [json.loads(line) for line in out.read_text().splitlines()]


def _graph(r):
    return r["entities"]["robot"]["graph"]


def _joint(r, name):
    return np.array(r["entities"]["robot"]["joints"][name]).reshape(4, 4).T


def test_locomotion_weights_sum_to_one_and_follow_speed(rows):
    assert len(rows) == 720
    for r in rows:
        g = _graph(r)
        assert sum(g["weights"][c] for c in MOVE) == pytest.approx(1.0, abs=1e-9)
        assert g["state"] == "move"
    by_t = {round(r["t"], 4): _graph(r) for r in rows}
    assert by_t[0.5]["weights"]["Idle"] == 1.0
    assert by_t[6.5]["weights"]["Running"] == pytest.approx(1.0)
    assert by_t[6.5]["parameters"]["speed"] == pytest.approx(8.5)


def test_mid_speeds_blend_walk_and_run(rows):
    mid = [_graph(r)["weights"] for r in rows if 4.4 < _graph(r)["parameters"]["speed"] < 5.4]
    assert len(mid) > 30
    assert all(w["Walking"] > 0.1 and w["Running"] > 0.1 for w in mid)


def test_wave_layer_raises_the_right_hand_above_the_shoulder(rows):
    rise = {round(r["t"], 3): _joint(r, "Palm2R")[1, 3] - _joint(r, "ShoulderR")[1, 3] for r in rows}
    during = [v for t, v in rise.items() if 3.0 <= t <= 5.0]
    outside = [v for t, v in rise.items() if t < 2.8 or 5.5 < t]
    assert max(during) > 0.5
    assert max(outside) < 0.0
    assert all(_graph(r)["layers"]["wave"] == 1.0 for r in rows if 3.0 <= r["t"] <= 5.0)


def test_planted_feet_do_not_slide(rows, capsys):
    """Over the ramp (idle, walk, run and back), a foot on the floor (its lowest joint within
    5 cm of it) moves under 10% of the body's speed in the world; the body goes at the
    blend's ground speed on average and stays on its circle."""
    t = np.array([r["t"] for r in rows])
    pos = np.array([r["entities"]["robot"]["position"] for r in rows])
    body = np.r_[0.0, np.linalg.norm(np.diff(pos[:, [0, 2]], axis=0), axis=1)] * 60.0
    ratios = []
    for side in "LR":
        names = [f"Foot{side}", f"Foot{side}_1", f"Foot{side}_end"]
        feet = np.array([[_joint(r, k)[:3, 3] for k in names] for r in rows])     # (F, 3, 3)
        low = feet[:, :, 1].argmin(axis=1)
        frames = np.arange(1, len(rows))
        moved = np.linalg.norm((feet[frames, low[1:]] - feet[frames - 1, low[1:]])[:, [0, 2]], axis=1) * 60.0
        down = feet[np.arange(len(rows)), low, 1] < 0.05
        sel = down[1:] & down[:-1] & (body[1:] > 0.3)
        assert sel.sum() > 100
        ratios.append(moved[sel].sum() / body[1:][sel].sum())
    with capsys.disabled():
        print(f"\n  locomotion planted-foot slide: {100 * ratios[0]:.1f}% (left), {100 * ratios[1]:.1f}% (right) "
              f"of the body's speed")
    assert max(ratios) < 0.10
    ground = np.array([_graph(r)["ground_speed"] for r in rows])
    for a in np.arange(1.5, 10.5, 1.0):   # one-second windows over the ramp
        w = (t > a) & (t <= a + 1)
        assert body[w].mean() == pytest.approx(ground[w].mean(), rel=0.1), a
    radius = np.hypot(pos[:, 0], pos[:, 2])
    assert np.abs(radius - 4.0).max() < 0.2


def test_weights_change_smoothly_and_no_joint_pops(rows):
    """No weight jumps (every fade and curve takes at least 10 frames), and no joint moves
    further in a frame than 1.5 times the fastest joint of the Running clip alone."""
    names = [*MOVE, "Jump"]
    w = np.array([[_graph(r)["weights"][c] for c in names] + list(_graph(r)["layers"].values()) for r in rows])
    assert np.abs(np.diff(w, axis=0)).max() < 0.1
    keys = list(rows[0]["entities"]["robot"]["joints"])

    def model_space(r):
        e = r["entities"]["robot"]
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = quat.to_matrix(np.array(e["rotation"])), e["position"]
        inv = np.linalg.inv(m)
        return np.array([(inv @ _joint(r, k))[:3, 3] for k in keys])

    pos = np.array([model_space(r) for r in rows])
    step = np.linalg.norm(np.diff(pos, axis=0), axis=2).max()
    model = load_model(ROOT / "assets" / "RobotExpressive.glb")
    sk = model.skeleton
    run = model.clip("Running")
    world = world_matrices(sk, *sample(compile_clip(run), sk, np.arange(0, run.duration, 1 / 60)))
    fastest = np.linalg.norm(np.diff(world[:, :, :3, 3], axis=1), axis=2).max()
    assert step < 1.5 * fastest, (step, fastest)


def test_blend_space_clips_step_together():
    """At any speed the blend space's clips are at the same gait phase: each clip's time,
    turned into distance phase (its warp), minus its touchdown phase, is the graph's phase."""
    model = load_model(ROOT / "assets" / "RobotExpressive.glb")
    g = AnimGraph(parameters={"speed": 5.95}, states={"move": {"blend": "speed",
                                                               "clips": {"Idle": 0, "Walking": 3.4, "Running": 8.5}}})
    rt = GraphRuntime(build_graph(g, model), model)
    for _ in range(37):
        rt.step(1 / 60)
    w, t = rt.weights_times()
    st = rt.spec.states["move"]
    assert w.tolist() == pytest.approx([0.0, 0.5, 0.5])
    gaits = rt.gait["move"]
    phases = [(gt.share_inverse(tc / model.clips[c].duration) - gt.down) % 1.0
              for c, tc, gt in zip(st.clips[1:], t[1:], gaits[1:], strict=True)]
    assert phases[0] == pytest.approx(phases[1], abs=1e-6)
    assert phases[0] == pytest.approx(rt.active[0].clock % 1.0, abs=1e-6)
    assert gaits[1].down != gaits[2].down   # touchdowns differ: aligning them matters


def test_gaits_measured_from_the_feet():
    """Walking and Running: strides from the planted feet (stride / cycle = the speed a
    body must move for them to stay still), warps that straighten the planted feet."""
    from engine.animation.graph_phase import measure_gait

    model = load_model(ROOT / "assets" / "RobotExpressive.glb")
    sk = model.skeleton
    for name, lo, hi in (("Walking", 3.0, 3.8), ("Running", 7.5, 9.5), ("Idle", 0.0, 0.0)):
        c = model.clip(name)
        g = measure_gait(model, model.clips.index(c))
        speed = g.stride * g.cycles / c.duration
        assert lo <= speed <= hi, (name, speed)
    walk = model.clip("Walking")
    g = measure_gait(model, model.clips.index(walk))
    # played by distance phase at a steady rate, the planted left foot goes back at the stride speed
    phase = np.linspace(0.0, 1.0, 241)[:-1]
    times = np.array([g.share(p) for p in phase]) * walk.duration
    foot = world_matrices(sk, *sample(compile_clip(walk), sk, times))[sk.index("FootL_end"), :, :3, 3]
    down = foot[:, 1] < foot[:, 1].min() + 0.02
    v = -np.gradient(foot[:, 2], phase * walk.duration)
    speed = g.stride / walk.duration
    inner = down & np.roll(down, 2) & np.roll(down, -2)
    assert inner.sum() > 40
    assert np.abs(v[inner] - speed).mean() < 0.1 * speed
    plain = world_matrices(sk, *sample(compile_clip(walk), sk, phase * walk.duration))[sk.index("FootL_end"), :, 2, 3]
    raw = -np.gradient(plain, phase * walk.duration)
    assert np.abs(raw[inner] - speed).mean() > 0.2 * speed   # played by time, the same foot would slide


def test_two_parameter_blend_space_weights():
    from engine.animation.graph_spec import StateSpec

    st = StateSpec("s", [0, 1, 2], np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), ["x", "y"])
    assert space_weights(st, {"x": 1.0, "y": 0.0}).tolist() == [0.0, 1.0, 0.0]
    w = space_weights(st, {"x": 0.6, "y": 0.6})
    assert w.sum() == pytest.approx(1.0) and w[1] == pytest.approx(w[2]) and w[1] > w[0]


def test_transition_cross_fades_on_a_key(tmp_path):
    out = tmp_path / "dump.jsonl"
    replay = tmp_path / "down.yaml"
    replay.write_text(f"scene: {SCENE}\ndt: {1 / 60!r}\nwindow: [1280, 720]\n"
                      "events:\n  - {frame: 30, type: key_press, key: DOWN}\n")
    proc = engine("run", SCENE, "--no-render", "--seconds", "1.5", "--set", "entities.robot.graph.curves={}",
                  "--replay", str(replay), "--dump-state", str(out))
    assert proc.returncode == 0, proc.stderr
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    states = [_graph(r)["state"] for r in rows]
    assert states[29] == "move" and states[31] == "jump"
    jump = [_graph(r)["weights"]["Jump"] for r in rows[30:60]]
    assert 0.0 < jump[3] < 0.5 < jump[10] and jump[13] == pytest.approx(1.0)   # 0.2 s smoothstep
    assert all(sum(_graph(r)["weights"].values()) == pytest.approx(1.0) for r in rows)


def test_morph_follows_speed():
    from engine.animation.morph_pool import morph_state
    from engine.builtins.animation import pools
    from engine.run.app import App

    app = App.load(str(ROOT / SCENE))
    for _ in range(int(6.5 * 60)):
        app.step()
    pool = pools(app)[0]
    w = morph_state(pool).weights[0]
    face = next(p for p in pool.asset.primitives if p.morph_names)
    assert w[face.node][face.morph_names.index("Surprised")] == pytest.approx(1.0)
    assert pool.characters[0].morphs == {"Surprised": pytest.approx(1.0)}


@pytest.mark.parametrize("setting,needles", [
    ("entities.robot.graph.states.move.clips.Flying=2", ["no clip 'Flying'"]),
    ("entities.robot.graph.transitions=[{from: move, to: jump, when: 'height > 1'}]", ["parameters"]),
    ("entities.robot.graph.layers.wave.mask=[Tail]", ["no joint 'Tail'"]),
    ("entities.robot.graph.morphs={Happy: 1}", ["no morph target 'Happy'"]),
    ("entities.robot.circle_walk.speed=pace", ["'stride' or a graph parameter", "'pace'"]),
    ("entities.robot.circle_walk.angle=1", ["unknown key 'angle'", "radius, center, speed"]),   # it did nothing
])
def test_bad_graph_is_one_line(setting, needles):
    assert_one_line_error(engine("run", SCENE, "--no-render", "--frames", "1", "--set", setting), *needles)
