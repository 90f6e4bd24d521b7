"""Jobs files and scene-test folders, read into a flat list of `Job`s in file order.

    sweep:                          # optional: one scene x the cartesian product of values
      scene: games/pendulum.yaml
      seconds: 3
      set: {physics.substeps: [1, 2, 4], physics.integrator: [rattle, rk4]}
    jobs:                           # optional: any number of single runs
      - {name: chain50, scene: games/chain.yaml, seconds: 2, set: ["chain.links=50"]}

Paths (scene, replay) in a jobs file resolve as a scene's model paths do
(engine/core/find_file.py: beside the jobs file, then the working folder, then the engine's
project folder); a missing one fails its jobs with a line saying where it looked, and the
other jobs run. Scene-test files resolve theirs against the project root above them (the
folder holding pyproject.toml, pytest.ini, tox.ini or setup.cfg), as pytest does with its
rootdir.
"""

from __future__ import annotations

import glob
import itertools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from engine.core import find_file
from engine.core.schema import build
from engine.errors import EngineError
from engine.run.scenetest import Expect, SceneTest
from engine.scene import yaml_lines

ROOT_MARKERS = ("pyproject.toml", "pytest.ini", "tox.ini", "setup.cfg")


@dataclass
class JobSpec:
    """One run as a jobs file writes it."""

    scene: str
    name: str | None = None
    seconds: float | None = None
    frames: int | None = None
    set: list[str] = field(default_factory=list)
    replay: str | None = None
    dt: float | None = None
    expect: list[Expect] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.seconds is not None and self.frames is not None:
            raise ValueError("seconds and frames: give one, not both")
        if self.seconds is not None and self.seconds <= 0:
            raise ValueError("seconds must be above 0")
        if self.frames is not None and self.frames < 0:
            raise ValueError("frames must be 0 or more")


@dataclass
class SweepSpec:
    """One scene run for every combination of the `set` values (last key fastest)."""

    scene: str
    set: dict[str, Any] = field(default_factory=dict)
    seconds: float | None = None
    frames: int | None = None
    replay: str | None = None
    dt: float | None = None
    expect: list[Expect] = field(default_factory=list)


@dataclass
class JobsFile:
    sweep: SweepSpec | None = None
    jobs: list[JobSpec] = field(default_factory=list)


@dataclass
class Job:
    """A run ready to go: absolute paths for the worker, the scene as the user wrote it
    for the results. Plain data, so it pickles to any process or Ray worker."""

    index: int
    scene: str                       # as written, for the results line
    scene_path: str                  # resolved
    name: str | None = None
    set: list[str] = field(default_factory=list)
    seconds: float | None = None
    frames: int | None = None
    replay: str | None = None        # resolved
    dt: float | None = None
    expect: list[dict] = field(default_factory=list)   # Expect fields, for the worker
    source: str | None = None        # the scene-test file a job came from
    error: str | None = None         # set when the job could not even be read
    needs_length: bool = False       # scene tests: frames or a replay, no default length


def yaml_value(value: Any) -> str:
    """A value as `--set` parses it back (YAML flow style)."""
    text = yaml.safe_dump(value, default_flow_style=True, width=1 << 20).strip()
    return text[:-4].strip() if text.endswith("\n...") else text


def _expect_dicts(expect: list[Expect]) -> list[dict]:
    return [{k: v for k, v in vars(e).items()} for e in expect]


def _resolve(base: Path, path: str | None) -> str | None:
    if path is None:
        return None
    p = Path(path)
    return str(p if p.is_absolute() else (base / p).resolve())


def _locate(path: str, lines, keys: tuple, scene: str, replay: str | None) -> tuple[str, str | None, str | None]:
    """The scene and replay a jobs-file entry names, found by find_file's rule, and the
    error line for the first that is missing (its jobs fail; the others still run)."""
    found = {"scene": find_file.find(scene, path), "replay": replay and find_file.find(replay, path)}
    error = None
    for key, name in (("scene", scene), ("replay", replay)):
        if name is not None and not found[key].exists():
            error = str(lines.error(keys + (key,), find_file.not_found(key, name, path)))
            break
    return str(found["scene"]), found["replay"] and str(found["replay"]), error


def load_jobs_file(path: str) -> list[Job]:
    """Every job of a jobs file: the sweep's combinations first, then `jobs` in order."""
    data, lines = yaml_lines.load_file(path, "jobs file")
    if data is None:
        raise EngineError("the jobs file is empty (give a sweep, jobs, or both)", path)
    spec = build(JobsFile, data, (), lines)
    jobs: list[Job] = []
    if spec.sweep is not None:
        s = spec.sweep
        keys = list(s.set)
        for key in keys:
            if not key or "=" in key:
                raise lines.error(("sweep", "set", key), f"sweep.set: '{key}' is not a dotted path")
        choices = [v if isinstance(v, list) else [v] for v in s.set.values()]
        for i, key in enumerate(keys):
            if not choices[i]:
                raise lines.error(("sweep", "set", key), f"sweep.set.{key}: no values to sweep")
        scene, replay, error = _locate(path, lines, ("sweep",), s.scene, s.replay)
        for combo in itertools.product(*choices):
            sets = [f"{k}={yaml_value(v)}" for k, v in zip(keys, combo, strict=True)]
            jobs.append(Job(len(jobs), s.scene, scene, None, sets, s.seconds, s.frames,
                            replay, s.dt, _expect_dicts(s.expect), error=error))
    for i, j in enumerate(spec.jobs):
        scene, replay, error = _locate(path, lines, ("jobs", i), j.scene, j.replay)
        jobs.append(Job(len(jobs), j.scene, scene, j.name, list(j.set), j.seconds, j.frames,
                        replay, j.dt, _expect_dicts(j.expect), error=error))
    if not jobs:
        raise EngineError("the jobs file has no jobs (give a sweep, jobs, or both)", path)
    return jobs


def project_root(start: Path) -> Path:
    """The nearest folder at or above `start` with a project marker, else `start`."""
    start = start.resolve()
    for folder in (start, *start.parents):
        if any((folder / m).exists() for m in ROOT_MARKERS):
            return folder
    return start


def scene_test_files(target: str) -> list[Path]:
    """The scene-test files a folder (its *.yaml, recursively) or a glob names, sorted."""
    p = Path(target)
    if p.is_dir():
        files = sorted(f for f in p.rglob("*.yaml") if f.is_file())
    else:
        files = sorted(Path(f) for f in glob.glob(target, recursive=True) if Path(f).is_file())
    if not files:
        raise EngineError("no scene-test files (*.yaml) found", target)
    return files


def load_scene_tests(target: str) -> list[Job]:
    """One job a scene-test file; paths resolve against the project root above the file."""
    jobs = []
    for f in scene_test_files(target):
        try:
            data, lines = yaml_lines.load_file(f, "scene test")
            spec = build(SceneTest, data, (), lines)
        except EngineError as exc:  # a broken test file fails as a job, the others still run
            jobs.append(Job(len(jobs), str(f), str(f), f.stem, source=str(f), error=str(exc)))
            continue
        root = project_root(f.parent)
        jobs.append(Job(len(jobs), spec.scene, _resolve(root, spec.scene), f.stem, list(spec.set), None,
                        spec.frames, _resolve(root, spec.replay), spec.dt, _expect_dicts(spec.expect),
                        source=str(f), needs_length=True))
    return jobs


def is_scene_tests(target: str) -> bool:
    """A folder or a glob means scene tests; a single file is a jobs file."""
    p = Path(target)
    return p.is_dir() or any(ch in target for ch in "*?[")
