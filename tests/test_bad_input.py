"""Every kind of bad input exits 2 with one `error: FILE:LINE: ...` line and leaves no
partial output behind."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import ROOT, assert_one_line_error, engine

EMPTY = str(ROOT / "games" / "empty.yaml")


def write(tmp_path: Path, name: str, text: str) -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_missing_scene(tmp_path):
    line = assert_one_line_error(engine("run", str(tmp_path / "nope.yaml"), "--no-render"))
    assert "nope.yaml: scene not found" in line


@pytest.mark.parametrize("value, needle", [
    ("!!python/object:os.system x", "could not determine a constructor for the tag"),
    ("!!binary abcde", "failed to decode base64 data"),
    ("!!timestamp nope", "'nope' is not a valid timestamp"),
    ("!!int abc", "'abc' is not a valid int"),
    ("!!float x", "'x' is not a valid float"),
    ("!!float ''", "'' is not a valid float (IndexError)"),
    ("{<<: [1]}", "bad merge key: expected a mapping for merging, but found scalar"),
])
def test_a_yaml_value_its_constructor_refuses_is_one_line(tmp_path, value, needle):
    """Found by tests/test_fuzz_loaders.py: PyYAML's message ran on to a second line."""
    f = write(tmp_path, "s.yaml", f"entities:\n  - name: a\n    transform: {{position: {value}}}\n")
    assert_one_line_error(engine("validate", f), "s.yaml:3: ", needle)


def test_yaml_syntax_error(tmp_path):
    f = write(tmp_path, "s.yaml", "entities:\n  - name: a\n    transform: {position: [0, 1\n")
    assert_one_line_error(engine("validate", f), "s.yaml:", "YAML syntax error")


@pytest.mark.parametrize(
    "text, needles",
    [
        ("entities:\n  - name: a\n    transfrom: {}\n",
         ["s.yaml:3:", "unknown component 'transfrom'", "known: camera"]),
        ("entities:\n  - name: a\n    transform:\n      position: [0, 1, 2]\n      foo: 1\n",
         ["s.yaml:5:", "unknown key 'foo'", "known: position"]),
        ("entities:\n  - name: a\n    transform:\n      position: [0, 1]\n",
         ["s.yaml:4:", "entities.a.transform.position", "3 numbers"]),
        ("settings:\n  dt: fast\n", ["s.yaml:2:", "settings.dt", "expected a number"]),
        ("settings:\n  dt: -1\n", ["s.yaml:2:", "dt must lie in"]),
        ("entities:\n  - name: a\n  - name: a\n", ["s.yaml:3:", "second entity named 'a'"]),
        ("bogus: 1\n", ["s.yaml:1:", "unknown top-level key 'bogus'"]),
        ("entities:\n  - name: a\n    shape: {kind: cone}\n", ["s.yaml:3:", "expected one of"]),
        ("entities:\n  - name: a\n    transform: {rotation: [0, 0, 0, 0]}\n",
         ["s.yaml:3:", "zero length"]),
    ],
)
def test_scene_schema_errors(tmp_path, text, needles):
    f = write(tmp_path, "s.yaml", text)
    assert_one_line_error(engine("validate", f), *needles)


def test_unknown_plugin_lists_installed(tmp_path):
    f = write(tmp_path, "s.yaml", "plugins: [not_a_plugin]\n")
    assert_one_line_error(engine("validate", f), "s.yaml:1:", "unknown plugin 'not_a_plugin'",
                          "installed:")


@pytest.mark.parametrize(
    "override, needles",
    [
        ("entities.nobody.transform.position=[1,2,3]", ["no item named 'nobody'", "names: camera"]),
        ("entities.box.transform.foo=1", ["unknown key 'foo'"]),
        ("nothing.here=1", ["the scene has no 'nothing' section"]),
        ("settings.dt", ["expected KEY=VALUE"]),
    ],
)
def test_bad_set_paths(override, needles):
    assert_one_line_error(engine("run", EMPTY, "--no-render", "--set", override), *needles)


def test_set_overrides_a_value(tmp_path):
    out = tmp_path / "d.jsonl"
    proc = engine("run", EMPTY, "--no-render", "--frames", "1", "--dump-state", str(out),
                  "--set", "entities.box.transform.position=[1.0, 2.0, 3.0]")
    assert proc.returncode == 0, proc.stderr
    import json

    state = json.loads(out.read_text().splitlines()[-1])
    assert state["entities"]["box"]["position"] == [1.0, 2.0, 3.0]


@pytest.mark.parametrize(
    "text, needles",
    [
        ("scene: games/empty.yaml\ndt: 0.016666666666666666\nwindow: [1280, 720]\nevents:\n"
         "  - {frame: 3, type: key_press}\n", ["r.yaml:5:", "needs 'key'"]),
        ("scene: games/empty.yaml\ndt: 0.016666666666666666\nwindow: [1280, 720]\nevents:\n"
         "  - {frame: 3, type: jump}\n", ["r.yaml:5:", "unknown event type 'jump'"]),
        ("scene: games/empty.yaml\nwindow: [1280, 720]\nevents: []\n", ["missing required key 'dt'"]),
        ("- just a list\n", ["r.yaml:1:", "expected a mapping"]),
        ("scene: games/empty.yaml\ndt: 0.01\nwindow: [1280, 720]\nevents: []\n",
         ["r.yaml:1:", "dt=0.01", "--dt 0.01"]),
        ("scene: games/other.yaml\ndt: 0.016666666666666666\nwindow: [1280, 720]\nevents: []\n",
         ["recorded for scene 'games/other.yaml'"]),
        # found by tests/test_fuzz_loaders.py: a zero window divided the events' scale by zero
        ("scene: games/empty.yaml\ndt: 0.016666666666666666\nwindow: [0, 720]\nevents: []\n",
         ["r.yaml:3:", "window: expected [width, height] in pixels, each 1 or more, got [0, 720]"]),
        ("scene: games/empty.yaml\ndt: 0.016666666666666666\nwindow: [1280, 1e-300]\nevents: []\n",
         ["r.yaml:3:", "got [1280, 1e-300]"]),
    ],
)
def test_bad_replays(tmp_path, text, needles):
    r = write(tmp_path, "r.yaml", text)
    dump = tmp_path / "d.jsonl"
    proc = engine("run", "games/empty.yaml", "--no-render", "--replay", r, "--dump-state", str(dump))
    assert_one_line_error(proc, *needles)
    assert not dump.exists()
    assert list(tmp_path.glob(".d.jsonl*")) == []


def test_bad_arguments_are_one_line():
    assert_one_line_error(engine("run", EMPTY, "--frames", "many"), "--frames")
    assert_one_line_error(engine("run", EMPTY, "--size", "big"), "--size")


def test_no_display_renders_offscreen_instead(tmp_path):
    """Once an error suggesting --headless; now the run goes offscreen (tests/test_offscreen.py)."""
    proc = engine("run", EMPTY, "--frames", "1", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "rendering offscreen" in proc.stderr and (tmp_path / "empty-offscreen.png").is_file()


def test_screenshot_needs_rendering(tmp_path):
    assert_one_line_error(engine("run", EMPTY, "--no-render", "--screenshot", str(tmp_path / "a.png")),
                          "--screenshot needs rendering")


PLUGIN_THAT_FAILS = """
from engine.plugins import hookimpl

@hookimpl
def fixed_update(app, dt):
    if app.frame == 3:
        raise ZeroDivisionError("boom")
"""


def test_plugin_exception_names_plugin_and_hook(tmp_path):
    write(tmp_path, "bad.py", PLUGIN_THAT_FAILS)
    scene = write(tmp_path, "s.yaml", "plugins: [bad.py]\n")
    dump = tmp_path / "d.jsonl"
    proc = engine("run", scene, "--no-render", "--frames", "10", "--dump-state", str(dump))
    assert proc.returncode == 1
    first = proc.stderr.strip().splitlines()[0]
    assert first.startswith("error: ") and "bad.py:7:" in first, first
    assert "plugin 'bad.py' raised ZeroDivisionError in hook 'fixed_update' at frame 4: boom" in first
    assert "Traceback" not in proc.stderr
    assert not dump.exists()


@pytest.mark.parametrize("scene, override, needle", [
    ("empty", "settings.seed=-1", ":5: settings: seed must be 0 or more"),  # was numpy's ValueError, a traceback
    ("empty", "settings.window=[100000,100]", "window must be two whole numbers of pixels, 16 to 16384"),
    ("empty", "settings.grid_step=0", "grid_size and grid_step must be above 0, at most 10000 steps apart"),
    ("empty", "settings.grid_step=1e-9", "at most 10000 steps apart"),
    ("chain", "chain.links=200000000", ":9: chain: links must be 1 to 10000"),  # was a hang building them
    ("crowd", "crowd.area=[1e308,1e308]", "area must be two sizes from the gap (0.6 m) to 1e+06 m"),  # OverflowError
    ("crowd", "crowd.area=[30,1e-320]", "area must be two sizes from the gap (0.6 m) to 1e+06 m"),  # OverflowError
    ("crowd", "crowd.count=1000000", "count must be 1 to 100000"),
    ("crowd", "crowd.seed=-1", "seed must be 0 or more"),  # was numpy's ValueError inside the plugin
    ("boxes", "entities.pill.shape.radius=1e308", "shape dimensions must lie in [1e-06, 1e+06] m"),  # OverflowError
    ("chain", "chain.radius=1e-320", "shape dimensions must lie in [1e-06, 1e+06] m"),  # ZeroDivisionError
])
def test_scene_values_past_their_limits_are_one_line(scene, override, needle):
    """Found while fuzzing scene values: each was a traceback, a plugin's exception or a hang."""
    assert_one_line_error(engine("validate", f"games/{scene}.yaml", "--set", override, timeout=60),
                          f"games/{scene}.yaml:", needle)
