"""`engine run --video OUT.mp4|OUT.gif`: the frames of the run at the simulation's rate (or
thinned), the same file every time from the same replay, complete or absent."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine
from PIL import Image

import engine as engine_pkg
from engine.run.video import kept_frames

REPLAY = "tests/replays/hw3_drag.yaml"


def mp4_frames(path) -> tuple[list[np.ndarray], float]:
    import imageio.v2 as iio

    reader = iio.get_reader(str(path), format="FFMPEG")
    try:
        return [np.asarray(f) for f in reader], reader.get_meta_data()["fps"]
    finally:
        reader.close()


def gif_frames(path) -> tuple[list[np.ndarray], list[int]]:
    img = Image.open(path)
    frames, delays = [], []
    for i in range(img.n_frames):
        img.seek(i)
        frames.append(np.asarray(img.convert("RGB")))
        delays.append(img.info["duration"])
    return frames, delays


def test_kept_frames_thin_to_the_rate():
    keep = kept_frames(1 / 60, 15)
    assert [i for i in range(13) if keep(i)] == [0, 4, 8, 12]
    keep = kept_frames(1 / 60, 25)  # not a divisor: uneven gaps, the exact count a second
    assert sum(keep(i) for i in range(1, 61)) == 25
    assert all(kept_frames(1 / 60, 60)(i) for i in range(100))


def test_replay_video_is_the_same_file_every_time(tmp_path):
    outs = [tmp_path / "a.mp4", tmp_path / "b.mp4"]
    for out in outs:
        proc = engine("run", "games/hw3.yaml", "--headless", "--replay", REPLAY, "--frames", "40",
                      "--size", "160x96", "--video", str(out))
        assert proc.returncode == 0, proc.stderr
    assert outs[0].read_bytes() == outs[1].read_bytes()
    frames, fps = mp4_frames(outs[0])
    assert len(frames) == 41 and fps == 60  # frame 0 and one a step, at 1/dt
    assert frames[0].shape == (96, 160, 3)
    assert np.abs(frames[-1].astype(int) - frames[0]).max() > 40  # the target was dragged
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.mp4", "b.mp4"]  # no temporary left


def test_gif_frames_are_the_rendered_frames(tmp_path):
    """Every 4th frame at --video-fps 15, each the picture Sim.render draws for it (up to the
    GIF's 255-colour palette), with delays that add up to the simulated time."""
    out = tmp_path / "v.gif"
    proc = engine("run", "games/hw4.yaml", "--headless", "--frames", "24", "--size", "160x96",
                  "--video", str(out), "--video-fps", "15")
    assert proc.returncode == 0, proc.stderr
    frames, delays = gif_frames(out)
    assert len(frames) == 7  # frames 0, 4, ..., 24
    assert sum(delays) == pytest.approx(7 * 1000 / 15, abs=10)
    with engine_pkg.open(str(ROOT / "games/hw4.yaml"), size=(160, 96)) as sim:
        for k, frame in enumerate(frames):
            want = sim.render(160, 96).astype(int)
            err = np.abs(frame.astype(int) - want)
            assert err.mean() < 2.0 and np.percentile(err, 99) < 24, (k, err.mean())
            sim.step(4)
    assert np.abs(frames[-1].astype(int) - frames[0]).max() > 40  # the pendulums swung


def test_a_failed_run_leaves_no_video(tmp_path):
    (tmp_path / "boom.py").write_text(
        "from engine.plugins import hookimpl\n\n@hookimpl\ndef fixed_update(app, dt):\n"
        "    if app.frame == 5:\n        raise RuntimeError('boom')\n")
    (tmp_path / "s.yaml").write_text("plugins: [boom.py]\nentities:\n  - {name: b, transform: {}, "
                                     "shape: {kind: box}}\n")
    for name in ("v.mp4", "v.gif"):
        proc = engine("run", "s.yaml", "--headless", "--frames", "20", "--size", "64x48", "--video", name,
                      cwd=tmp_path)
        assert proc.returncode == 1 and "boom" in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["boom.py", "s.yaml"]


def test_bad_video_options(tmp_path):
    assert_one_line_error(engine("run", "games/empty.yaml", "--headless", "--video", str(tmp_path / "v.avi")),
                          "give a file ending in .mp4 or .gif")
    assert_one_line_error(engine("run", "games/empty.yaml", "--no-render", "--video", str(tmp_path / "v.gif")),
                          "--video needs rendering")
    assert_one_line_error(engine("run", "games/empty.yaml", "--headless", "--video-fps", "10"),
                          "--video-fps needs --video")
    assert_one_line_error(engine("run", "games/empty.yaml", "--video-fps", "0", "--video", "v.gif"),
                          "--video-fps", "above 0")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run is not installed")
def test_windowed_video_is_the_headless_video(tmp_path):
    """In a window the video is drawn offscreen at the run's size, one frame a step: the
    same file as the headless run makes, whatever the display's frame rate."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    win, headless = tmp_path / "w.mp4", tmp_path / "h.mp4"
    args = ["run", "games/hw4.yaml", "--frames", "20", "--size", "160x96", "--video"]
    proc = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 800x600x24", sys.executable, "-m", "engine.cli",
                           *args, str(win)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert engine(*args, str(headless), "--headless").returncode == 0
    a, _ = mp4_frames(win)
    b, _ = mp4_frames(headless)
    assert len(a) == len(b) == 21
    assert max(np.abs(x.astype(int) - y).max() for x, y in zip(a, b, strict=True)) <= 2
