"""`engine new NAME` writes a plugin project that runs and tests with no set-up; the scene
tests in it are collected through engine's pytest11 entry point (no conftest)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import assert_one_line_error, engine


def pytest_in(folder: Path, *args: str) -> subprocess.CompletedProcess:
    """`python -m pytest` as a user runs it there: no PYTHONPATH, no conftest of ours."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTEST_ADDOPTS")}
    env.pop("DISPLAY", None)
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *args],
                          cwd=folder, env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    parent = tmp_path_factory.mktemp("new")
    proc = engine("new", "spinner", cwd=parent)
    assert proc.returncode == 0, proc.stderr
    assert "wrote spinner/" in proc.stdout
    assert "install: pip install -e spinner" in proc.stdout
    return parent / "spinner"


def test_files_written(project):
    names = sorted(str(p.relative_to(project)) for p in project.rglob("*") if p.is_file())
    assert names == ["pyproject.toml", "pytest.ini", "replays/space.yaml", "spinner.py", "spinner.yaml",
                     "tests/scenes/spinner.yaml"]
    assert "class Spinner:" in (project / "spinner.py").read_text()
    import tomllib

    meta = tomllib.loads((project / "pyproject.toml").read_text())
    assert meta["project"]["name"] == "spinner"
    assert meta["project"]["entry-points"]["engine.plugins"] == {"spinner": "spinner"}
    assert meta["tool"]["setuptools"]["py-modules"] == ["spinner"]


def _pip_install_editable(project: Path, prefix: Path) -> Path:
    """`pip install -e PROJECT` for real, into a prefix of its own (so this venv stays as it
    was); its site-packages folder. Offline, pip builds from its cache or this venv's setuptools."""
    base = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--prefix", str(prefix), "-e", str(project)]
    tries = [base, base + ["--no-build-isolation"]]
    errors = []
    for cmd in tries:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        if proc.returncode == 0:
            found = list(prefix.glob("lib/python*/site-packages"))
            assert len(found) == 1, found
            return found[0]
        errors.append(proc.stderr.strip().splitlines()[-1:] or ["?"])
    pytest.skip(f"pip cannot build the project here (no setuptools reachable): {errors}")


def test_pip_install_e_registers_it_by_name(project, tmp_path):
    """The written pyproject.toml makes `pip install -e spinner` work at once: `engine
    plugins` lists it as an entry point, and a scene elsewhere names it by name."""
    site_dir = _pip_install_editable(project, tmp_path / "prefix")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "s.yaml").write_text("plugins: [spinner]\nentities:\n  - name: box\n"
                                      "    transform: {}\n    spinner: {rate: 2.0}\n")
    # the prefix is a site folder (its .pth file runs, as in any venv), engine's own too
    code = ("import site, sys; site.addsitedir(sys.argv[1]); from engine.cli import main; "
            "sys.exit(main(sys.argv[2:]))")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}

    def engine_there(*args):
        return subprocess.run([sys.executable, "-c", code, str(site_dir), *args], cwd=elsewhere, env=env,
                              capture_output=True, text=True, timeout=120)

    listed = engine_there("plugins")
    assert listed.returncode == 0, listed.stderr
    line = next(x for x in listed.stdout.splitlines() if x.startswith("spinner "))
    assert line.startswith("spinner (entry point): ") and "fixed_update" in line and "dump_entity" in line
    out = elsewhere / "d.jsonl"
    run = engine_there("run", "s.yaml", "--no-render", "--frames", "30", "--dump-state", str(out))
    assert run.returncode == 0, run.stderr
    import json

    last = json.loads(out.read_text().splitlines()[-1])
    assert abs(last["entities"]["box"]["spinner"]["angle"] - 2.0 * 30 / 60) < 1e-12  # rate 2 rad/s, 0.5 s
    # without the install, the name is unknown: the entry point is what made it known
    plain = subprocess.run([sys.executable, "-m", "engine.cli", "validate", "s.yaml"], cwd=elsewhere, env=env,
                           capture_output=True, text=True, timeout=120)
    assert_one_line_error(plain, "unknown plugin 'spinner'")


def test_the_scene_runs(project, tmp_path):
    proc = engine("run", "spinner.yaml", cwd=project)  # no display here: offscreen, a screenshot
    assert proc.returncode == 0, proc.stderr
    assert "rendering offscreen" in proc.stderr
    assert (project / "spinner-offscreen.png").is_file()
    (project / "spinner-offscreen.png").unlink()
    assert engine("validate", "spinner.yaml", cwd=project).stdout.startswith("ok: spinner.yaml: 2 entities")


def test_its_scene_test_passes_and_can_fail(project):
    proc = pytest_in(project)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "1 passed" in proc.stdout
    # paths resolve against pytest's rootdir (the folder with pytest.ini), from anywhere in it
    proc = pytest_in(project / "tests", "scenes/spinner.yaml")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    # the test asserts what the key press does: a plugin that ignores the key fails it
    plugin = project / "spinner.py"
    text = plugin.read_text()
    plugin.write_text(text.replace("turn.rate = -turn.rate", "pass"))
    try:
        proc = pytest_in(project)
        assert proc.returncode == 1
        assert "entities.box.spinner.rate = 1.0: expected -1.0" in proc.stdout
    finally:
        plugin.write_text(text)


def test_a_plugin_mistake_fails_its_scene_test_in_one_line(project):
    """Under pytest too, a misspelt hook is the one error line `engine run` prints."""
    plugin = project / "spinner.py"
    text = plugin.read_text()
    plugin.write_text(text.replace("def fixed_update(", "def fixed_updat(", 1))
    try:
        proc = pytest_in(project)
        assert proc.returncode == 1
        assert "matches no hook (did you mean 'fixed_update'?)" in proc.stdout
        assert "Traceback" not in proc.stdout and "plugin_checks.py" not in proc.stdout
    finally:
        plugin.write_text(text)


def test_a_plain_project_collects_scene_tests_without_conftest(tmp_path, root):
    (tmp_path / "tests" / "scenes").mkdir(parents=True)
    (tmp_path / "games").mkdir()
    (tmp_path / "games" / "one.yaml").write_text(
        "entities:\n  - name: box\n    transform: {position: [0, 2, 0]}\n")
    (tmp_path / "tests" / "scenes" / "box.yaml").write_text(
        "scene: games/one.yaml\nframes: 3\nexpect:\n  - {at: all, value: entities.box.position.1, approx: 2.0}\n")
    (tmp_path / "scenes").mkdir()  # not under tests/: engine's plugin leaves it alone
    (tmp_path / "scenes" / "other.yaml").write_text("not: a scene test\n")
    proc = pytest_in(tmp_path, ".")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "1 passed" in proc.stdout


@pytest.mark.parametrize("name, needle", [
    ("2fast", "'2fast' is not a valid plugin name"),
    ("my-plugin", "'my-plugin' is not a valid plugin name"),
    ("class", "'class' is not a valid plugin name"),
    ("json", "'json' is the name of an installed Python module"),
])
def test_bad_names(tmp_path, name, needle):
    assert_one_line_error(engine("new", name, cwd=tmp_path), needle)
    assert list(tmp_path.iterdir()) == []


def test_existing_folder(tmp_path):
    (tmp_path / "taken").mkdir()
    assert_one_line_error(engine("new", "taken", cwd=tmp_path), "taken: 'taken' exists already")
    assert list((tmp_path / "taken").iterdir()) == []
