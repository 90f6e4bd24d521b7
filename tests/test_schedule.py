"""The frame schedule: stages in their documented order, steps in the stage they
declare, the edit_pose hook given pools, and `engine plugins SCENE` printing it."""

from __future__ import annotations

import pytest

from engine.errors import EngineError
from engine.run.app import App
from engine.schedule import STAGES, step
from tests.helpers import assert_one_line_error, engine

RECORDER = '''
from engine.plugins import hookimpl
from engine.schedule import step

LOG = []

@step("post")
def after_physics(app, dt):
    LOG.append(("post", app.frame))

@step("simulate", tryfirst=True)
def before_physics(app, dt):
    LOG.append(("simulate", app.frame))

@step("animate", tryfirst=True)
def before_sampling(app, dt):
    LOG.append(("animate", app.frame))

@hookimpl
def fixed_update(app, dt):
    LOG.append(("update", app.frame))

@hookimpl
def edit_pose(app, pool):
    LOG.append(("edit_pose", app.frame, pool.count))

@step("input")
def read_input(app, dt):
    LOG.append(("input", app.frame))
'''


def test_stages_are_the_documented_order():
    assert STAGES == ("input", "update", "animate", "edit_pose", "simulate", "post", "output")
    with pytest.raises(EngineError, match="test_schedule.py:[0-9]+: f: unknown stage 'physics'"):
        @step("physics")
        def f(app, dt):
            pass


def test_a_plugin_naming_an_unknown_stage_is_a_one_line_error(tmp_path):
    (tmp_path / "bad.py").write_text("from engine.schedule import step\n\n\n"
                                     "@step('physic')\ndef push(app, dt):\n    pass\n")
    (tmp_path / "s.yaml").write_text("name: s\nplugins: [bad.py]\nentities: []\n")
    line = assert_one_line_error(engine("validate", str(tmp_path / "s.yaml")), "unknown stage 'physic'")
    assert "bad.py:4:" in line and line.count("bad.py:") == 1  # the place, said once


def test_steps_run_in_their_declared_stage_whatever_the_file_order(tmp_path):
    (tmp_path / "recorder.py").write_text(RECORDER)
    scene = tmp_path / "s.yaml"
    scene.write_text("name: s\nplugins: [recorder.py]\nentities:\n"
                     "  - {name: a, character: {model: assets/lowpoly_guy.glb, clip: walk}}\n"
                     "  - {name: b, character: {model: assets/lowpoly_guy.glb, clip: idle}}\n"
                     "  - {name: box, transform: {position: [0, 2, 0]}, shape: {kind: box}, rigid_body: {}}\n")
    app = App.load(str(scene))
    log = app.plugins.pm.get_plugin("recorder.py").LOG
    app.step()
    app.step()
    assert log == [("input", 0), ("update", 0), ("animate", 0), ("edit_pose", 0, 2), ("simulate", 0),
                   ("post", 0)] + [("input", 1), ("update", 1), ("animate", 1), ("edit_pose", 1, 2),
                                   ("simulate", 1), ("post", 1)]
    lines = app.schedule.describe()
    assert [ln.split(":")[0] for ln in lines] == [f"{k}. {s}" for k, s in enumerate(STAGES, 1)]
    assert "recorder.py.before_physics physics.simulate" in lines[4]
    assert "[edit_pose: recorder.py]" in lines[3]
    assert lines[5] == "6. post: recorder.py.after_physics graph.circle_walks physics.write_back"


def test_builtins_declare_their_stages():
    app = App.load("games/hw3.yaml")
    stages = {s: [f"{i.plugin_name}.{i.function.__name__}" for i in impls] for s, impls in app.schedule.stages}
    assert stages["input"] == ["camera_control.move_camera"]
    assert stages["update"] == ["hw3.fixed_update"]
    assert stages["animate"] == ["graph.run_graphs", "animation.animate", "root_motion.move_roots"]
    assert stages["edit_pose"] == ["morphs.sample_morphs", "animation.edit_and_finish"]
    assert stages["simulate"] == ["physics.simulate"]
    assert stages["post"] == ["graph.circle_walks", "physics.write_back"]


def test_plugins_command_prints_the_scene_schedule():
    proc = engine("plugins", "games/hw3.yaml")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout.splitlines()
    start = out.index("schedule of games/hw3.yaml (each fixed step, in this order):")
    assert [ln.strip().split(":")[0] for ln in out[start + 1:start + 8]] == \
        [f"{k}. {s}" for k, s in enumerate(STAGES, 1)]
    assert "[edit_pose: hw3]" in out[start + 4]


def test_steps_get_their_arguments_by_name_in_any_order(tmp_path):
    """Most steps take (app, dt) and get them as they are; one taking (dt, app), or only
    one of them, gets each by its name."""
    (tmp_path / "args.py").write_text('''
from engine.schedule import step

LOG = []

@step("update")
def both(app, dt):
    LOG.append(("both", app.frame, dt))

@step("update")
def swapped(dt, app):
    LOG.append(("swapped", app.frame, dt))

@step("post")
def clock(dt):
    LOG.append(("clock", dt))

@step("post")
def frame_only(app):
    LOG.append(("frame", app.frame))
''')
    scene = tmp_path / "s.yaml"
    scene.write_text("name: s\nplugins: [args.py]\nsettings: {dt: 0.02}\nentities: []\n")
    app = App.load(str(scene))
    app.step()
    log = app.plugins.pm.get_plugin("args.py").LOG
    assert sorted(log, key=str) == sorted([("both", 0, 0.02), ("swapped", 0, 0.02), ("clock", 0.02), ("frame", 0)],
                                          key=str)
