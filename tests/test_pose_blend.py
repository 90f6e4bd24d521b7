"""Blending (engine/animation/pool_blend.py, `engine pose --weight/--with/--additive/--layer`)
against three.js r187's AnimationMixer on RobotExpressive (js/pose_oracle.mjs, run live:
skipped with the reason where node is missing), and against hand-worked blends of the
guy's clips (always on)."""

from __future__ import annotations

import json
import shlex

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine
from js_oracles import js_dir, run_node

from engine.animation.mixer import animated, subtree_mask
from engine.animation.pool_blend import BlendSlot, blend_batch
from engine.animation.sampling import compile_clip, sample
from engine.assets import load_model
from engine.math import quat

ROBOT = ROOT / "assets" / "RobotExpressive.glb"
GUY = ROOT / "assets" / "lowpoly_guy.glb"

CASES = {
    "two clips": "--clip Walking --weight 0.4 --with Running=0.6",
    "weight sum below 1": "--clip Walking --weight 0.3 --with Running=0.4",
    "three clips in order, sum above 1": "--clip Idle --weight 0.5 --with Walking=0.3,Running=0.4",
    "additive": "--clip Idle --additive Yes=0.8",
    "additive over a blend": "--clip Walking --weight 0.5 --with Running=0.5 --additive No=0.6,Yes=0.5",
    "masked layer": "--clip Walking --layer Wave@ShoulderR",
    "layer with a blend below it": "--clip Walking --weight 0.6 --with Running=0.6 --layer Wave@Neck",
    "morph weights": "--clip Walking --morph Sad=0.7,Angry=0.2",
    "looping clips of different lengths": "--clip Walking --with Wave=0.5 --loop --times 1.3,2.9",
}


def _spec(flags: list[str]) -> dict:
    """The oracle's spec for the same flags."""
    spec: dict = {"model": str(ROBOT), "times": [0.0, 0.3, 0.7], "loop": False}
    it = iter(flags)
    for f in it:
        if f == "--loop":
            spec["loop"] = True
            continue
        v = next(it)
        if f == "--clip":
            spec["clip"] = v
        elif f == "--times":
            spec["times"] = [float(x) for x in v.split(",")]
        elif f == "--weight":
            spec["weight"] = float(v)
        elif f == "--layer":
            spec.setdefault("layers", []).append(v.split("@"))
        else:
            spec[f[2:]] = {k: float(w) for k, w in (x.split("=") for x in v.split(","))}
    return spec


@pytest.mark.parametrize("case", list(CASES))
def test_pose_flags_match_threejs(tmp_path, case):
    js = js_dir("three")
    flags = shlex.split(CASES[case])
    spec = _spec(flags)
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    want = json.loads(run_node((js / "pose_oracle.mjs").read_text(), str(tmp_path / "spec.json")))
    out = tmp_path / "pose.json"
    times = [] if "--times" in flags else ["--times", ",".join(map(str, spec["times"]))]
    proc = engine("pose", str(ROBOT), *flags, *times, "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    got = json.loads(out.read_text())
    allpos = np.concatenate([np.array(m["positions"]) for f in want["frames"] for m in f["meshes"]])
    tol = 1e-5 * float(np.ptp(allpos, axis=0).max())
    moved = 0.0
    for fw, fg in zip(want["frames"], got["frames"], strict=True):
        for key, m in fw["joints"].items():
            a, b = np.array(m).reshape(4, 4).T, np.array(fg["joints"][key]).reshape(4, 4).T
            assert np.abs(a[:3, 3] - b[:3, 3]).max() <= tol, (fw["t"], key)
            scale = np.linalg.norm(a[:3, :3], axis=0).max()   # the robot's joints carry a scale of 100
            assert np.abs(a[:3, :3] - b[:3, :3]).max() <= 1e-5 * scale, (fw["t"], key)
        by_node: dict[int, list] = {}
        for m in fg["meshes"]:
            by_node.setdefault(m["node"], []).append(m)
        assert sorted(by_node) == sorted({m["node"] for m in fw["meshes"]})
        for mw in fw["meshes"]:
            mg = by_node[mw["node"]].pop(0)
            assert np.abs(np.array(mw["positions"]) - mg["positions"]).max() <= tol, (fw["t"], mw["node"])
            if any(mw["morph_weights"]):
                assert mg["morph_weights"] == pytest.approx(mw["morph_weights"])
        moved = max(moved, _moved_from_main(fg, flags, tmp_path, fw["t"]))
    assert moved > 100 * tol   # the flags changed the pose: the comparison could fail


def _moved_from_main(frame: dict, flags: list[str], tmp_path, t: float) -> float:
    """How far the flags moved any vertex from the main clip played alone."""
    main = flags[flags.index("--clip") + 1]
    loop = ["--loop"] if "--loop" in flags else []
    out = tmp_path / f"plain{t}.json"
    assert engine("pose", str(ROBOT), "--clip", main, "--times", str(t), *loop, "--json", str(out)).returncode == 0
    plain = json.loads(out.read_text())["frames"][0]["meshes"]
    return max(float(np.abs(np.array(a["positions"]) - b["positions"]).max())
               for a, b in zip(plain, frame["meshes"], strict=True))


# --- always on: the job against hand-worked blends of the guy's clips -----------------

@pytest.fixture(scope="module")
def guy():
    m = load_model(GUY)
    return m, {c.name: compile_clip(c) for c in m.clips}


def _inp(guy, name, t, w, mode="normal", roots=()):
    return name, BlendSlot(0, np.array([w]), mode, list(roots), np.array([t]))


def _mix(guy, *inputs):
    """The engine's blending job (pool_blend.blend_batch) on a batch of one."""
    m, clips = guy
    order = [clips[name] for name, _ in inputs]
    slots = [BlendSlot(i, s.weights, s.mode, s.roots, s.times) for i, (_, s) in enumerate(inputs)]
    return tuple(a[:, 0] for a in blend_batch(m.skeleton, order, slots, 1))


def test_one_clip_at_weight_one_is_the_clip(guy):
    T, R, S = _mix(guy, _inp(guy, "walk", 0.37, 1.0))
    want = sample(guy[1]["walk"], guy[0].skeleton, 0.37)
    assert np.allclose(T, want[0]) and np.allclose(R, want[1]) and np.allclose(S, want[2])


def test_two_clips_lerp_and_slerp_by_weight_share(guy):
    sk = guy[0].skeleton
    walk, idle = sample(guy[1]["walk"], sk, 0.3), sample(guy[1]["idle"], sk, 0.3)
    T, R, _ = _mix(guy, _inp(guy, "walk", 0.3, 0.5), _inp(guy, "idle", 0.3, 1.5))
    both = animated(guy[1]["walk"], len(sk)) & animated(guy[1]["idle"], len(sk))
    j = np.flatnonzero(both[1])
    assert len(j) >= 5
    assert np.allclose(R[j], quat.slerp(walk[1][j], idle[1][j], 0.75))   # 1.5 / (0.5 + 1.5)
    only_walk = np.flatnonzero(animated(guy[1]["walk"], len(sk))[1] & ~both[1])
    assert len(only_walk)   # walk alone there, weight 0.5: filled from the rest pose by half
    assert np.allclose(R[only_walk], quat.slerp(walk[1][only_walk], sk.rest_r[only_walk], 0.5))
    k = np.flatnonzero(both[0])
    assert np.allclose(T[k], walk[0][k] + (idle[0][k] - walk[0][k]) * 0.75)


def test_weight_below_one_fills_from_rest(guy):
    sk = guy[0].skeleton
    walk = sample(guy[1]["walk"], sk, 0.6)
    _, R, _ = _mix(guy, _inp(guy, "walk", 0.6, 0.25))
    j = np.flatnonzero(animated(guy[1]["walk"], len(sk))[1])
    assert np.allclose(R[j], quat.slerp(walk[1][j], sk.rest_r[j], 0.75))
    free = np.flatnonzero(~animated(guy[1]["walk"], len(sk))[1])
    assert np.allclose(R[free], sk.rest_r[free])


def test_additive_is_the_difference_from_the_first_frame(guy):
    sk = guy[0].skeleton
    wave0, wave = sample(guy[1]["wave"], sk, 0.0), sample(guy[1]["wave"], sk, 1.1)
    _, R, _ = _mix(guy, _inp(guy, "idle", 0.5, 1.0), _inp(guy, "wave", 1.1, 1.0, "additive"))
    idle = sample(guy[1]["idle"], sk, 0.5)
    j = np.flatnonzero(animated(guy[1]["wave"], len(sk))[1])
    want = quat.mul(idle[1][j], quat.mul(quat.conj(wave0[1][j]), wave[1][j]))
    assert np.allclose(np.abs(np.sum(R[j] * want, axis=-1)), 1.0)
    _, R0, _ = _mix(guy, _inp(guy, "idle", 0.5, 1.0), _inp(guy, "wave", 0.0, 1.0, "additive"))
    assert np.allclose(R0, idle[1])   # at its first frame an additive clip adds nothing


def test_override_layer_drives_only_its_subtree(guy):
    m, clips = guy
    sk = m.skeleton
    arm = subtree_mask(sk, [sk.index("Bone06")])
    assert arm.sum() == 4
    walk, wave = sample(clips["walk"], sk, 0.4), sample(clips["wave"], sk, 0.9)
    for w in (0.0, 0.5, 1.0):
        _, R, _ = _mix(guy, _inp(guy, "walk", 0.4, 1.0), _inp(guy, "wave", 0.9, w, "override", [sk.index("Bone06")]))
        assert np.allclose(R[~arm], walk[1][~arm])
        assert np.allclose(R[arm], quat.slerp(walk[1][arm], wave[1][arm], w))


@pytest.mark.parametrize("flags,needles", [
    (["--with", "walk"], ["--with", "NAME=WEIGHT"]),
    (["--with", "nope=1"], ["--with", "no clip 'nope'"]),
    (["--additive", "walk=x"], ["--additive"]),
    (["--layer", "wave"], ["--layer", "CLIP@JOINT"]),
    (["--layer", "wave@nojoint"], ["--layer", "no joint 'nojoint'"]),
])
def test_bad_blend_flags_are_one_line(flags, needles):
    assert_one_line_error(engine("pose", str(GUY), "--clip", "walk", *flags), *needles)


def test_blend_flags_need_a_main_clip():
    assert_one_line_error(engine("pose", str(GUY), "--with", "walk=1"), "--clip")
