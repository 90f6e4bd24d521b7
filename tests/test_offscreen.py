"""The README's first command works with no display: `engine run SCENE` renders
offscreen for the scene's suggested length (or 10 s), says so in one line and saves the
last frame; `--record` with no window says there is no live input to record."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine
from PIL import Image


def run_without_display(*args: str, cwd, display: str | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    if display is not None:
        env["DISPLAY"] = display
    return subprocess.run([sys.executable, "-m", "engine.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_readme_first_command_renders_offscreen(tmp_path):
    proc = run_without_display("run", str(ROOT / "games" / "hw3.yaml"), "--dump-state", "d.jsonl", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "rendering offscreen" in lines[0] and "10 s of" in lines[0]
    assert lines[0].endswith("saved to hw3-offscreen.png")
    img = np.asarray(Image.open(tmp_path / "hw3-offscreen.png").convert("RGB")).astype(int)
    assert img.shape == (720, 1280, 3)
    assert abs(img[5, 640] - np.array([0.62, 0.70, 0.78]) * 255).max() < 12  # the sky
    assert img.std() > 10  # and something drawn on it
    frames = (tmp_path / "d.jsonl").read_text().splitlines()
    assert len(frames) == 600  # 10 s at the scene's dt of 1/60 s


def test_scene_suggested_length_and_given_screenshot(tmp_path):
    """hw2 suggests its walk's length; an unreachable DISPLAY counts as no display."""
    proc = run_without_display("run", str(ROOT / "games" / "hw2.yaml"), "--screenshot", "walk.png",
                               "--size", "320x180", "--dump-state", "d.jsonl", cwd=tmp_path, display=":987")
    assert proc.returncode == 0, proc.stderr
    import json

    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "hw2.yaml"))
    seconds = app.plugins.call("suggested_seconds", app=app)
    assert seconds > 10.0  # hw2's own length, not the fallback
    assert f"{seconds:.4g} s of" in proc.stderr
    last = json.loads((tmp_path / "d.jsonl").read_text().splitlines()[-1])
    assert last["frame"] == round(seconds / app.dt)
    assert Image.open(tmp_path / "walk.png").size == (320, 180)


def test_frames_given_are_kept(tmp_path):
    proc = run_without_display("run", str(ROOT / "games" / "empty.yaml"), "--frames", "3",
                               "--dump-state", "d.jsonl", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "3 frames of" in proc.stderr
    assert len((tmp_path / "d.jsonl").read_text().splitlines()) == 3
    assert (tmp_path / "empty-offscreen.png").is_file()


@pytest.mark.parametrize("mode", ["--headless", "--no-render", None])
def test_record_without_a_window(tmp_path, mode):
    args = ["run", str(ROOT / "games" / "empty.yaml"), "--record", "r.yaml"] + ([mode] if mode else [])
    assert_one_line_error(engine(*args, cwd=tmp_path), "no live input to record")
    assert not (tmp_path / "r.yaml").exists()


def test_has_display_without_an_x_server(monkeypatch):
    from engine.graphics.display import has_display

    monkeypatch.delenv("DISPLAY", raising=False)
    assert has_display() is (sys.platform == "darwin" or os.name == "nt")
    monkeypatch.setenv("DISPLAY", ":987")  # nothing listens there
    assert has_display() is (sys.platform == "darwin" or os.name == "nt")


@pytest.fixture
def x_display():
    """A private X server (Xvfb), or a skip where there is none to start."""
    import shutil

    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb not installed: the windowed path is not tested here")
    read, write = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
                              pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    with os.fdopen(read) as f:
        number = f.readline().strip()
    try:
        if not number:
            pytest.skip("Xvfb did not start")
        yield f":{number}"
    finally:
        server.terminate()
        server.wait(timeout=10)


def test_with_a_display_a_window_opens(tmp_path, x_display, monkeypatch):
    from engine.graphics.display import has_display

    monkeypatch.setenv("DISPLAY", x_display)
    assert has_display() is True
    proc = run_without_display("run", str(ROOT / "games" / "empty.yaml"), "--frames", "3", "--size", "320x200",
                               "--dump-state", "d.jsonl", "--screenshot", "w.png", cwd=tmp_path, display=x_display)
    assert proc.returncode == 0, proc.stderr
    assert "offscreen" not in proc.stderr
    assert not (tmp_path / "empty-offscreen.png").exists()
    assert len((tmp_path / "d.jsonl").read_text().splitlines()) == 3
    img = np.asarray(Image.open(tmp_path / "w.png").convert("RGB")).astype(int)
    assert img.shape == (200, 320, 3)
    assert abs(img[3, 160] - np.array([0.62, 0.70, 0.78]) * 255).max() < 12
