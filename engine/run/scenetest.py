"""Scene tests: YAML files that name a scene, an optional replay, a frame count and
expectations on the `--dump-state` state, collected by pytest like any other test.

    # tests/scenes/orbit.yaml
    scene: games/empty.yaml
    replay: tests/replays/empty_orbit.yaml      # optional; paths relative to the repo root
    frames: 61                                  # optional with a replay
    set: ["settings.dt=0.01"]                   # optional --set overrides
    expect:
      - {at: last, value: entities.camera.camera.yaw, approx: 0.12, tol: 1.0e-6}
      - {at: all, value: entities.box.position.1, min: 0.39, max: 0.41}
      - {at: last, distance: [entities.guy.joints.Bone09, entities.target.position], max: 0.001}
      - {at: last, drift: metrics.energy, max: 0.01}   # |last - first| / |first|
      - {at: 40, value: entities.guy.clip, equals: walk}  # any value, compared exactly

`at` is a frame number, `last`, `all`, or `[first, last]` (inclusive). A path reaches into
the frame's state by keys and list indices; a 16-number matrix stands for its translation
in `distance`. Enable in a project with `pytest_plugins = ["engine.run.scenetest"]`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from engine.core.schema import build
from engine.errors import EngineError
from engine.run.dump import state_value


@dataclass
class Expect:
    """One expectation; exactly one of value / distance / drift says what is measured."""

    at: Any = "last"
    value: str | None = None
    distance: list[str] | None = None
    drift: str | None = None
    approx: float | None = None
    tol: float = 1e-9
    min: float | None = None
    max: float | None = None
    equals: Any = None

    def __post_init__(self) -> None:
        kinds = [k for k in (self.value, self.distance, self.drift) if k is not None]
        if len(kinds) != 1:
            raise ValueError("give exactly one of value, distance, drift")
        if self.approx is None and self.min is None and self.max is None and self.equals is None:
            raise ValueError("give approx, min, max or equals")
        if self.distance is not None and len(self.distance) != 2:
            raise ValueError("distance takes two paths")


@dataclass
class SceneTest:
    scene: str
    expect: list[Expect]
    replay: str | None = None
    frames: int | None = None
    set: list[str] = field(default_factory=list)
    dt: float | None = None


def _point(value: Any) -> list[float]:
    if isinstance(value, list) and len(value) == 16:
        return value[12:15]
    return value


def measure(e: Expect, states: list[dict], state: dict) -> Any:
    if e.value is not None:
        v = state_value(state, e.value)
        return v if e.equals is not None else float(v)
    if e.distance is not None:
        a, b = (_point(state_value(state, p)) for p in e.distance)
        return math.dist(a, b)
    first = float(state_value(states[0], e.drift))
    last = float(state_value(state, e.drift))
    return abs(last - first) / max(abs(first), 1e-12)


def check(e: Expect, got: Any) -> str | None:
    if e.equals is not None and got != e.equals:
        return f"expected {e.equals!r}"
    if e.approx is not None and not abs(got - e.approx) <= e.tol:
        return f"expected {e.approx} within {e.tol}"
    if e.min is not None and not got >= e.min:
        return f"expected at least {e.min}"
    if e.max is not None and not got <= e.max:
        return f"expected at most {e.max}"
    return None


def frames_for(at: Any, n: int) -> range | list[int]:
    if at == "last":
        return [n]
    if at == "all":
        return range(1, n + 1)
    if isinstance(at, int):
        return [at]
    if isinstance(at, list) and len(at) == 2:
        return range(int(at[0]), int(at[1]) + 1)
    raise ValueError(f"at: expected a frame, last, all or [first, last], got {at!r}")


def run_scene_test(spec: SceneTest, root: Path) -> list[str]:
    """Run the scene with no rendering and return failure lines (empty: all passed)."""
    from engine.run import dump
    from engine.run.app import App, replay_feed
    from engine.run.length import replay_steps

    app = App.load(str(root / spec.scene), spec.set, dt=spec.dt)
    feed, n = None, spec.frames
    if spec.replay:
        replay, feed = replay_feed(app, str(root / spec.replay), str(root / spec.scene), spec.replay)
        if n is None:
            n = replay_steps(replay)
    if n is None:
        raise EngineError("scene test: give frames (or a replay)")
    states = dump.history(app, n, feed)  # frame 0 first
    return [f for f in evaluate(spec.expect, states, n) if f is not None]


def evaluate(expects: list[Expect], states: list[dict], n: int) -> list[str | None]:
    """Each expectation's first failing frame as a line, or None where it holds; `states`
    are frames 0..n (`engine batch` checks its jobs with this too)."""
    out: list[str | None] = []
    for e in expects:
        failure = None
        what = e.value or e.drift or f"distance {e.distance[0]} to {e.distance[1]}"
        try:
            for f in frames_for(e.at, n):
                if not 0 <= f < len(states):
                    failure = f"frame {f}: {what}: the run has frames 0 to {n}"
                    break
                got = measure(e, states, states[f])
                problem = check(e, got)
                if problem:
                    failure = f"frame {f}: {what} = {got!r}: {problem}"
                    break
        except (KeyError, IndexError, ValueError, TypeError) as exc:
            failure = f"{what}: {exc.args[0] if exc.args else exc}"
        out.append(failure)
    return out


class SceneFile(pytest.File):
    def collect(self):
        from engine.scene import yaml_lines

        data, lines = yaml_lines.load_file(self.path, "scene test")
        spec = build(SceneTest, data, (), lines)
        yield SceneItem.from_parent(self, name=self.path.stem, spec=spec)


class SceneItem(pytest.Item):
    def __init__(self, *, spec: SceneTest, **kwargs):
        super().__init__(**kwargs)
        self.spec = spec

    def runtest(self) -> None:
        root = Path(self.config.rootpath)
        failures = run_scene_test(self.spec, root)
        if failures:
            raise SceneTestFailure(failures)

    def repr_failure(self, excinfo):
        from engine.errors import PluginError, StateError

        if isinstance(excinfo.value, SceneTestFailure):
            return "\n".join(excinfo.value.args[0])
        if isinstance(excinfo.value, EngineError | PluginError | StateError):
            return f"error: {excinfo.value}"  # the one line `engine run` prints, no traceback
        return super().repr_failure(excinfo)

    def reportinfo(self):
        return self.path, 0, f"scene test {self.name}"


class SceneTestFailure(Exception):
    pass


def pytest_collect_file(parent, file_path: Path):
    """Collect `tests/scenes/*.yaml` (only there: engine's plugin loads in every project)."""
    if file_path.suffix == ".yaml" and file_path.parent.name == "scenes" and file_path.parent.parent.name == "tests":
        return SceneFile.from_parent(parent, path=file_path)
    return None
