"""Hot reload (`engine run --watch`, `engine.open(..., watch=True)`): files edited between
frames of a headless run are picked up at the next step; broken edits are shown as one
error line and never end the run; the next good save recovers."""

from __future__ import annotations

import json
import os
import shutil
import sys

import numpy as np
import pytest
from helpers import engine

import engine as engine_pkg
from engine.graphics import shaders

MOVER = """from engine.components import Transform
from engine.plugins import hookimpl

SPEED = {speed}


@hookimpl
def fixed_update(app, dt):
    for _, tr in app.world.query(Transform):
        tr.position[0] += SPEED * dt
"""
SCENE = """plugins: [{plugin}]
entities:
  - name: camera
    camera: {{target: [0, 0.5, 0], distance: 4.0}}
  - name: box
    transform: {{position: [{x}, 0.5, 0]}}
    shape: {{kind: box}}
"""


def save(path, text: str) -> None:
    """Write like an editor, and move the stamp on a second so the change is seen at once."""
    before = path.stat().st_mtime_ns if path.exists() else 0
    path.write_text(text)
    t = max(before, path.stat().st_mtime_ns) + 1_000_000_000
    os.utime(path, ns=(t, t))


def box_x(sim) -> float:
    return sim.state()["entities"]["box"]["position"][0]


@pytest.fixture
def module_plugin(tmp_path, monkeypatch):
    """A plugin imported by module name from a folder on sys.path (so a reload re-imports it)."""
    name = f"watch_mover_{os.getpid()}_{id(tmp_path)}"
    monkeypatch.syspath_prepend(str(tmp_path))
    yield name, tmp_path / f"{name}.py"
    sys.modules.pop(name, None)


def test_scene_edit_reloads_the_world_and_keeps_the_camera(tmp_path, capsys):
    (tmp_path / "mover.py").write_text(MOVER.format(speed=0.0))
    scene = tmp_path / "s.yaml"
    save(scene, SCENE.format(plugin="mover.py", x=0.0))
    with engine_pkg.open(str(scene), watch=True) as sim:
        sim.step(5)
        assert box_x(sim) == 0.0 and sim.frame == 5
        sim.app.camera.yaw = 1.25  # the user orbited
        save(scene, SCENE.format(plugin="mover.py", x=2.0))
        sim.step()
        assert box_x(sim) == 2.0 and sim.frame == 1  # a new world, from frame 0
        assert sim.app.camera.yaw == 1.25 and sim.state()["entities"]["camera"]["camera"]["yaw"] == 1.25
        assert "watch: reloaded" in capsys.readouterr().err

        save(scene, SCENE.format(plugin="mover.py", x=2.0) + "  - {name: oops, transform: {positio: 1}}\n")
        sim.step(3)  # the broken edit: shown once, the last good world goes on
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"error: {scene}:8: ") and "positio" in err[0]
        assert sim.frame == 4 and box_x(sim) == 2.0

        save(scene, SCENE.format(plugin="mover.py", x=-1.0))
        sim.step()
        assert box_x(sim) == -1.0 and sim.frame == 1
        assert "watch: reloaded" in capsys.readouterr().err


def test_plugin_edit_reimports_it(tmp_path, module_plugin, capsys):
    name, path = module_plugin
    save(path, MOVER.format(speed=1.0))
    scene = tmp_path / "s.yaml"
    save(scene, SCENE.format(plugin=name, x=0.0))
    with engine_pkg.open(str(scene), watch=True) as sim:
        sim.step(60)
        assert box_x(sim) == pytest.approx(1.0, abs=1e-9)  # 1 m/s for a second

        save(path, MOVER.format(speed="1.0 +"))  # a syntax error: the old plugin goes on
        sim.step(60)
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "SyntaxError" in err[0] and f"{name}.py:4:" in err[0]
        assert box_x(sim) == pytest.approx(2.0, abs=1e-9) and sim.frame == 120

        save(path, MOVER.format(speed=-3.0))
        sim.step(30)  # re-imported, the world rebuilt at x = 0
        assert box_x(sim) == pytest.approx(-1.5, abs=1e-9) and sim.frame == 30

        save(path, MOVER.format(speed="1 / 0"))  # fails at import: the last good one goes on
        sim.step(5)
        assert "ZeroDivisionError" in capsys.readouterr().err
        assert box_x(sim) == pytest.approx(-1.5 - 3.0 * 5 / 60, abs=1e-9)


def test_a_failing_step_pauses_until_the_next_save(tmp_path, capsys):
    plugin = tmp_path / "mover.py"
    save(plugin, MOVER.format(speed=1.0))
    scene = tmp_path / "s.yaml"
    save(scene, SCENE.format(plugin="mover.py", x=0.0))
    with engine_pkg.open(str(scene), watch=True) as sim:
        save(plugin, MOVER.format(speed=1.0).replace("tr.position[0] +=", "tr.position[9] +="))
        sim.step(10)
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 2 and "watch: reloaded" in err[0]
        assert err[1].startswith("error: ") and "IndexError" in err[1] and "paused until the next save" in err[1]
        assert sim.frame == 0  # paused: no step was taken
        save(plugin, MOVER.format(speed=2.0))
        sim.step(30)
        assert sim.frame == 30 and box_x(sim) == pytest.approx(1.0, abs=1e-9)


@pytest.fixture
def shader_dir(tmp_path, monkeypatch):
    """A copy of shaders/ to edit; the real programs are built again afterwards."""
    folder = tmp_path / "shaders"
    shutil.copytree(shaders.SHADER_DIR, folder)
    monkeypatch.setattr(shaders, "SHADER_DIR", folder)
    yield folder
    monkeypatch.undo()
    assert not shaders.rebuild()


def test_shader_edit_recompiles_and_a_broken_one_keeps_the_old(tmp_path, shader_dir, capsys):
    scene = tmp_path / "s.yaml"
    (tmp_path / "mover.py").write_text(MOVER.format(speed=0.0))
    save(scene, SCENE.format(plugin="mover.py", x=0.0))
    frag = shader_dir / "lit.frag"
    good = frag.read_text()
    with engine_pkg.open(str(scene), watch=True) as sim:
        before = sim.render(96, 64).astype(int)
        save(frag, good.replace("vec3 albedo = u_color.rgb;", "vec3 albedo = vec3(1.0, 0.0, 0.0);"))
        sim.step()
        red = sim.render(96, 64).astype(int)
        box = np.abs(red - before).max(axis=2) > 30  # the box's pixels, now red
        assert box.sum() > 100 and np.mean(red[box, 0] - red[box, 1]) > 100
        assert "watch: shaders rebuilt" in capsys.readouterr().err

        broken = good.replace("vec3 albedo = u_color.rgb;", "vec3 albedo = u_color.rgb +;")
        line = broken.splitlines().index("    vec3 albedo = u_color.rgb +;") + 1
        save(frag, broken)
        sim.step(3)
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"error: {frag}:{line}: "), err
        assert np.array_equal(sim.render(96, 64), red)  # the last good program stays

        save(frag, good)
        sim.step()
        assert np.array_equal(sim.render(96, 64), before)
    assert sim.frame == 5


EDITOR = """import os
from pathlib import Path

from engine.plugins import hookimpl


@hookimpl
def fixed_update(app, dt):
    scene = Path(app.scene.path)
    text = scene.read_text()
    if app.frame == 10 and "[0.0, 0.5, 0]" in text:  # an edit in the step to frame 11
        scene.write_text(text.replace("[0.0, 0.5, 0]", "[2.0, 0.5, 0]"))
        t = scene.stat().st_mtime_ns + 1_000_000_000
        os.utime(scene, ns=(t, t))
"""


def test_cli_watch_headless(tmp_path):
    """`engine run --watch --headless`: the scene edited mid-run (by a plugin, at a known
    frame) is running from the next step on; the dump shows both worlds."""
    (tmp_path / "editor.py").write_text(EDITOR)
    save(tmp_path / "s.yaml", SCENE.format(plugin="editor.py", x=0.0))
    proc = engine("run", "s.yaml", "--watch", "--headless", "--frames", "25", "--dump-state", "d.jsonl",
                  cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip() == "watch: reloaded s.yaml"
    lines = [json.loads(s) for s in (tmp_path / "d.jsonl").read_text().splitlines()]
    assert [d["frame"] for d in lines] == list(range(1, 12)) + list(range(1, 15))
    assert [d["entities"]["box"]["position"][0] for d in lines] == [0.0] * 11 + [2.0] * 14
