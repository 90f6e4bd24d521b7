"""The BVH reader against the format's rules written out here independently: a small
parser of our own, and every joint's local 4x4 built channel by channel (translate by the
OFFSET and each position channel, then rotate about each rotation channel's axis in the
file's order), multiplied down the tree. On committed files with unusual channel orders
(positions on non-root joints, positions only, CRLF and tabs, runs of spaces), on the CMU
files when present, and every kind of broken file as one `error: FILE:LINE: ...` line."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine
from scipy.spatial.transform import Rotation, Slerp

from engine.assets import load_model
from engine.commands.pose import pose_report

DATA = ROOT / "tests" / "data" / "bvh"
CMU = ROOT.parent / "shared" / "conformance" / "bvh"


def parse(path: Path):
    """Independent reading: [(name, parent, offset, channels)], frame time, (F, C) motion."""
    text = path.read_text()
    head, motion = re.split(r"^\s*MOTION\s*$", text, maxsplit=1, flags=re.MULTILINE)
    tokens = re.findall(r"[{}]|[^\s{}]+", head)
    joints, stack, i = [], [], 0
    while i < len(tokens):
        t = tokens[i]
        if t in ("ROOT", "JOINT", "End"):
            name = tokens[i + 1] if t != "End" else joints[stack[-1]][0] + "_end"
            joints.append([name, stack[-1] if stack else -1, None, []])
            i += 2
        elif t == "{":
            stack.append(len(joints) - 1)
            i += 1
        elif t == "}":
            stack.pop()
            i += 1
        elif t == "OFFSET":
            joints[-1 if not stack else stack[-1]][2] = np.array([float(x) for x in tokens[i + 1:i + 4]])
            i += 4
        elif t == "CHANNELS":
            n = int(tokens[i + 1])
            joints[stack[-1]][3] = tokens[i + 2:i + 2 + n]
            i += 2 + n
        else:
            i += 1
    lines = [ln for ln in motion.strip().splitlines() if ln.strip()]
    frames = int(lines[0].split(":")[1])
    dt = float(lines[1].split(":")[1])
    data = np.array([[float(x) for x in ln.split()] for ln in lines[2:2 + frames]])
    return joints, dt, data


def translate(v) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = v
    return m


def rotate(axis: str, degrees: float) -> np.ndarray:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    m = np.eye(4)
    i, j = {"X": (1, 2), "Y": (2, 0), "Z": (0, 1)}[axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def local_parts(joints, row) -> list[tuple[np.ndarray, np.ndarray]]:
    """Every joint's (translation 4x4, rotation 4x4) at one frame, channel by channel."""
    out, col = [], 0
    for _name, _parent, offset, channels in joints:
        t, r = translate(offset), np.eye(4)
        for ch in channels:
            v = row[col]
            col += 1
            if ch.endswith("position"):
                t = t @ translate(np.eye(3)["XYZ".index(ch[0])] * v)
            else:
                r = r @ rotate(ch[0], v)
        out.append((t, r))
    return out


def world(joints, parts) -> dict[str, np.ndarray]:
    mats: list[np.ndarray] = []
    for (_name, parent, _, _), (t, r) in zip(joints, parts, strict=True):
        local = t @ r
        mats.append(local if parent < 0 else mats[parent] @ local)
    return {j[0]: m for j, m in zip(joints, mats, strict=True)}


def engine_world(model, times) -> list[dict[str, np.ndarray]]:
    rep = pose_report(model, "0", list(times))
    return [{k: np.array(v).reshape(4, 4).T for k, v in f["joints"].items()} for f in rep["frames"]]


@pytest.mark.parametrize("name", ["orders.bvh", "spaces.bvh"])
def test_reader_matches_the_rules_at_every_frame(name):
    joints, dt, data = parse(DATA / name)
    model = load_model(DATA / name)
    assert model.skeleton.names == [j[0] for j in joints]
    assert model.primitives == [] and model.clips[0].name == Path(name).stem
    assert model.clips[0].duration == pytest.approx(dt * (len(data) - 1))
    got = engine_world(model, np.arange(len(data)) * dt)
    for k, row in enumerate(data):
        want = world(joints, local_parts(joints, row))
        for jn, m in want.items():
            np.testing.assert_allclose(got[k][jn], m, atol=1e-9, err_msg=f"{name} frame {k} {jn}")


def test_channel_order_matters_in_the_committed_file():
    """The rules differ from a fixed Z Y X order on these files (so the test can fail)."""
    joints, _, data = parse(DATA / "orders.bvh")
    parts = local_parts(joints, data[1])
    swapped = [[*j[:3], sorted(j[3])] for j in joints]
    assert not np.allclose(world(joints, parts)["Arm_end"], world(swapped, local_parts(swapped, data[1]))["Arm_end"])


def test_between_frames_rotations_slerp_and_positions_lerp():
    joints, dt, data = parse(DATA / "orders.bvh")
    model = load_model(DATA / "orders.bvh")
    u = 0.3
    got = engine_world(model, [(1 + u) * dt])[0]
    a, b = local_parts(joints, data[1]), local_parts(joints, data[2])
    parts = []
    for (ta, ra), (tb, rb) in zip(a, b, strict=True):
        rots = Rotation.from_matrix(np.stack([ra[:3, :3], rb[:3, :3]]))
        r = np.eye(4)
        r[:3, :3] = Slerp([0.0, 1.0], rots)([u]).as_matrix()[0]
        parts.append((translate((1 - u) * ta[:3, 3] + u * tb[:3, 3]), r))
    for jn, m in world(joints, parts).items():
        np.testing.assert_allclose(got[jn], m, atol=1e-9, err_msg=jn)


def test_scale_multiplies_lengths_not_angles():
    from engine.assets.bvh import load_bvh

    joints, dt, data = parse(DATA / "orders.bvh")
    a = engine_world(load_bvh(DATA / "orders.bvh"), [dt])[0]
    b = engine_world(load_bvh(DATA / "orders.bvh", scale=0.5), [dt])[0]
    for jn in a:
        np.testing.assert_allclose(b[jn][:3, :3], a[jn][:3, :3], atol=1e-12)
        np.testing.assert_allclose(b[jn][:3, 3], 0.5 * a[jn][:3, 3], atol=1e-12)


@pytest.mark.parametrize("name, frames, joints, end_sites", [("01_01.bvh", 2752, 31, 7), ("131_02.bvh", 1247, 31, 7)])
def test_cmu_files(name, frames, joints, end_sites):
    path = CMU / name
    if not path.exists():
        pytest.skip(f"conformance file {name} not present")
    pj, dt, data = parse(path)
    model = load_model(path)
    assert len(model.skeleton) == joints + end_sites == len(pj)
    assert sum(n.endswith("_end") for n in model.skeleton.names) == end_sites
    assert model.clips[0].extras["frames"] == frames == len(data)
    picks = [0, 1, frames // 3, frames - 1]
    got = engine_world(model, np.array(picks) * dt)
    for k, f in enumerate(picks):
        want = world(pj, local_parts(pj, data[f]))
        for jn, m in want.items():
            np.testing.assert_allclose(got[k][jn], m, atol=1e-8 * 100, err_msg=f"{name} frame {f} {jn}")
    if name == "131_02.bvh":  # the arms in Z X Y order, the rest Z Y X
        chans = {j[0]: j[3] for j in pj}
        assert chans["LeftElbow"] == ["Zrotation", "Xrotation", "Yrotation"]
        assert chans["LeftKnee"] == ["Zrotation", "Yrotation", "Xrotation"]


def test_cli_inspect_pose_convert(tmp_path):
    src = str(DATA / "orders.bvh")
    out = engine("inspect", src)
    assert out.returncode == 0 and "Arm_end [joint]" in out.stdout and "0: orders: 0.1200 s" in out.stdout
    pose = engine("pose", src, "--clip", "0", "--times", "0.04,0.06", "--json", str(tmp_path / "p.json"))
    assert pose.returncode == 0, pose.stderr
    doc = json.loads((tmp_path / "p.json").read_text())
    assert set(doc["frames"][0]["joints"]) == {"Pelvis", "Spine", "Arm", "Arm_end", "Leg", "Foot", "Foot_end"}
    joints, dt, data = parse(DATA / "orders.bvh")
    want = world(joints, local_parts(joints, data[1]))
    np.testing.assert_allclose(np.array(doc["frames"][0]["joints"]["Foot_end"]).reshape(4, 4).T,
                               want["Foot_end"], atol=1e-9)
    glb = tmp_path / "o.glb"
    conv = engine("convert", src, str(glb))
    assert conv.returncode == 0, conv.stderr
    back = engine_world(load_model(glb), [0.04])[0]
    for jn, m in want.items():
        np.testing.assert_allclose(back[jn], m, atol=1e-5)
    assert engine("convert", src, str(glb), "--scale", "0.25").returncode == 0
    half = engine_world(load_model(glb), [0.04])[0]
    np.testing.assert_allclose(half["Foot_end"][:3, 3], 0.25 * want["Foot_end"][:3, 3], atol=1e-6)
    assert_one_line_error(engine("convert", str(ROOT / "assets" / "lowpoly_guy.glb"), str(tmp_path / "g.glb"),
                                 "--scale", "2"), "a scale applies to .bvh files only")


def test_view_draws_the_bones_framed(tmp_path):
    from engine.commands.view import view_scene

    scene = view_scene(str(DATA / "spaces.bvh"))
    entity = scene["entities"][1]["character"]
    assert entity["render"] == "bones" and entity["clip"] == "0"
    assert scene["entities"][0]["camera"]["distance"] > 3.0  # framed on the joints, not a unit box


GOOD = (DATA / "spaces.bvh").read_text().splitlines()


def _edit(line: int, old: str, new: str) -> list[str]:
    lines = list(GOOD)
    assert old in lines[line - 1], (line, lines[line - 1])
    lines[line - 1] = lines[line - 1].replace(old, new, 1)
    return lines


def _truncated() -> list[str]:
    return GOOD[:-1]


def _extra_brace() -> list[str]:
    return GOOD[:20] + ["}"] + GOOD[20:]


def _missing_brace() -> list[str]:
    assert GOOD[17].strip() == "}"
    return GOOD[:17] + GOOD[18:]


def _short_line() -> list[str]:
    lines = list(GOOD)
    lines[26] = " ".join(lines[26].split()[:-1])
    return lines


@pytest.mark.parametrize("lines, where, needle", [
    (_truncated(), 27, "truncated motion: Frames says 3, the file has 2 frame lines"),
    (_short_line(), 27, "frame 1 has 11 numbers, the channels need 12"),
    (_edit(13, "Yrotation", "Wrotation"), 13, "unknown channel 'Wrotation' in lower"),
    (_edit(28, GOOD[27].split()[3], "nan"), 28, "frame 2: channel 3 is nan (not a finite number)"),
    (_edit(26, GOOD[25].split()[0], "inf"), 26, "frame 0: channel 0 is inf"),
    (_edit(27, GOOD[26].split()[5], "1.2.3"), 27, "frame 1: expected a number, got '1.2.3'"),
    (_edit(24, "0.5", "0"), 24, "Frame Time must be above 0 seconds, got 0"),
    (_edit(24, "0.5", "-0.01"), 24, "Frame Time must be above 0 seconds, got -0.01"),
    (_missing_brace(), 21, "unbalanced braces: MOTION inside root (opened at line 2)"),
    (_extra_brace(), 21, "unbalanced braces: '}' with no joint open"),
    (_edit(13, "CHANNELS 3", "CHANNELS 4"), 14, "unknown channel 'End' in lower"),
    (_edit(12, "0.5", "x"), 12, "expected a number, got 'x'"),
    (_edit(23, "3", "three"), 23, "Frames: expected a number, got 'three'"),
    (GOOD[:22], 22, "truncated motion: the file ends before 'Frames:'"),
    (GOOD[:23], 23, "truncated motion: the file ends before 'Frame Time:'"),
    (_edit(1, "HIERARCHY", "HIERARCHIE"), 1, "expected HIERARCHY"),
])
def test_bad_files_are_one_line_errors(tmp_path, lines, where, needle):
    bad = tmp_path / "bad.bvh"
    bad.write_text("\n".join(lines) + "\n")
    assert_one_line_error(engine("inspect", str(bad)), f"bad.bvh:{where}: ", needle)


def test_extra_lines_after_the_frames_are_ignored(tmp_path, caplog):
    from engine.assets.bvh import load_bvh

    f = tmp_path / "extra.bvh"
    f.write_text("\n".join(GOOD + [GOOD[-1]]) + "\n")
    assert load_bvh(f).clips[0].extras["frames"] == 3
    assert "ignored" in caplog.text


def test_missing_file():
    assert_one_line_error(engine("inspect", str(DATA / "nope.bvh")), "nope.bvh: model not found")


def _nested_bvh(n: int) -> str:
    joints = "".join(f"JOINT J{i}\n{{\n OFFSET 0 1 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n" for i in range(n))
    return ("HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
            "Yrotation\n" + joints + "End Site\n{\n OFFSET 0 1 0\n}\n" + "}\n" * (n + 1)
            + "MOTION\nFrames: 1\nFrame Time: 0.033\n" + " ".join(["0"] * (6 + 3 * n)) + "\n")


def test_joints_nested_deeper_than_the_parser_reads_is_one_line(tmp_path):
    """Found while fuzzing: 3000 nested joints overflowed the parser's recursion. 250
    levels load; deeper than 256 is one error line at the joint."""
    ok = tmp_path / "ok.bvh"
    ok.write_text(_nested_bvh(250))
    report = pose_report(load_model(ok), "0", [0.0])
    assert report["frames"][0]["joints"]["J249_end"][13] == pytest.approx(251.0)  # the tip's height
    deep = tmp_path / "deep.bvh"
    deep.write_text(_nested_bvh(3000))
    assert_one_line_error(engine("inspect", str(deep)), "deep.bvh:1026: joints nest more than 256 levels deep",
                          "(at J255)")


@pytest.mark.parametrize("frames", ["nan", "inf", "-inf", "1e999"])
def test_frames_not_a_finite_count_is_one_line(tmp_path, frames):
    """Found by the long fuzz run: `Frames: nan` reached int() (ValueError, OverflowError)."""
    text = (DATA / "orders.bvh").read_text()
    bad = tmp_path / "f.bvh"
    bad.write_text(re.sub(r"Frames:\s*\d+", f"Frames: {frames}", text))
    assert_one_line_error(engine("inspect", str(bad)), "f.bvh:", "Frames: expected a whole number, got")
