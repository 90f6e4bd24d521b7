"""`engine run` in every mode: headless pictures that show the scene where the camera
maths says, and byte-identical dumps from the same replay in every mode."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from helpers import ROOT, engine
from PIL import Image

REPLAY = "tests/replays/empty_orbit.yaml"


def project(point, cam, width, height):
    """Window pixel (x from the left, y from the top) of a world point."""
    from engine.core import camera as cm

    clip = cm.projection_matrix(cam, width, height) @ cm.view_matrix(cam) @ np.append(point, 1.0)
    ndc = clip[:3] / clip[3]
    return (ndc[0] + 1) / 2 * width, (1 - ndc[1]) / 2 * height


def test_headless_screenshot_shows_the_scene(tmp_path):
    out = tmp_path / "shot.png"
    proc = engine("run", "games/empty.yaml", "--headless", "--frames", "3", "--screenshot", str(out),
                  "--size", "640x360")
    assert proc.returncode == 0, proc.stderr
    img = np.asarray(Image.open(out).convert("RGB")).astype(int)
    assert img.shape == (360, 640, 3)
    from engine.run.app import App

    app = App.load(str(ROOT / "games/empty.yaml"))
    checks = {"sphere": 2, "box": 0, "capsule": 1}  # the dominant colour channel of each
    for name, channel in checks.items():
        from engine.components import Transform

        pos = app.world.get(app.world.by_name(name), Transform).position
        x, y = project(pos, app.camera, 640, 360)
        r, g, b = img[int(y), int(x)]
        px = [r, g, b]
        assert px[channel] == max(px) and px[channel] - min(px) > 40, (name, px)
    sky = img[5, 320]
    assert abs(sky - np.array([0.62, 0.70, 0.78]) * 255).max() < 12


def test_zero_frames_still_renders(tmp_path):
    out = tmp_path / "shot.png"
    assert engine("run", "games/empty.yaml", "--headless", "--frames", "0", "--screenshot",
                  str(out), "--size", "320x200").returncode == 0
    assert Image.open(out).size == (320, 200)


def test_replays_give_identical_dumps_in_every_mode(tmp_path):
    a, b, c, rec = (tmp_path / n for n in ("a.jsonl", "b.jsonl", "c.jsonl", "rec.yaml"))
    p1 = engine("run", "games/empty.yaml", "--no-render", "--replay", REPLAY,
                "--dump-state", str(a), "--record", str(rec))
    p2 = engine("run", "games/empty.yaml", "--headless", "--replay", REPLAY, "--dump-state", str(b),
                "--size", "640x360")
    assert p1.returncode == 0 and p2.returncode == 0, (p1.stderr, p2.stderr)
    p3 = engine("run", "games/empty.yaml", "--no-render", "--replay", str(rec), "--dump-state", str(c))
    assert p3.returncode == 0, p3.stderr
    assert a.read_bytes() == c.read_bytes()
    # a rendered run adds the renderer's own metrics (the last frame's draw calls), and
    # is otherwise the same byte for byte
    rendered = [json.loads(x) for x in b.read_text().splitlines()]
    assert all(s["metrics"].pop("draw_calls") >= 3 for s in rendered[1:])
    assert "draw_calls" not in json.loads(a.read_text().splitlines()[0])["metrics"]
    for s in rendered:
        s["metrics"].pop("draw_calls", None)
    assert [json.dumps(s) for s in rendered] == a.read_text().splitlines()
    lines = a.read_text().splitlines()
    assert len(lines) == 61
    first, last = json.loads(lines[0]), json.loads(lines[-1])
    assert first["frame"] == 1 and last["frame"] == 61
    assert last["t"] == pytest.approx(61 / 60)
    assert set(last["entities"]) == {"box", "sphere", "capsule", "camera"}
    assert last["entities"]["camera"]["camera"]["yaw"] != first["entities"]["camera"]["camera"]["yaw"]


def test_seconds_and_dt(tmp_path):
    out = tmp_path / "d.jsonl"
    assert engine("run", "games/empty.yaml", "--no-render", "--seconds", "0.5", "--dt", "0.01",
                  "--dump-state", str(out)).returncode == 0
    lines = out.read_text().splitlines()
    assert len(lines) == 50 and json.loads(lines[-1])["t"] == pytest.approx(0.5)


def test_plugins_command_lists_hooks():
    proc = engine("plugins")
    assert proc.returncode == 0
    assert "engine.builtins.camera_control (builtin): fixed_update, input_event" in proc.stdout


def test_validate_ok():
    proc = engine("validate", "games/empty.yaml")
    assert proc.returncode == 0 and proc.stdout.startswith("ok: games/empty.yaml: 4 entities")


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run is not installed")
def test_windowed_run_under_xvfb(tmp_path):
    import os
    import subprocess
    import sys

    out = tmp_path / "w.png"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1400x900x24", sys.executable, "-m",
                           "engine.cli", "run", "games/empty.yaml", "--frames", "30", "--screenshot",
                           str(out), "--size", "640x360"], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    img = np.asarray(Image.open(out).convert("RGB")).astype(int)
    assert img.shape == (360, 640, 3) and img.std() > 10


def test_f1_overlay_shows_counters(tmp_path):
    replay = tmp_path / "f1.yaml"
    replay.write_text("scene: games/empty.yaml\ndt: 0.016666666666666666\nwindow: [1280, 720]\nevents:\n"
                      "  - {frame: 2, type: key_press, key: F1}\n")
    on, off = tmp_path / "on.png", tmp_path / "off.png"
    for out, extra in ((on, ["--replay", str(replay)]), (off, [])):
        proc = engine("run", "games/empty.yaml", "--headless", "--frames", "6", "--size", "640x360",
                      "--screenshot", str(out), *extra)
        assert proc.returncode == 0, proc.stderr
    a = np.asarray(Image.open(on).convert("L")).astype(int)[:30, :300]
    b = np.asarray(Image.open(off).convert("L")).astype(int)[:30, :300]
    assert (a < 100).sum() > 200 and (b < 100).sum() == 0  # dark text only with the overlay
