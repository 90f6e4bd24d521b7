"""Morph targets (glTF `weights`): loading, sampled weights channels (LINEAR, STEP,
CUBICSPLINE), `--morph` overrides, morph before skinning, against hand-worked values on
tests/data/morph_sample.gltf and three.js r187 on RobotExpressive (shared references)."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest
from helpers import ROOT, engine

from engine.animation.morph import compile_morphs, morph_weights, morphed
from engine.animation.skinning import output, prepare, skin
from engine.assets import load_model

SAMPLE = ROOT / "tests" / "data" / "morph_sample.gltf"
TRI = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)


def _pose(tmp_path, *args):
    out = tmp_path / "pose.json"
    proc = engine("pose", *args, "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    return json.loads(out.read_text())


def _mesh(doc, node, frame=0):
    return next(m for m in doc["frames"][frame]["meshes"] if m["node"] == node)


def test_sample_file_is_its_generator_output():
    spec = importlib.util.spec_from_file_location("make_morph", ROOT / "tests" / "data" / "make_morph_sample.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert gen.text() == SAMPLE.read_text()


def test_targets_load_with_names_and_defaults():
    m = load_model(SAMPLE)
    p = m.primitives[0]
    assert p.morph_names == ["Wide", "Tall"]
    assert p.morph_weights.tolist() == [0.25, 0.0]
    assert p.morph_positions.shape == (2, 3, 3)
    assert p.morph_normals[1].tolist() == [[0, 0, 0]] * 3   # Tall gives no NORMAL
    assert [(c.interpolation, c.values.shape) for c in m.clip("cubic").morphs] == [("CUBICSPLINE", (2, 3, 2))]


@pytest.mark.parametrize("clip,t,expected", [
    ("step", 0.5, [0, 0]), ("step", 1.0, [1, 1]),
    ("cubic", 0.5, [0.75, 0.5]),         # Hermite: h10 * 2 + h01 for Wide, h01 for Tall
    ("cubic", 0.25, [2 * 0.140625 + 0.15625, 0.15625]),
])
def test_rigid_mesh_weights_channels(tmp_path, clip, t, expected):
    doc = _pose(tmp_path, str(SAMPLE), "--clip", clip, "--times", str(t))
    rigid = _mesh(doc, 3)
    assert rigid["morph_weights"] == pytest.approx(expected)
    want = TRI + expected[0] * np.array([1, 0, 0]) + expected[1] * np.array([0, 0, 1]) + [2, 0, 0]
    assert np.abs(np.array(rigid["positions"]) - want).max() < 1e-6
    assert _mesh(doc, 2)["morph_weights"] == [0.25, 0.0]   # unanimated: the mesh's defaults


def test_skinned_mesh_morphs_before_skinning(tmp_path):
    doc = _pose(tmp_path, str(SAMPLE), "--clip", "linear", "--times", "0.5")
    skinned = _mesh(doc, 2)
    assert skinned["morph_weights"] == pytest.approx([0.5, 0.25])
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])   # Bone at 45 degrees about z
    want = (TRI + [0.5, 0, 0.25]) @ rot.T
    assert np.abs(np.array(skinned["positions"]) - want).max() < 1e-6


def test_morph_flag_overrides_by_name(tmp_path):
    doc = _pose(tmp_path, str(SAMPLE), "--clip", "linear", "--times", "0.5", "--morph", "Tall=1")
    assert _mesh(doc, 2)["morph_weights"] == pytest.approx([0.5, 1.0])
    assert _mesh(doc, 3)["morph_weights"] == pytest.approx([0.25, 1.0])


@pytest.mark.parametrize("flag", ["Nope=1", "Tall", "Tall=x"])
def test_bad_morph_flag_is_one_line(flag):
    proc = engine("pose", str(SAMPLE), "--clip", "linear", "--morph", flag)
    assert proc.returncode == 2
    assert "--morph" in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_skinning_job_adds_morph_offsets_first():
    m = load_model(SAMPLE)
    p = m.primitives[0]
    w = morph_weights(m, compile_morphs(m.clip("linear")), 1.0, {"Wide": 0.5})
    pos, nrm = morphed(p, w)
    assert pos[0].tolist() == [0.5, 0.0, 0.5]
    assert np.allclose(nrm, np.array([0, 0.5, 1]) / np.sqrt(1.25))   # NORMAL delta, renormalised
    pal = np.tile(np.eye(4), (1, 1, 1))
    pal[0, :3, 3] = [0, 0, 3]
    mesh = prepare(p.positions, p.joints, p.weights)
    out = output(mesh)
    got = skin(pal, mesh, out, pos - p.positions)
    assert got is out
    assert np.allclose(got, pos + [0, 0, 3])


@pytest.mark.parametrize("method", ["linear", "dqs"])
def test_both_skinning_methods_take_morph_offsets_on_the_mesh_prepared_once(method):
    """Linear blend and dual quaternions both add the offsets inside the job: skinning the
    unmorphed mesh (prepared once) with offsets gives what preparing the morphed positions
    gives, under a turn about z and a shift; offsets of another shape are a ValueError."""
    from engine.animation import dqs
    from engine.animation.morph import position_offsets

    m = load_model(SAMPLE)
    p = m.primitives[0]
    w = morph_weights(m, compile_morphs(m.clip("linear")), 1.0, {"Wide": 0.5, "Tall": 0.75})
    delta = position_offsets(p, w)
    assert np.abs(delta).max() > 0.1
    c, s = np.cos(0.6), np.sin(0.6)
    pal = np.eye(4)[None].copy()
    pal[0, :3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    pal[0, :3, 3] = [1, 2, 3]
    once = prepare(p.positions, p.joints, p.weights)
    got = dqs.skin(method, pal, once, output(once), "sample", delta)
    again = prepare(p.positions + delta, p.joints, p.weights)
    want = dqs.skin(method, pal, again, output(again), "sample")
    assert np.abs(got - want).max() < 1e-12
    assert np.abs(got - ((p.positions + delta) @ pal[0, :3, :3].T + [1, 2, 3])).max() < 1e-6
    with pytest.raises(ValueError, match="morph offsets"):
        dqs.skin(method, pal, once, output(once), "sample", delta[:2])


def test_pose_prepares_each_skinned_mesh_once_morphed_or_not(monkeypatch):
    """`engine pose` over 5 times with morph weights changing: the skinned mesh is prepared
    once (its offsets go into the job), not once a frame, and its positions are still the
    morphed, skinned ones."""
    from engine.commands import pose

    calls = []
    real = pose.prepare
    monkeypatch.setattr(pose, "prepare", lambda *a, **k: calls.append(1) or real(*a, **k))
    m = load_model(SAMPLE)
    doc = pose.pose_report(m, "linear", [0.0, 0.25, 0.5, 0.75, 1.0])
    assert len(calls) == sum(p.skin is not None for p in m.primitives) == 1
    skinned = [next(x for x in f["meshes"] if x["node"] == 2) for f in doc["frames"]]
    assert skinned[2]["morph_weights"] == pytest.approx([0.5, 0.25])
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    want = (TRI + [0.5, 0, 0.25]) @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]).T
    assert np.abs(np.array(skinned[2]["positions"]) - want).max() < 1e-6


def _robot_check(conformance, tmp_path, reference: str, *flags: str) -> None:
    expected = json.loads((conformance / "expected" / reference).read_text())
    got = _pose(tmp_path, str(conformance / "gltf" / "RobotExpressive.glb"), "--clip", expected["clip"],
                "--times", ",".join(repr(t) for t in expected["times"]), *flags)
    allpos = np.concatenate([np.array(m["positions"]) for f in expected["frames"] for m in f["meshes"]])
    tol = 1e-5 * float(np.ptp(allpos, axis=0).max())
    for fe, fg in zip(expected["frames"], got["frames"], strict=True):
        for key, m in fe["joints"].items():
            assert np.abs(np.array(m) - fg["joints"][key]).max() <= tol, (fe["t"], key)
        by_node = {m["node"]: m for m in fg["meshes"]}
        assert set(by_node) == {m["node"] for m in fe["meshes"]}
        for me in fe["meshes"]:
            mg = by_node[me["node"]]
            assert np.abs(np.array(me["positions"]) - mg["positions"]).max() <= tol, (fe["t"], me["node"])
            if me["morph_weights"]:
                assert mg["morph_weights"] == pytest.approx(me["morph_weights"])


def test_robot_walking_matches_threejs(conformance, tmp_path):
    _robot_check(conformance, tmp_path, "RobotExpressive.Walking.json")


def test_robot_morphs_match_threejs(conformance, tmp_path):
    _robot_check(conformance, tmp_path, "RobotExpressive.Idle.morph.json", "--morph", "Angry=0.5,Surprised=1")


def test_robot_morph_reference_needs_the_morphs(conformance, tmp_path):
    with pytest.raises(AssertionError):   # the check can fail: the face differs unmorphed
        _robot_check(conformance, tmp_path, "RobotExpressive.Idle.morph.json")


def test_pool_morph_weights_match_each_character_alone():
    """A pool of 7 members of the sample (each its own clip: LINEAR, STEP, CUBICSPLINE
    channels; its own time; one looping past the end; one cross-fading; two with `morphs`
    overrides; one at rest) gets each member's weights in one array, sampled per clip for
    all its members, equal to the single-character job (morph.morph_weights) at that
    member's time; the fading one is the fade's blend of the two."""
    from pathlib import Path

    from engine.animation import morph_pool
    from engine.animation.character import Character
    from engine.animation.morph import compile_morphs, morph_weights
    from engine.animation.playback import fade_weight, local_time, switch
    from engine.animation.pool import Pool
    from engine.assets import character_models as ch_mod

    specs = [("linear", 0.25, {}), ("step", 0.6, {}), ("cubic", 0.4, {}), ("linear", 1.7, {"Tall": 0.3}),
             ("cubic", 0.9, {"Wide": -0.5, "Tall": 2.0}), ("step", 0.1, {}), ("", 0.0, {"Wide": 0.7})]
    members = []
    for i, (clip, t, morphs) in enumerate(specs):
        ch = Character(model=str(SAMPLE), clip=clip, morphs=dict(morphs))
        ch_mod.attach(ch, Path(SAMPLE))
        ch.playback.time = t
        members.append((i, ch))
    pool = Pool(str(SAMPLE), members)
    chars = pool.characters
    switch(chars[5].playback, chars[5].clip_index("linear"), fade=0.5, restart=False)
    pool.animate(0.2)
    morph_pool.update(pool)
    got = morph_pool.morph_state(pool).weights
    model = chars[0].asset
    tracks = [compile_morphs(c) for c in model.clips]
    for b, ch in enumerate(chars):
        pb = ch.playback
        if pb.rest:
            want = morph_weights(model, [], 0.0, ch.morphs)
        else:
            want = morph_weights(model, tracks[pb.clip], local_time(pb.time, model.clips[pb.clip].duration, pb.loop),
                                 ch.morphs)
        if pb.fade_from is not None:
            old = morph_weights(model, tracks[pb.fade_from],
                                local_time(pb.fade_from_time, model.clips[pb.fade_from].duration, pb.loop))
            f = fade_weight(pb)
            assert 0.0 < f < 1.0
            want = {k: old[k] + (v - old[k]) * f for k, v in want.items()}
        for node, w in want.items():
            assert np.allclose(got[b][node], w, atol=1e-12), (b, node, got[b][node], w)
    assert not np.allclose(got[0][2], got[3][2])   # the members differ
