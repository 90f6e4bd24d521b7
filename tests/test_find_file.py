"""A jobs file's scene paths and a scene's model paths resolve by one rule (beside the
file, then the working folder, then the engine's project folder), and a missing one is an
error line saying where it looked."""

from __future__ import annotations

import shutil
from pathlib import Path

from helpers import ROOT, assert_one_line_error, engine

from engine.animation.character import resolve_asset
from engine.batch.jobs import load_jobs_file
from engine.core import find_file

GUY = ROOT / "assets" / "lowpoly_guy.glb"


def _layout(tmp_path: Path) -> tuple[Path, Path]:
    """files/ holds the jobs file and a scene; work/ (the working folder) a scene and a model."""
    files, work = tmp_path / "files", tmp_path / "work"
    files.mkdir()
    work.mkdir()
    (files / "beside.yaml").write_text("entities: []\n")
    (work / "here.yaml").write_text("entities: []\n")
    shutil.copy(GUY, work / "guy.glb")
    return files, work


def test_the_rule_in_order(tmp_path, monkeypatch):
    files, work = _layout(tmp_path)
    monkeypatch.chdir(work)
    beside = files / "jobs.yaml"
    assert find_file.search_folders(beside) == [files.resolve(), work.resolve(), ROOT]
    assert find_file.find("beside.yaml", beside) == files.resolve() / "beside.yaml"
    assert find_file.find("here.yaml", beside) == work.resolve() / "here.yaml"
    assert find_file.find("games/empty.yaml", beside) == ROOT / "games" / "empty.yaml"
    assert find_file.find("nowhere.yaml", beside) == files.resolve() / "nowhere.yaml"
    (work / "beside.yaml").write_text("entities: []\n")  # the file's own folder comes first
    assert find_file.find("beside.yaml", beside) == files.resolve() / "beside.yaml"
    assert find_file.not_found("scene", "x.yaml", beside) == (
        f"scene 'x.yaml' not found (looked in {files.resolve()}, {work.resolve()}, {ROOT})")


def test_jobs_and_models_resolve_alike(tmp_path, monkeypatch):
    files, work = _layout(tmp_path)
    monkeypatch.chdir(work)
    jobs_file = files / "jobs.yaml"
    jobs_file.write_text("jobs:\n  - {scene: beside.yaml}\n  - {scene: here.yaml}\n"
                         "  - {scene: games/empty.yaml, replay: tests/replays/empty_orbit.yaml}\n"
                         "  - {scene: nowhere.yaml}\n  - {scene: here.yaml, replay: gone.yaml}\n")
    jobs = load_jobs_file(str(jobs_file))
    for job in jobs:  # the one rule: where a scene's model path would be found
        assert Path(job.scene_path) == resolve_asset(job.scene, str(jobs_file))
    assert [j.error is None for j in jobs] == [True, True, True, False, False]
    assert jobs[2].replay == str(ROOT / "tests" / "replays" / "empty_orbit.yaml")
    looked = f"(looked in {files.resolve()}, {work.resolve()}, {ROOT})"
    assert jobs[3].error == f"{jobs_file}:5: scene 'nowhere.yaml' not found {looked}"
    assert jobs[4].error == f"{jobs_file}:6: replay 'gone.yaml' not found {looked}"


def test_a_scene_finds_its_model_in_the_working_folder_and_names_the_missing(tmp_path):
    files, work = _layout(tmp_path)
    scene = files / "s.yaml"
    scene.write_text("entities:\n  - name: guy\n    character: {model: guy.glb}\n")
    proc = engine("validate", str(scene), cwd=work)  # guy.glb is in the working folder only
    assert proc.returncode == 0, proc.stderr
    proc = engine("validate", str(scene), cwd=files)
    assert_one_line_error(proc, f"{scene}:3: character: model 'guy.glb' not found (looked in {files.resolve()}, "
                          f"{ROOT})")
