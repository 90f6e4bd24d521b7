"""The engine as a library (engine.open -> Sim): its state is the --dump-state line of the
same frame, its pictures are --screenshot's pixel for pixel, its input is a replay's."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from helpers import ROOT, engine, python
from PIL import Image

import engine as engine_pkg
from engine.errors import EngineError

HW4_SET = ["physics.substeps=2"]


def dump_lines(path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_state_after_n_steps_is_frame_n_of_the_dump(tmp_path):
    out = tmp_path / "d.jsonl"
    proc = engine("run", "games/hw4.yaml", "--no-render", "--frames", "40", "--set", HW4_SET[0],
                  "--dump-state", str(out))
    assert proc.returncode == 0, proc.stderr
    lines = dump_lines(out)
    with engine_pkg.open(str(ROOT / "games/hw4.yaml"), set=HW4_SET) as sim:
        assert sim.state()["frame"] == 0
        done = 0
        for n in (1, 9, 30):  # frames 1, 10, 40
            sim.step(n=n)
            done += n
            assert sim.frame == done
            assert sim.state() == lines[done - 1]
    # the override took: the bob moved differently with one substep
    with engine_pkg.open(str(ROOT / "games/hw4.yaml")) as one:
        one.step(40)
        assert one.state()["entities"]["bob"] != lines[-1]["entities"]["bob"]


def test_send_is_the_replay(tmp_path):
    """hw3's drag replay sent event by event gives the dump that --replay gives."""
    replay = ROOT / "tests/replays/hw3_drag.yaml"
    events = yaml.safe_load(replay.read_text())["events"]
    frames = events[-1]["frame"] + 1
    out = tmp_path / "d.jsonl"
    proc = engine("run", "games/hw3.yaml", "--no-render", "--replay", str(replay), "--dump-state", str(out))
    assert proc.returncode == 0, proc.stderr
    want = dump_lines(out)
    assert len(want) == frames
    with engine_pkg.open(str(ROOT / "games/hw3.yaml")) as sim:
        for e in events:  # all queued up front: each waits for its frame
            sim.send(e)
        sim.step(frames)
        got = sim.state()
    assert got == want[-1]
    target = [want[0]["entities"]["target"]["position"], got["entities"]["target"]["position"]]
    assert np.linalg.norm(np.subtract(*target)) > 0.1  # the drag moved the target


@pytest.mark.parametrize("scene, frames", [("games/hw4.yaml", 12), ("games/hw1.yaml", 20), ("games/crowd.yaml", 15)])
def test_render_is_the_screenshot(tmp_path, scene, frames):
    """The run draws the frames before the last without multisampling (nobody reads them),
    the last with it: the same pixels as a Sim that draws only that frame."""
    shot = tmp_path / "s.png"
    proc = engine("run", scene, "--headless", "--frames", str(frames), "--size", "320x180",
                  "--screenshot", str(shot))
    assert proc.returncode == 0, proc.stderr
    want = np.asarray(Image.open(shot).convert("RGB"))
    with engine_pkg.open(str(ROOT / scene), size=(320, 180)) as sim:
        first = sim.render(320, 180)
        sim.step(frames)
        got = sim.render(width=320, height=180)
    assert got.dtype == np.uint8 and got.shape == (180, 320, 3)
    assert np.array_equal(got, want)
    assert np.abs(got.astype(int) - first).max() > 50  # the frame moved on: not a still picture


def test_render_sizes_and_many_sims():
    """Sims share one GL context: several, one after another, each at its own sizes."""
    for _ in range(2):
        with engine_pkg.open(str(ROOT / "games/empty.yaml")) as sim:
            small, wide = sim.render(64, 48), sim.render(200, 50)
            assert small.shape == (48, 64, 3) and wide.shape == (50, 200, 3)
            bg = np.round(np.array([0.62, 0.70, 0.78]) * 255)
            assert np.abs(small[0, 0].astype(float) - bg).max() <= 1  # the sky is the background


def test_bad_use_is_a_clear_error():
    sim = engine_pkg.open(str(ROOT / "games/empty.yaml"))
    with pytest.raises(EngineError, match="unknown event type 'key_typed'"):
        sim.send({"type": "key_typed", "key": "A"})
    with pytest.raises(EngineError, match="needs 'key'"):
        sim.send({"type": "key_press"})
    with pytest.raises(EngineError, match="unknown key name 'space' .key names are upper case: 'SPACE'"):
        sim.send({"type": "key_press", "key": "space"})
    sim.step(3)
    with pytest.raises(ValueError, match="frame 1, but the sim is at frame 3"):
        sim.send({"frame": 1, "type": "key_press", "key": "A"})
    sim.close()
    sim.close()
    with pytest.raises(EngineError, match="closed"):
        sim.step()
    with pytest.raises(EngineError, match="the scene has no .nonsense. section"):
        engine_pkg.open(str(ROOT / "games/empty.yaml"), set=["nonsense.x=1"])


def test_import_engine_is_cheap():
    code = ("import sys, engine; assert 'numpy' not in sys.modules and 'pyglet' not in sys.modules; "
            "s = engine.open('games/hw4.yaml'); s.step(3); s.state(); s.close(); "
            "assert 'pyglet' not in sys.modules; print(engine.Sim.__name__)")
    proc = python(code)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "Sim"


def test_readme_example_runs():
    """The README's library example, as printed, in a fresh interpreter."""
    import re

    text = (ROOT / "README.md").read_text()
    code = next(b for b in re.findall(r"```python\n(.*?)```", text, flags=re.S) if b.startswith("import engine"))
    proc = python(code)
    assert proc.returncode == 0, proc.stderr
    frame, position = proc.stdout.split(" ", 1)
    assert frame == "60" and len(json.loads(position)) == 3
