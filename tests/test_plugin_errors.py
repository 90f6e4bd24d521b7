"""Plugin mistakes are one `error: FILE:LINE: ...` line and exit 2 (with the traceback only
under --log-level debug); non-finite state stops a run at the step it appears (exit 1)."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest
from helpers import assert_one_line_error, engine

HEADER = "from engine.plugins import hookimpl\n\n\n"


def plugin_scene(tmp_path: Path, plugins: dict[str, str], entities: str = "") -> str:
    """Write plugin files and a scene naming them, in order; return the scene's path."""
    for name, body in plugins.items():
        (tmp_path / name).write_text(textwrap.dedent(body))
    scene = tmp_path / "s.yaml"
    scene.write_text(f"plugins: [{', '.join(plugins)}]\n" + textwrap.dedent(entities))
    return str(scene)


@pytest.mark.parametrize("command", ["validate", "run"])
def test_misspelled_hook_suggests_the_closest(tmp_path, command):
    s = plugin_scene(tmp_path, {"typo.py": HEADER + "@hookimpl\ndef fixed_updat(app, dt):\n    pass\n"})
    args = [command, s] + (["--no-render"] if command == "run" else [])
    line = assert_one_line_error(engine(*args, cwd=tmp_path),
                                 "typo.py:5:", "'fixed_updat' matches no hook", "did you mean 'fixed_update'?")
    assert line.startswith("error: typo.py:5: plugin 'typo.py'")  # the def line, below @hookimpl


def test_hook_name_far_from_any_lists_the_hooks(tmp_path):
    s = plugin_scene(tmp_path, {"far.py": HEADER + "@hookimpl\ndef zzzz(app):\n    pass\n"})
    assert_one_line_error(engine("validate", s, cwd=tmp_path), "far.py:5:", "'zzzz' matches no hook",
                          "hooks: register_components, scene_loaded")


def test_hook_named_right_but_not_marked(tmp_path):
    s = plugin_scene(tmp_path, {"plain.py": "def fixed_update(app, dt):\n    pass\n"})
    assert_one_line_error(engine("validate", s, cwd=tmp_path), "plain.py:1:", "not marked @hookimpl")


def test_hook_argument_the_hook_does_not_pass(tmp_path):
    s = plugin_scene(tmp_path, {"arg.py": HEADER + "@hookimpl\ndef fixed_update(app, delta):\n    pass\n"})
    assert_one_line_error(engine("validate", s, cwd=tmp_path), "arg.py:5:", "takes 'delta'",
                          "it passes: app, dt")


def test_syntax_error_in_a_plugin(tmp_path):
    s = plugin_scene(tmp_path, {"syn.py": "x = 1\ny = (\n"})
    proc = engine("run", s, "--no-render", cwd=tmp_path)
    assert_one_line_error(proc, "syn.py:2:", "plugin 'syn.py' cannot be imported: SyntaxError")
    debug = engine("--log-level", "debug", "validate", s, cwd=tmp_path)
    assert debug.returncode == 2
    assert debug.stderr.startswith("error: syn.py:2:")
    assert "Traceback" in debug.stderr


def test_missing_module_in_a_plugin(tmp_path):
    s = plugin_scene(tmp_path, {"miss.py": "import math\nimport not_a_module_anywhere\n"})
    assert_one_line_error(engine("validate", s, cwd=tmp_path), "miss.py:2:",
                          "ModuleNotFoundError: No module named 'not_a_module_anywhere'")


def test_failing_import_of_a_module_plugin(tmp_path):
    (tmp_path / "mypkg").mkdir()
    (tmp_path / "mypkg" / "__init__.py").write_text("")
    (tmp_path / "mypkg" / "broken.py").write_text("import os\nraise RuntimeError('no config')\n")
    (tmp_path / "s.yaml").write_text("plugins: [mypkg.broken]\n")
    proc = engine("validate", "s.yaml", cwd=tmp_path)  # found through the working folder
    assert_one_line_error(proc, "mypkg/broken.py:2:", "plugin 'mypkg.broken' cannot be imported",
                          "RuntimeError: no config")


DUP = """\
    from dataclasses import dataclass

    from engine.plugins import hookimpl


    @dataclass
    class {cls}:
        x: float = 0.0


    @hookimpl
    def register_components(registry):
        registry.{kind}("thing", {cls})
"""


@pytest.mark.parametrize("kind, what", [("component", "component"), ("section", "scene section")])
def test_name_registered_twice_names_both_plugins(tmp_path, kind, what):
    s = plugin_scene(tmp_path, {"first.py": DUP.format(cls="A", kind=kind),
                                "second.py": DUP.format(cls="B", kind=kind)})
    assert_one_line_error(engine("validate", s, cwd=tmp_path), "second.py:13:",
                          f"{what} 'thing' is registered twice: by plugin 'first.py' and by plugin 'second.py'")


def test_builtin_name_taken_by_a_plugin(tmp_path):
    s = plugin_scene(tmp_path, {"mine.py": DUP.format(cls="A", kind="component").replace('"thing"', '"transform"')})
    assert_one_line_error(engine("validate", s, cwd=tmp_path),
                          "component 'transform' is registered twice: by plugin 'core' and by plugin 'mine.py'")


NAN_AT_5 = HEADER + """\
import math

from engine.components import Transform


@hookimpl
def fixed_update(app, dt):
    if app.frame == 5:
        app.world.get(app.world.by_name("box"), Transform).position[1] = math.{value}
"""
BOX = "entities:\n  - name: box\n    transform: {position: [0, 1, 0]}\n"


@pytest.mark.parametrize("value", ["nan", "inf"])
@pytest.mark.parametrize("dump", [False, True])
def test_non_finite_position_stops_at_its_step(tmp_path, value, dump):
    s = plugin_scene(tmp_path, {"bad.py": NAN_AT_5.format(value=value)}, BOX)
    out = tmp_path / "d.jsonl"
    args = ["run", s, "--no-render", "--frames", "20"] + (["--dump-state", str(out)] if dump else [])
    line = assert_one_line_error(engine(*args, cwd=tmp_path), "frame 6:", "entity 'box'",
                                 "transform.position", value, "plugins that ran: 'bad.py'", code=1)
    assert line.startswith("error: s.yaml: frame 6:") or "s.yaml: frame 6:" in line
    assert not out.exists()  # outputs are complete or absent


def test_a_list_where_an_array_belongs_names_plugin_and_field(tmp_path):
    body = HEADER + """\
from engine.components import Transform


@hookimpl
def fixed_update(app, dt):
    if app.frame == 2:
        app.world.get(app.world.by_name("box"), Transform).rotation = [0, 0, 0, 1]
"""
    s = plugin_scene(tmp_path, {"lister.py": body}, BOX)
    assert_one_line_error(engine("run", s, "--no-render", cwd=tmp_path), "frame 3:", "entity 'box'",
                          "transform.rotation holds a list of 4", "numpy array of 4", "'lister.py'", code=1)


def test_non_finite_in_a_plugin_component_field(tmp_path):
    body = HEADER + """\
from dataclasses import dataclass


@dataclass
class Heat:
    level: float = 1.0


@hookimpl
def register_components(registry):
    registry.component("heat", Heat)


@hookimpl
def fixed_update(app, dt):
    for _, h in app.world.query(Heat):
        h.level *= 1e200
"""
    s = plugin_scene(tmp_path, {"heat.py": body}, "entities:\n  - name: stove\n    heat: {level: 1.0}\n")
    # 1e200 squared overflows to inf in the step that takes it past 1.8e308: frame 2
    assert_one_line_error(engine("run", s, "--no-render", cwd=tmp_path), "frame 2:", "entity 'stove'",
                          "heat.level is inf", code=1)


def test_non_finite_metric_is_named(tmp_path):
    body = HEADER + """\
@hookimpl
def dump_metrics(app):
    return {"fine": 1.0, "ratio": 0.0 if app.frame < 3 else float("nan")}
"""
    s = plugin_scene(tmp_path, {"metric.py": body}, BOX)
    out = tmp_path / "d.jsonl"
    assert_one_line_error(engine("run", s, "--no-render", "--dump-state", str(out), cwd=tmp_path),
                          "frame 3:", "metric 'ratio' is nan", code=1)
    assert not out.exists()
    ok = engine("run", s, "--no-render", "--frames", "2", "--dump-state", str(out), cwd=tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert [json.loads(x)["metrics"]["ratio"] for x in out.read_text().splitlines()] == [0.0, 0.0]


def test_overflowing_sum_of_finite_values_is_not_an_error(tmp_path):
    """Two finite fields whose sum overflows: the fast pass searches and lets the run go on."""
    body = HEADER + """\
import numpy as np

from engine.components import Transform


@hookimpl
def fixed_update(app, dt):
    tr = app.world.get(app.world.by_name("box"), Transform)
    tr.position[:] = [1.5e308, 1.5e308, 0.0]
"""
    s = plugin_scene(tmp_path, {"big.py": body}, BOX)
    proc = engine("run", s, "--no-render", "--frames", "3", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr


def test_argument_errors_name_the_right_command():
    proc = engine("run")
    line = assert_one_line_error(proc, "(see 'engine run --help')")
    assert "engine engine" not in line
    assert_one_line_error(engine("frobnicate"), "(see 'engine --help')")


@pytest.mark.parametrize("returned, needle", [
    ("{'tags': {'a', 'b'}}", "plugin 'dumper.py' returned set for 'tags' from dump_entity for entity 'box'"),
    ("['not', 'a', 'dict']", "plugin 'dumper.py' returned list from dump_entity for entity 'box', not a dict"),
])
def test_a_dump_value_json_cannot_hold_names_plugin_and_field(tmp_path, returned, needle):
    body = HEADER + f"@hookimpl\ndef dump_entity(app, entity, name):\n    return {returned}\n"
    s = plugin_scene(tmp_path, {"dumper.py": body}, BOX)
    out = tmp_path / "d.jsonl"
    assert_one_line_error(engine("run", s, "--no-render", "--dump-state", str(out), cwd=tmp_path),
                          "frame 1:", needle, code=1)
    assert not out.exists()


BOOM = HEADER + "@hookimpl\ndef fixed_update(app, dt):\n    if app.frame == 6:\n        raise RuntimeError('boom')\n"


def test_a_hook_exception_names_the_frame(tmp_path):
    """Frame N is the N-th step, as `--frames` and `--dump-state` count: the 7th step
    raises, so `--frames 6` runs clean and its dump ends at frame 6."""
    s = plugin_scene(tmp_path, {"boom.py": BOOM}, BOX)
    proc = engine("run", s, "--no-render", "--frames", "10", cwd=tmp_path)
    assert proc.returncode == 1
    first, hint = proc.stderr.strip().splitlines()
    assert first == "error: boom.py:7: plugin 'boom.py' raised RuntimeError in hook 'fixed_update' at frame 7: boom"
    assert hint == "(run with --log-level debug for the traceback)"
    out = tmp_path / "d.jsonl"
    assert engine("run", s, "--no-render", "--frames", "6", "--dump-state", str(out), cwd=tmp_path).returncode == 0
    assert json.loads(out.read_text().splitlines()[-1])["frame"] == 6


def test_the_hint_works_as_written_after_the_command(tmp_path):
    """`engine run SCENE --log-level debug`, as the hint says, prints the traceback."""
    s = plugin_scene(tmp_path, {"boom.py": BOOM}, BOX)
    proc = engine("run", s, "--no-render", "--frames", "10", "--log-level", "debug", cwd=tmp_path)
    assert proc.returncode == 1
    assert proc.stderr.startswith("error: boom.py:7: plugin 'boom.py' raised RuntimeError")
    assert "Traceback" in proc.stderr and "raise RuntimeError('boom')" in proc.stderr
    assert "(run with --log-level debug" not in proc.stderr


@pytest.mark.parametrize("hook, needle", [
    ("scene_loaded(app)", "in hook 'scene_loaded' at frame 0: boom"),
    ("dump_entity(app, entity, name)", "in hook 'dump_entity' at frame 1, entity 'box': boom"),
    ("dump_metrics(app)", "in hook 'dump_metrics' at frame 1: boom"),
])
def test_a_hook_exception_names_frame_and_entity(tmp_path, hook, needle):
    body = HEADER + f"@hookimpl\ndef {hook}:\n    raise ValueError('boom')\n"
    s = plugin_scene(tmp_path, {"fails.py": body}, BOX)
    proc = engine("run", s, "--no-render", "--frames", "3", "--dump-state", str(tmp_path / "d.jsonl"), cwd=tmp_path)
    assert proc.returncode == 1
    first = proc.stderr.strip().splitlines()[0]
    assert first.startswith("error: fails.py:6: plugin 'fails.py' raised ValueError"), first
    assert needle in first, first
