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
    assert by_t[6.5]["parameters"]["speed"] == pytest.approx(6.2)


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
    as a share of its length, minus its touchdown share, is the graph's phase."""
    model = load_model(ROOT / "assets" / "RobotExpressive.glb")
    g = AnimGraph(parameters={"speed": 4.9}, states={"move": {"blend": "speed",
                                                              "clips": {"Idle": 0, "Walking": 3.6, "Running": 6.2}}})
    rt = GraphRuntime(build_graph(g, model), model)
    for _ in range(37):
        rt.step(1 / 60)
    w, t = rt.weights_times()
    st = rt.spec.states["move"]
    assert w.tolist() == pytest.approx([0.0, 0.5, 0.5])
    phases = [(tc / model.clips[c].duration - down) % 1.0 for c, tc, (down, _) in zip(st.clips, t, rt.gait["move"],
                                                                                       strict=True)]
    assert phases[1] == pytest.approx(phases[2]) and phases[0] == pytest.approx(phases[1])
    assert rt.gait["move"][1][0] != rt.gait["move"][2][0]   # touchdowns differ: aligning them matters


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
    ("entities.robot.circle_walk.speed=pace", ["no graph parameter 'pace'"]),
])
def test_bad_graph_is_one_line(setting, needles):
    assert_one_line_error(engine("run", SCENE, "--no-render", "--frames", "1", "--set", setting), *needles)
