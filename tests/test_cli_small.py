"""Smaller command-line contracts: `engine plugins SCENE` lists the scene's own plugins,
`engine plot --replay` runs to the replay's end, and key names in scenes and replays are
pyglet's (a lower-case or misspelt key is an error, never a key that silently never matches)."""

from __future__ import annotations

import pytest
from helpers import ROOT, assert_one_line_error, engine, python

from engine.keys import check_key, key_names


def test_plugins_lists_the_scenes_own(tmp_path):
    (tmp_path / "mine.py").write_text("from engine.plugins import hookimpl\n\n\n"
                                      "@hookimpl\ndef fixed_update(app, dt):\n    pass\n\n\n"
                                      "@hookimpl\ndef shutdown(app):\n    pass\n")
    (tmp_path / "s.yaml").write_text("plugins: [mine.py, hw1]\n")
    proc = engine("plugins", "s.yaml", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert "mine.py (scene s.yaml): fixed_update, shutdown" in lines
    assert any(line.startswith("hw1 (entry point): ") for line in lines)
    assert any(line.startswith("core (builtin): ") and "register_components" in line for line in lines)
    assert "schedule of s.yaml (each fixed step, in this order):" in lines
    assert "  2. update: mine.py.fixed_update" in lines
    assert "mine.py" not in engine("plugins", cwd=tmp_path).stdout


def test_plugins_with_a_broken_scene_is_one_line(tmp_path):
    (tmp_path / "s.yaml").write_text("plugins: [nowhere.py]\n")
    assert_one_line_error(engine("plugins", "s.yaml", cwd=tmp_path), "s.yaml:1:", "plugin file 'nowhere.py' not found")


def test_plot_with_a_replay_runs_to_its_end(tmp_path):
    from engine.run.app import App

    dt = App.load(str(ROOT / "games" / "pendulum.yaml")).dt
    replay = tmp_path / "r.yaml"
    replay.write_text(f"scene: games/pendulum.yaml\ndt: {dt!r}\nwindow: [1280, 720]\nevents:\n"
                      "  - {frame: 3, type: key_press, key: W}\n  - {frame: 44, type: key_release, key: W}\n")
    proc = engine("plot", "games/pendulum.yaml", str(tmp_path / "p.png"), "--replay", str(replay))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith("(45 steps)")  # frames 0..44: up to the last event
    proc = engine("plot", "games/pendulum.yaml", str(tmp_path / "p.png"), "--replay", str(replay), "--seconds", "0.5")
    assert proc.stdout.strip().endswith(f"({round(0.5 / dt)} steps)")  # --seconds still wins


@pytest.mark.parametrize("name", ["SPACE", "W", "1", "F1", "LSHIFT", "ESCAPE", "LEFT"])
def test_key_names_are_pyglets(name):
    assert check_key(name) == name
    assert name in key_names()


@pytest.mark.parametrize("name, hint", [("space", "key names are upper case: 'SPACE'"),
                                        ("k", "key names are upper case: 'K'"),
                                        ("SPCAE", "did you mean 'SPACE'"),
                                        ("_1", "did you mean")])
def test_bad_key_names(name, hint):
    with pytest.raises(ValueError, match=f"unknown key name '{name}'.*{hint}"):
        check_key(name)


def test_key_name_checked_in_a_scene(tmp_path):
    (tmp_path / "s.yaml").write_text("picking:\n  key: k\n")
    assert_one_line_error(engine("validate", "s.yaml", cwd=tmp_path), "s.yaml:2:", "picking: key: unknown key name 'k'",
                          "'K'")


def test_key_name_checked_in_a_replay(tmp_path):
    (tmp_path / "r.yaml").write_text("scene: games/empty.yaml\ndt: 0.016666666666666666\nwindow: [1280, 720]\n"
                                     "events:\n  - {frame: 1, type: key_press, key: W}\n"
                                     "  - {frame: 2, type: key_press, key: w}\n")
    assert_one_line_error(engine("run", "games/empty.yaml", "--no-render", "--replay", str(tmp_path / "r.yaml")),
                          "r.yaml:6:", "events.1.key: unknown key name 'w'")


def test_importing_the_key_table_opens_no_window_system():

    code = "import sys; from engine.keys import key_names; key_names(); print('pyglet.window' in sys.modules)"
    out = python(code)
    assert out.stdout.strip() == "False", out.stderr


@pytest.mark.parametrize("where", ["before", "after"])
def test_global_options_go_before_or_after_the_command(where):
    """`engine --log-level debug run SCENE` and `engine run SCENE --log-level debug` are one."""
    from engine.cli import COMMANDS, build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert list(sub.choices) == list(COMMANDS)
    for name, parser in sub.choices.items():  # every command takes them after it
        assert any("--log-level" in a.option_strings for a in parser._actions), name
    p = build_parser()
    argv = (["--log-level", "debug", "validate", "games/empty.yaml"] if where == "before"
            else ["validate", "games/empty.yaml", "--log-level", "debug"])
    assert p.parse_args(argv).log_level == "debug"
    assert p.parse_args(["validate", "games/empty.yaml"]).log_level == "warning"  # the default stands
    # after the command wins over before it (the nearer one)
    assert p.parse_args(["--log-level", "error", "validate", "x.yaml", "--log-level", "info"]).log_level == "info"


def test_global_option_after_the_command_reaches_the_run(tmp_path):
    """The level given after the command is the one the run logs at."""
    (tmp_path / "talk.py").write_text("from engine.plugins import hookimpl\nfrom engine.core.system import log\n\n\n"
                                      "@hookimpl\ndef scene_loaded(app):\n    log.debug('talk: loaded')\n")
    (tmp_path / "s.yaml").write_text("plugins: [talk.py]\n")
    quiet = engine("run", "s.yaml", "--no-render", "--frames", "1", cwd=tmp_path)
    loud = engine("run", "s.yaml", "--no-render", "--frames", "1", "--log-level", "debug", cwd=tmp_path)
    assert quiet.returncode == loud.returncode == 0, (quiet.stderr, loud.stderr)
    assert "talk: loaded" not in quiet.stderr and "talk: loaded" in loud.stderr
    assert_one_line_error(engine("run", "s.yaml", "--log-level", "loud", cwd=tmp_path),
                          "argument --log-level: invalid choice: 'loud'", "(see 'engine run --help')")
