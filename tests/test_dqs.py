"""Dual-quaternion skinning beside linear blend, and more than 4 influences, against
analytic results and references written out here (the GPU side: test_gpu_skinning.py)."""

from __future__ import annotations

import importlib.util
import json
import logging

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine, skin_once

from content import twist_arm as arm
from engine.animation import dqs
from engine.animation.influences import gpu_influences
from engine.animation.local_to_world import world_matrices
from engine.animation.palette import palette
from engine.animation.sampling import compile_clip, sample
from engine.animation.skinning import output, prepare
from engine.assets import load_model
from engine.math import quat

ARM = ROOT / "assets" / "twist_arm.glb"
EIGHT = ROOT / "tests" / "data" / "eight_influences.glb"
GUY = ROOT / "assets" / "lowpoly_guy.glb"


def posed_palette(model, clip: str, t: float) -> np.ndarray:
    sk = model.skeleton
    return palette(world_matrices(sk, *sample(compile_clip(model.clip(clip)), sk, t)), model.skins[0])


def both(pal, prim):
    return (skin_once(pal, prim.positions, prim.joints, prim.weights, "linear"),
            skin_once(pal, prim.positions, prim.joints, prim.weights, "dqs"))


def rot_y(angle: np.ndarray, p: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * p[:, 0] + s * p[:, 2], p[:, 1], -s * p[:, 0] + c * p[:, 2]], axis=1)


def test_committed_twist_arm_is_what_the_generator_writes():
    from engine.assets.gltf_write import to_glb

    assert to_glb(arm.build(), generator="content.twist_arm") == ARM.read_bytes()


def test_tube_twisted_180_degrees_candy_wrapper():
    model = load_model(ARM)
    pal = posed_palette(model, "twist", 2.0)
    assert np.allclose(pal[1, :3, :3], np.diag([-1.0, 1.0, -1.0]), atol=1e-12)  # the forearm at 180 degrees
    for prim in model.primitives:
        lin, dq = both(pal, prim)
        w1 = np.where(prim.joints == 1, prim.weights, 0).sum(axis=1).astype(np.float64)
        assert np.allclose(w1, arm.forearm_weight(prim.positions[:, 1]), atol=1e-6)
        rest_r = np.linalg.norm(prim.positions[:, [0, 2]], axis=1)
        mid = np.abs(prim.positions[:, 1] - arm.ELBOW) < 1e-6
        assert mid.sum() >= 20
        r_lin = np.linalg.norm(lin[:, [0, 2]], axis=1)
        r_dq = np.linalg.norm(dq[:, [0, 2]], axis=1)
        assert r_lin[mid].max() < 1e-6 * arm.RADIUS          # linear blend: the middle ring is a point
        assert np.abs(r_dq[mid] / arm.RADIUS - 1).max() < 0.02  # dual quaternions keep it
        # everywhere, analytically: linear blend scales the radius by |1 - 2 w|, dual
        # quaternions turn each ring by 2 atan2(w, 1 - w) at its rest radius and height
        assert np.allclose(r_lin, np.abs(1 - 2 * w1) * rest_r, atol=1e-6)
        assert np.allclose(dq, rot_y(2 * np.arctan2(w1, 1 - w1), prim.positions), atol=1e-6)
        nmesh = prepare(prim.normals, prim.joints, prim.weights)
        normals = dqs.skin_normals_dqs(dqs.dual_palette(pal), nmesh, output(nmesh))
        assert np.allclose(normals, rot_y(2 * np.arctan2(w1, 1 - w1), prim.normals), atol=1e-6)


def test_a_vertex_on_one_joint_is_the_same_under_both_methods():
    guy = load_model(GUY)
    checked = 0
    for clip, t in (("walk", 0.3), ("wave", 1.1), ("idle", 2.0)):
        pal = posed_palette(guy, clip, t)
        for scale in (1.0, 1.3):  # a uniform scale in every joint too
            p = pal @ np.diag([scale, scale, scale, 1.0])
            for prim in guy.primitives:
                lin, dq = both(p, prim)
                one = np.count_nonzero(prim.weights, axis=1) == 1
                assert np.abs(lin[one] - dq[one]).max() < 1e-6
                checked += int(one.sum())
    assert checked > 1000


def test_uniform_scale_is_applied_to_the_bind_position_first():
    model = load_model(ARM)
    pal = posed_palette(model, "twist", 1.3)
    prim = model.primitives[0]
    scaled = pal @ np.diag([1.7, 1.7, 1.7, 1.0])
    got = skin_once(scaled, prim.positions, prim.joints, prim.weights, "dqs")
    want = skin_once(pal, 1.7 * prim.positions, prim.joints, prim.weights, "dqs")
    assert np.abs(got - want).max() < 1e-6  # (the file's float32 weights sum to 1 within 1e-7)


def kavan_reference(pal, pos, joints, weights):
    """Algorithm 1 of Kavan et al. 2007, one vertex at a time, with dual quaternions
    written as (real, dual) pairs of [x, y, z, w] quaternions."""
    out = np.zeros_like(pos)
    for v in range(len(pos)):
        b0, be = np.zeros(4), np.zeros(4)
        q_first = None
        for j, w in zip(joints[v], weights[v], strict=True):
            r = quat.from_matrix(pal[j, :3, :3])
            d = 0.5 * quat.mul(np.append(pal[j, :3, 3], 0.0), r)
            if q_first is None:
                q_first = r
            if np.dot(r, q_first) < 0:
                r, d = -r, -d
            b0, be = b0 + w * r, be + w * d
        c0, ce = b0 / np.linalg.norm(b0), be / np.linalg.norm(b0)
        d0, a0, de, ae = c0[:3], c0[3], ce[:3], ce[3]
        x = pos[v]
        out[v] = x + 2 * np.cross(d0, np.cross(d0, x) + a0 * x) + 2 * (a0 * de - ae * d0 + np.cross(d0, de))
    return out


def test_dqs_matches_kavans_algorithm_vertex_by_vertex():
    rng = np.random.default_rng(17)
    J, V, K = 9, 300, 6
    pal = np.tile(np.eye(4), (J, 1, 1))
    pal[:, :3, :3] = quat.to_matrix(quat.normalize(rng.normal(size=(J, 4))))
    pal[:, :3, 3] = rng.normal(size=(J, 3))
    pos = rng.normal(size=(V, 3))
    joints = rng.integers(0, J, size=(V, K))
    w = rng.uniform(size=(V, K))
    w /= w.sum(1, keepdims=True)
    want = kavan_reference(pal, pos, joints, w)
    assert np.abs(skin_once(pal, pos, joints, w, "dqs") - want).max() < 1e-9
    mesh32 = prepare(pos, joints, w, np.float32)
    assert np.abs(dqs.skin("dqs", pal, mesh32, output(mesh32)) - want).max() < 1e-5


def test_antipodal_quaternions_blend_as_one_rotation():
    # joint 1 is joint 0's motion with both parts negated (q and -q: the same motion)
    q = quat.from_axis_angle([0.3, 1.0, -0.2], 1.1)
    d = 0.5 * quat.mul([0.4, -0.2, 1.5, 0.0], q)
    dp = dqs.DualPalette(np.array([q, -q]), np.array([d, -d]), np.ones(2))
    pos = np.array([[0.3, 0.5, -0.7], [1.0, 0.0, 0.0]])
    mesh = prepare(pos, np.array([[0, 1], [1, 0]]), np.array([[0.5, 0.5], [0.3, 0.7]]))
    want = quat.rotate(q, pos) + [0.4, -0.2, 1.5]
    assert np.abs(dqs.skin_dqs(dp, mesh, output(mesh)) - want).max() < 1e-12


class _Records(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


def test_non_uniform_scale_falls_back_to_linear_blend_with_one_warning():
    model = load_model(ARM)
    pal = posed_palette(model, "twist", 1.0)
    pal[1] = pal[1] @ np.diag([1.0, 1.5, 1.0, 1.0])
    assert dqs.dual_palette(pal) is None
    prim = model.primitives[0]
    records = _Records()
    dqs.log.addHandler(records)
    try:
        for _ in range(3):
            got = skin_once(pal, prim.positions, prim.joints, prim.weights, "dqs", "arm test")
            assert np.array_equal(got, skin_once(pal, prim.positions, prim.joints, prim.weights))
    finally:
        dqs.log.removeHandler(records)
    assert len(records.messages) == 1 and "falls back to linear blend" in records.messages[0]
    mirrored = posed_palette(model, "twist", 1.0) @ np.diag([1.0, 1.0, -1.0, 1.0])
    assert dqs.dual_palette(mirrored) is None


def test_cesium_man_dqs_stays_near_linear_blend(conformance):
    model = load_model(conformance / "gltf" / "CesiumMan.glb")
    worst = 0.0
    for t in (0.3, 0.9, 1.5, 1.9):
        pal = posed_palette(model, "0", t)
        assert dqs.dual_palette(pal) is not None  # rigid joints: no fallback
        for prim in model.primitives:
            lin, dq = both(pal, prim)
            size = np.ptp(lin, axis=0).max()
            worst = max(worst, float(np.linalg.norm(dq - lin, axis=1).max() / size))
    assert 1e-4 < worst < 0.03  # different, and within a few per cent of the model's size


def load_eight_generator():
    spec = importlib.util.spec_from_file_location("make_eight", ROOT / "tests" / "data" / "make_eight_influences.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_committed_eight_influence_file_is_what_its_generator_writes():
    from engine.assets.gltf_write import to_glb

    gen = load_eight_generator()
    assert to_glb(gen.build(), generator="tests/data/make_eight_influences.py") == EIGHT.read_bytes()
    doc_len = int.from_bytes(EIGHT.read_bytes()[12:16], "little")
    doc = json.loads(EIGHT.read_bytes()[20:20 + doc_len])
    attrs = doc["meshes"][0]["primitives"][0]["attributes"]
    assert {"JOINTS_2", "WEIGHTS_2"} <= set(attrs) and "JOINTS_3" not in attrs


def test_eight_and_more_influences_against_written_out_references():
    model = load_model(EIGHT)
    prim = model.primitives[0]
    assert prim.joints.shape == (6, 12)
    # normalised over every set: vertex 0 wrote weights 1..8 for joints 0..7 (sum 36)
    used = prim.weights[0] > 0
    w0 = dict(zip(prim.joints[0][used].tolist(), prim.weights[0][used].tolist(), strict=True))
    assert w0[7] == pytest.approx(8 / 36, abs=1e-7) and w0[0] == pytest.approx(1 / 36, abs=1e-7)
    assert np.allclose(prim.weights.sum(1), 1, atol=1e-6)
    # joint j lifted by j metres: each vertex rises by its weighted mean joint index
    pal = np.tile(np.eye(4), (12, 1, 1))
    pal[:, 1, 3] = np.arange(12)
    rise = [168 / 36, 286 / 78, 6.4, 4.0, 5.0, 7.75]
    for method in ("linear", "dqs"):
        got = skin_once(pal, prim.positions, prim.joints, prim.weights, method)
        assert np.allclose(got - prim.positions, np.outer(rise, [0, 1, 0]), atol=1e-5)
    # the clip's pose: the sum over every influence as written, one vertex at a time
    pal = posed_palette(model, "wiggle", 0.7)
    gen = load_eight_generator()
    for v, infl in enumerate(gen.INFLUENCES):
        total = sum(w for _, w in infl)
        m = sum(w / total * pal[j] for j, w in infl)
        want = (m @ np.append(gen.POSITIONS[v], 1.0))[:3]
        assert np.allclose(skin_once(pal, prim.positions, prim.joints, prim.weights)[v], want, atol=1e-6)
    # the GPU's two sets: the 8 heaviest, renormalised (vertex 1 keeps joints 0..7, 12..5 / 68)
    gpu = gpu_influences(prim.joints, prim.weights)
    j8 = np.concatenate([gpu["joints"], gpu["joints1"]], axis=1)
    w8 = np.concatenate([gpu["weights"], gpu["weights1"]], axis=1)
    assert j8[1].tolist() == list(range(8))
    assert np.allclose(w8[1], np.arange(12, 4, -1) / 68, atol=1e-6)
    def per_joint(j, w):
        out = np.zeros(12)
        np.add.at(out, j, w)
        return out

    for v in (0, 2, 3, 4, 5):  # 8 or fewer: the GPU's table is the CPU's
        assert np.allclose(per_joint(j8[v], w8[v]), per_joint(prim.joints[v], prim.weights[v]), atol=1e-7)
    assert not np.allclose(per_joint(j8[1], w8[1]), per_joint(prim.joints[1], prim.weights[1]), atol=1e-3)

def test_inspect_reports_the_largest_influence_count():
    proc = engine("inspect", str(EIGHT))
    assert proc.returncode == 0, proc.stderr
    assert "influences per vertex max 12 (the GPU draws the 8 heaviest)" in proc.stdout


def test_pose_and_view_take_skinning(tmp_path):
    radii = {}
    for method in ("linear", "dqs"):
        out = tmp_path / f"{method}.json"
        proc = engine("pose", str(ARM), "--clip", "twist", "--times", "2", "--skinning", method, "--json", str(out))
        assert proc.returncode == 0, proc.stderr
        pos = np.concatenate([m["positions"] for m in json.loads(out.read_text())["frames"][0]["meshes"]])
        mid = np.abs(pos[:, 1] - arm.ELBOW) < 1e-6
        radii[method] = np.linalg.norm(pos[mid][:, [0, 2]], axis=1)
    assert radii["linear"].max() < 1e-6 and np.abs(radii["dqs"] / arm.RADIUS - 1).max() < 0.02
    dump = tmp_path / "d.jsonl"
    proc = engine("view", str(ARM), "--skinning", "dqs", "--no-render", "--frames", "2", "--dump-state", str(dump))
    assert proc.returncode == 0, proc.stderr
    assert json.loads(dump.read_text().splitlines()[-1])["entities"]["model"]["skinning"] == "dqs"
    assert_one_line_error(engine("pose", str(ARM), "--skinning", "quaternion"), "--skinning", "invalid choice")


def test_bad_skinning_input(tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text(f"entities:\n  - name: a\n    character: {{model: {ARM}, skinning: spline}}\n")
    assert_one_line_error(engine("validate", str(scene)), "s.yaml:3:", "skinning")
    from test_model_files import glb_parts, make_glb

    doc, blob = glb_parts(EIGHT.read_bytes())
    del doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_1"]
    bad = tmp_path / "m.glb"
    bad.write_bytes(make_glb(doc, blob))
    assert_one_line_error(engine("inspect", str(bad)), "m.glb: ", "WEIGHTS_1 is missing")


def test_twist_scene_renders_linear_pinched_and_dqs_round(tmp_path):
    """games/twist.yaml rendered headless at 180 degrees: around the elbow's rows of the
    picture the left (linear) arm's red stripes vanish into the pinch, the right's do not."""
    from PIL import Image

    shot = tmp_path / "twist.png"
    proc = engine("run", "games/twist.yaml", "--headless", "--frames", "120", "--screenshot", str(shot),
                  "--size", "320x240")
    assert proc.returncode == 0, proc.stderr
    rgb = np.asarray(Image.open(shot).convert("RGB")).astype(float) / 255
    red = (rgb[..., 0] > 0.5) & (rgb[..., 0] - rgb[..., 2] > 0.3)
    rows = red[105:136]
    left, right = rows[:, :160].sum(axis=1), rows[:, 160:].sum(axis=1)
    assert left.min() <= 1 and right.min() >= 4
    top = red[50:90]  # the forearms above the blend: both arms as wide
    assert abs(int(top[:, :160].sum()) - int(top[:, 160:].sum())) < 0.35 * top[:, 160:].sum()


def test_rendered_dqs_with_non_uniform_joint_scale_warns_once(tmp_path):
    """A clip that stretches the forearm along the arm: `engine view --skinning dqs`
    draws it with linear blend and says so in one warning, not one per frame."""
    from engine.assets.gltf_write import to_glb
    from engine.assets.model import Channel

    model = arm.build()
    model.clips[0].channels.append(Channel(1, "scale", "LINEAR", np.array([0.0, 4.0]),
                                           np.array([[1.0, 1.2, 1.0], [1.0, 1.5, 1.0]])))
    path = tmp_path / "stretch.glb"
    path.write_bytes(to_glb(model))
    shot = tmp_path / "s.png"
    proc = engine("view", str(path), "--skinning", "dqs", "--headless", "--frames", "5", "--screenshot", str(shot),
                  "--size", "160x120")
    assert proc.returncode == 0, proc.stderr
    warnings = [line for line in proc.stderr.splitlines() if "falls back to linear blend" in line]
    assert len(warnings) == 1 and "stretch.glb: skin 0" in warnings[0], proc.stderr
    assert shot.exists()


def test_convert_keeps_every_influence_set(tmp_path):
    out = tmp_path / "copy.glb"
    proc = engine("convert", str(EIGHT), str(out))
    assert proc.returncode == 0, proc.stderr
    a, b = load_model(EIGHT).primitives[0], load_model(out).primitives[0]
    assert np.array_equal(a.joints, b.joints) and np.allclose(a.weights, b.weights, atol=1e-7)  # (renormalised)
