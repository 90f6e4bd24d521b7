"""Retargeting BVH motion onto the Low Poly Guy, checked against the committed synthetic
capture's own construction (its knee and elbow angles and stance phases are known in
closed form, content/mocap_walk.py) through the written .glb and `engine pose`, and
on the CMU files when present (the fidelity figures the README quotes)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine

from content import mocap_walk
from engine.animation import joint_maps
from engine.animation.retarget import rest_world, retarget
from engine.animation.retarget_measure import measure
from engine.assets import load_model
from engine.assets.model import Channel, Clip
from engine.commands.pose import pose_report
from engine.math import quat

WALK = ROOT / "assets" / "mocap" / "synthetic_walk.bvh"
GUY = ROOT / "assets" / "lowpoly_guy.glb"
CMU = ROOT.parent / "shared" / "conformance" / "bvh"


@pytest.fixture(scope="module")
def guy():
    return load_model(GUY)


@pytest.fixture(scope="module")
def walk():
    return load_model(WALK)


def joints_over(model, clip: str, times) -> dict[str, np.ndarray]:
    """World joint positions (F, 3) by name, from the pose JSON of `model`."""
    frames = pose_report(model, clip, list(times))["frames"]
    return {k: np.array([np.array(f["joints"][k]).reshape(4, 4).T[:3, 3] for f in frames]) for k in frames[0]["joints"]}


def angle(a, b, c) -> np.ndarray:
    u, v = b - a, c - b
    return np.arccos(np.clip(np.sum(u * v, -1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1), -1, 1))


def test_committed_capture_is_what_the_generator_writes():
    assert WALK.read_text() == mocap_walk.write_bvh()


@pytest.fixture(scope="module")
def retargeted(tmp_path_factory):
    out = tmp_path_factory.mktemp("rt") / "guy.glb"
    proc = engine("retarget", str(WALK), "--to", str(GUY), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    return load_model(out), proc.stdout


def test_knees_and_elbows_bend_as_the_capture_says(retargeted):
    model, _ = retargeted
    t, _, hips = mocap_walk.motion()
    p = joints_over(model, "synthetic_walk", t)
    for sign, offset, (hip, knee, ankle), (sh, el, wr) in (
            (1.0, 0.0, ("Bone14", "Bone15", "Bone16"), ("Bone11", "Bone12", "Bone13")),
            (-1.0, 0.5, ("Bone18", "Bone19", "Bone20"), ("Bone07", "Bone08", "Bone09"))):
        z, y = mocap_walk.ankle_path(t / mocap_walk.CYCLE + offset)
        hip_pos = hips + [sign * mocap_walk.HIP_WIDTH, -mocap_walk.HIP_DROP, 0.0]
        ankle_pos = np.stack([hip_pos[:, 0], y, z - offset * mocap_walk.STRIDE], -1)
        want_knee = mocap_walk.leg(hip_pos, ankle_pos)[1]
        np.testing.assert_allclose(angle(p[hip], p[knee], p[ankle]), want_knee, atol=2e-4)
        want_elbow = 0.35 + 0.2 * np.sin(2 * np.pi * (t / mocap_walk.CYCLE + offset + 0.3))
        np.testing.assert_allclose(angle(p[sh], p[el], p[wr]), want_elbow, atol=2e-4)
    assert np.ptp(want_knee) > 0.5 and np.ptp(want_elbow) > 0.3  # they do bend


def test_travel_scaled_by_leg_length_and_planted_toes_on_the_floor(retargeted, guy):
    model, out = retargeted
    t, _, hips = mocap_walk.motion()
    p = joints_over(model, "synthetic_walk", t)
    rest = joints_over(guy, None, [0.0])
    guy_leg = (np.linalg.norm(rest["Bone15"][0] - rest["Bone14"][0])
               + np.linalg.norm(rest["Bone16"][0] - rest["Bone15"][0]))
    ratio = guy_leg / (mocap_walk.THIGH + mocap_walk.SHIN)   # both in metres here
    travel = p["Dummy01"][-1] - p["Dummy01"][0]
    # to the 4 decimals of the file and the float32 of the .glb
    np.testing.assert_allclose(travel[[0, 2]], ratio * (hips[-1] - hips[0])[[0, 2]], atol=2e-5)
    assert travel[2] > 1.5  # forwards, the capture's way
    for toe, offset in (("Bone17", 0.0), ("Bone21", 0.5)):
        stance = (t / mocap_walk.CYCLE + offset) % 1.0 < mocap_walk.STANCE
        height = p[toe][:, 1] - rest[toe][0, 1]
        assert stance.sum() > 50
        assert np.all(np.abs(height[stance]) < 1e-3), height[stance]
        assert height.min() > -1e-4
    assert "knees: flexion correlation 1.0000" in out and "from synthetic_walk.bvh" in out


def test_unmapped_joints_keep_their_rest(tmp_path, walk, guy):
    jmap = joint_maps.BUILTIN["cmu-motionbuilder"]
    small = replace(jmap, joints={s: t for s, t in jmap.joints.items() if t not in ("Bone05", "Bone13")})
    r = retarget(walk, walk.clips[0], guy, small, "w")
    nodes = {guy.skeleton.names[c.node] for c in r.clip.channels if c.path == "rotation"}
    assert "Bone05" not in nodes and "Bone13" not in nodes and "Bone12" in nodes
    head = guy.skeleton.index("Bone05")
    full = retarget(walk, walk.clips[0], guy, jmap, "w")
    assert not np.allclose(full.target.rotations[head], full.target.rotations[head][0])  # moved when mapped
    rel = quat.mul(quat.conj(r.target.rotations[guy.skeleton.index("Bone04")]), r.target.rotations[head])
    np.testing.assert_allclose(np.abs(np.sum(rel * guy.skeleton.rest_r[head], -1)), 1.0, atol=1e-12)


def _one_frame(model, rotations: dict[str, np.ndarray], root_t) -> Clip:
    sk = model.skeleton
    times = np.array([0.0])
    chans = [Channel(sk.index("Hips"), "translation", "LINEAR", times, np.array([root_t]))]
    for name, q in rotations.items():
        chans.append(Channel(sk.index(name), "rotation", "LINEAR", times, np.array([q])))
    return Clip("one", chans)


def test_a_t_pose_source_puts_the_guys_arms_out(walk, guy):
    """The capture's rest is a T-pose, the guy's an A-pose: the source at rest gives the
    guy horizontal arms (each bone points where the source's does)."""
    clip = _one_frame(walk, {"Hips": quat.IDENTITY}, [0.0, mocap_walk.REST_HEIGHT / mocap_walk.UNIT, 0.0])
    r = retarget(walk, clip, guy, joint_maps.BUILTIN["cmu-motionbuilder"], "t")
    pos = r.target.positions[:, 0]
    sk = guy.skeleton
    for a, b, x in (("Bone07", "Bone08", -1.0), ("Bone11", "Bone12", 1.0), ("Bone08", "Bone09", -1.0)):
        d = pos[sk.index(b)] - pos[sk.index(a)]
        np.testing.assert_allclose(d / np.linalg.norm(d), [x, 0.0, 0.0], atol=1e-9)
    rest, _ = rest_world(sk)
    d = rest[sk.index("Bone08")] - rest[sk.index("Bone07")]
    assert abs(d[1]) / np.linalg.norm(d) > 0.9  # ... while his own rest arms hang down


def test_facing_and_travel_follow_the_source(walk, guy):
    """A capture turned 90 degrees (walking along +X) gives a guy walking along +X, facing +X."""
    yaw = quat.from_axis_angle([0.0, 1.0, 0.0], np.pi / 2)
    chans = []
    for c in walk.clips[0].channels:
        if c.node == 0 and c.path == "translation":
            c = replace(c, values=quat.rotate(yaw, c.values))
        elif c.node == 0 and c.path == "rotation":
            c = replace(c, values=quat.mul(yaw, c.values))
        chans.append(c)
    r = retarget(walk, Clip("turned", chans), guy, joint_maps.BUILTIN["cmu-motionbuilder"], "turned")
    root = r.target.positions[0]
    travel = root[-1] - root[0]
    assert travel[0] > 1.5 and abs(travel[2]) < 1e-6
    facing = quat.rotate(r.target.rotations[0], np.array([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(facing.mean(axis=0), [1.0, 0.0, 0.0], atol=0.02)


def test_feet_lock_holds_sliding_feet(walk, guy):
    """The capture with its hips swaying along the walk (2 cm at 2 Hz) drags the guy's
    planted feet; --feet lock holds them (through the foot lock's two-bone IK)."""
    chans = []
    for c in walk.clips[0].channels:
        if c.node == 0 and c.path == "translation":
            wobble = 0.02 / mocap_walk.UNIT * np.sin(2 * np.pi * 2.0 * c.times)
            c = replace(c, values=c.values + np.stack([0 * wobble, 0 * wobble, wobble], -1))
        chans.append(c)
    clip = Clip("wobble", chans)
    t = walk.clips[0].channels[0].times
    stance = (t / mocap_walk.CYCLE) % 1.0
    middle = (stance > 0.1) & (stance < mocap_walk.STANCE - 0.1)   # inside the stance, past the blends
    slides = {}
    for feet in ("free", "lock"):
        r = retarget(walk, clip, guy, joint_maps.BUILTIN["cmu-motionbuilder"], "w", feet)
        ankle = r.target.positions[guy.skeleton.index("Bone16")]
        first_stance = middle & (t < mocap_walk.CYCLE)
        slides[feet] = np.ptp(ankle[first_stance][:, 2])
        assert r.contacts[0][first_stance].all()
        m = measure(r, guy.skeleton, rest_world(guy.skeleton)[0])
        assert m["toes_planted"]["min_m"] > -1e-6
    assert slides["free"] > 0.015 and slides["lock"] < 1e-3, slides


def test_builtin_maps_are_chosen_from_the_names(walk, guy):
    assert joint_maps.choose(walk.skeleton.names, "w").name == "cmu-motionbuilder"
    with pytest.raises(Exception, match="no built-in joint map fits"):
        joint_maps.choose(guy.skeleton.names, "g")
    if (CMU / "131_02.bvh").exists():
        assert joint_maps.choose(load_model(CMU / "131_02.bvh").skeleton.names, "c").name == "cmu-3dsmax"


def test_map_file_and_cli_options(tmp_path):
    jm = tmp_path / "map.yaml"
    jm.write_text("\n".join(f"{s}: {t}" for s, t in joint_maps.BUILTIN["cmu-motionbuilder"].joints.items()) + "\n")
    target = tmp_path / "guy.glb"
    target.write_bytes(GUY.read_bytes())
    proc = engine("retarget", str(WALK), "--to", str(target), "--map", str(jm), "--name", "stroll", "--feet", "lock")
    assert proc.returncode == 0, proc.stderr
    m = load_model(target)  # written in place by default
    assert [c.name for c in m.clips] == ["idle", "walk", "wave", "stroll"]
    assert m.clips[-1].extras["joint_map"] == "map.yaml" and m.clips[-1].extras["feet"] == "lock"
    again = engine("retarget", str(WALK), "--to", str(target), "--out", str(tmp_path / "b.glb"))
    assert again.returncode == 0 and "synthetic_walk" in [c.name for c in load_model(tmp_path / "b.glb").clips]


@pytest.mark.parametrize("text, needles", [
    ("Hips: Dummy01\nLeftUpLeg: NoSuchBone\n", ["joint map map.yaml: the target has no joint 'NoSuchBone'"]),
    ("joints: {Hips: Dummy01}\nlegs: [[Bone14, Bone15]]\n",
     ["map.yaml:2:", "legs: expected a list of [hip, knee, ankle]"]),
    ("joints: {Hips: Dummy01}\nbones: 1\n", ["map.yaml:2:", "unknown key 'bones'"]),
    ("Hips: [1, 2]\n", ["map.yaml:1:", "expected a target joint name"]),
    ("Hips: Dummy01\n  bad: [\n", ["map.yaml:", "YAML syntax error"]),
])
def test_bad_maps_are_one_line_errors(tmp_path, text, needles):
    jm = tmp_path / "map.yaml"
    jm.write_text(text)
    proc = engine("retarget", str(WALK), "--to", str(GUY), "--map", str(jm), "--out", str(tmp_path / "o.glb"))
    assert_one_line_error(proc, *needles)
    assert not (tmp_path / "o.glb").exists()


def test_retarget_cli_errors(tmp_path):
    assert_one_line_error(engine("retarget", str(WALK), "--to", str(GUY), "--out", str(tmp_path / "o.gltf")),
                          "give an --out ending in .glb")
    assert_one_line_error(engine("retarget", str(GUY), "--to", str(GUY), "--out", str(tmp_path / "o.glb")),
                          "no built-in joint map fits")
    assert_one_line_error(engine("retarget", str(tmp_path / "none.bvh"), "--to", str(GUY)), "none.bvh: model not found")


def test_scene_clips_from_bvh(tmp_path):
    dump = tmp_path / "d.jsonl"
    proc = engine("run", "games/mocap.yaml", "--no-render", "--frames", "60", "--dump-state", str(dump))
    assert proc.returncode == 0, proc.stderr
    import json

    last = json.loads(dump.read_text().splitlines()[-1])
    guy, capture = last["entities"]["guy"], last["entities"]["capture"]
    toe = np.array(guy["joints"]["Bone17"])[12:15]
    assert 0.0 < toe[2] < 2.5 and toe[1] > 0.0          # he walked on, above the floor
    hips = np.array(capture["joints"]["Hips"])[12:15]
    assert abs(np.array(guy["joints"]["Dummy01"])[14] - hips[2] - 1.2) < 0.1  # a step apart, in step


@pytest.mark.parametrize("spec, needles", [
    ("{w: {form: x.bvh}}", ["s.yaml:", "clips: w: expected {from: FILE", "got key 'form'"]),
    ("{w: {from: nope.bvh}}", ["s.yaml:", "character: motion file 'nope.bvh' not found (looked in "]),
    (f"{{w: {{from: {WALK}, feet: glue}}}}", ["s.yaml:", "feet must be 'free' or 'lock'"]),
])
def test_bad_scene_clips(tmp_path, spec, needles):
    scene = tmp_path / "s.yaml"
    scene.write_text(f"entities:\n  - name: g\n    character:\n      model: {GUY}\n      clips: {spec}\n")
    assert_one_line_error(engine("validate", str(scene)), *needles)


@pytest.mark.parametrize("name", ["01_01.bvh", "131_02.bvh"])
def test_cmu_fidelity(name, guy):
    path = CMU / name
    if not path.exists():
        pytest.skip(f"conformance file {name} not present")
    src = load_model(path)
    rest = rest_world(guy.skeleton)[0]
    r = retarget(src, src.clips[0], guy, joint_maps.choose(src.skeleton.names, name), Path(name).stem)
    m = measure(r, guy.skeleton, rest)
    assert m["knees"]["correlation"] > 0.99 and abs(m["knees"]["mean_difference_deg"]) < 1.0
    assert m["elbows"]["correlation"] > 0.9999 and abs(m["elbows"]["mean_difference_deg"]) < 0.01
    assert m["travel"]["difference_m"] < 1e-6 and m["travel"]["target_m"] > 1.0
    toes = m["toes_planted"]
    assert toes["frames"] > 1000 and toes["min_m"] > -1e-6 and toes["mean_m"] < 0.04
    locked = measure(retarget(src, src.clips[0], guy, joint_maps.choose(src.skeleton.names, name), "l", "lock"),
                     guy.skeleton, rest)
    assert locked["planted_ankle_speed_mps"] < 0.8 * m["planted_ankle_speed_mps"]
    assert locked["toes_planted"]["min_m"] > -1e-6
