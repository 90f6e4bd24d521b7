"""Fuzzing every loader, a standing guarantee: real committed files (scenes, replays, .gltf,
.glb, .x, .bvh), mutated (tests/fuzz_mutations.py), either load or raise the engine's one
error line (EngineError; StateError where a run's state check speaks), within a time limit:
never another exception, never a hang. A model that loads is also inspected and posed, as
`engine inspect` and `engine pose` would.

ENGINE_FUZZ_EXAMPLES sets the examples per format (default 300; 10000 for a long run):

    ENGINE_FUZZ_EXAMPLES=10000 python -m pytest -q tests/test_fuzz_loaders.py --hypothesis-show-statistics

The cases are the same every run (tests/conftest.py's derandomized `ci` profile);
ENGINE_HYPOTHESIS_PROFILE=random draws new ones each run.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import tempfile
from pathlib import Path

import pytest
from fuzz_mutations import mutated_glb, mutated_gltf, mutated_text
from helpers import ROOT, assert_one_line_error, engine
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from engine.errors import EngineError, StateError

EXAMPLES = int(os.environ.get("ENGINE_FUZZ_EXAMPLES", "300"))
LIMIT_S = 20.0  # a hang detector, far above any load (milliseconds), not a timing assertion
DATA = ROOT / "tests" / "data"
CONFORMANCE = ROOT.parent / "shared" / "conformance"  # its small files join the seeds when present


def _seeds(*paths: Path, extra: tuple[str, ...] = ()) -> list[Path]:
    return list(paths) + [CONFORMANCE / e for e in extra if (CONFORMANCE / e).is_file()]


ASSETS, FUZZ_DATA = ROOT / "assets", DATA / "fuzz"
SEEDS = {
    "scene": sorted((ROOT / "games").glob("*.yaml")),
    "replay": sorted((ROOT / "tests" / "replays").glob("*.yaml")),
    "gltf": _seeds(FUZZ_DATA / "strip.gltf", FUZZ_DATA / "strip_external.gltf", extra=("gltf/SimpleSkin.gltf",)),
    "glb": _seeds(DATA / "eight_influences.glb", ASSETS / "lowpoly_guy.glb", ASSETS / "twist_arm.glb",
                  extra=("gltf/RiggedSimple.glb",)),
    "x": _seeds(DATA / "turn_y.x", FUZZ_DATA / "skinned_strip.x", extra=("x/test_cube_text.x",)),
    "bvh": _seeds(DATA / "bvh" / "orders.bvh", DATA / "bvh" / "spaces.bvh", ASSETS / "mocap" / "synthetic_walk.bvh"),
}
FUZZ = settings(max_examples=EXAMPLES, deadline=None, print_blob=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])


class Hang(BaseException):
    """A load ran past LIMIT_S (a BaseException, so no `except Exception` in a loader eats it)."""


@contextlib.contextmanager
def time_limit(seconds: float):
    """Raise Hang in the block after `seconds` (SIGALRM; only the main thread can have it)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise Hang(f"no result after {seconds} s")

    old = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def outcome(action, *args) -> str:
    """Run a loader on a mutated file: 'loaded', or 'error' for the engine's one-line error.
    Any other exception, or a Hang, fails the test (Hypothesis then shrinks the file)."""
    try:
        with time_limit(LIMIT_S):
            action(*args)
    except (EngineError, StateError) as exc:
        text = str(exc)
        assert text.strip() and "\n" not in text and "\r" not in text, repr(text)
        event(f"error: {type(exc).__name__}")
        return "error"
    event("loaded")
    return "loaded"


@pytest.fixture(scope="module")
def folder():
    """One scratch folder for a module's examples (a fixture per example would be slow)."""
    with tempfile.TemporaryDirectory(prefix="engine-fuzz-") as d:
        yield Path(d)


def _write(folder: Path, seed: Path, data: bytes) -> Path:
    """The mutated file under the seed's name (beside a copy of what it references)."""
    if seed.name == "strip_external.gltf" and not (folder / "strip_external.bin").exists():
        (folder / "strip_external.bin").write_bytes((seed.parent / "strip_external.bin").read_bytes())
    path = folder / seed.name
    path.write_bytes(data)
    return path


# ---- models ----

def load_and_use(path: Path) -> None:
    """Load a model, then what `engine inspect` and `engine pose` do with it: the text, the
    rest pose, and the first clip sampled inside and past its end."""
    from engine.assets import load_model
    from engine.commands.inspect import inspect_text
    from engine.commands.pose import pose_report

    model = load_model(path)
    inspect_text(model)
    reports = [pose_report(model, None, [0.0])]
    if model.clips:
        reports.append(pose_report(model, "0", [0.3, 1e6], loop=True))
    for report in reports:  # a file that loads poses to finite numbers (NaN is an error line)
        assert_finite(report)


def assert_finite(value, where: str = "pose") -> None:
    """Every number in a pose report is finite."""
    if isinstance(value, dict):
        for k, v in value.items():
            assert_finite(v, f"{where}.{k}")
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            assert_finite(v, f"{where}.{i}")
    elif isinstance(value, float):
        assert math.isfinite(value), f"{where} = {value}"


MODEL_MUTATIONS = {"gltf": mutated_gltf, "glb": mutated_glb, "x": mutated_text, "bvh": mutated_text}


@pytest.mark.parametrize("fmt", list(MODEL_MUTATIONS))
@FUZZ
@given(data=st.data())
def test_fuzz_model(folder, fmt, data):
    seed = data.draw(st.sampled_from(SEEDS[fmt]), label="seed")
    mutated = data.draw(MODEL_MUTATIONS[fmt](seed.read_bytes()), label="mutated")
    outcome(load_and_use, _write(folder, seed, mutated))


# ---- scenes and replays ----

def load_scene(path: Path) -> None:
    """What `engine validate` does: parse, check, load plugins and models, scene_loaded."""
    from engine.run.app import App

    App.load(str(path)).shutdown()


@FUZZ
@given(data=st.data())
def test_fuzz_scene(folder, data):
    seed = data.draw(st.sampled_from(SEEDS["scene"]), label="seed")
    mutated = data.draw(mutated_text(seed.read_bytes()), label="mutated")
    outcome(load_scene, _write(folder, seed, mutated))


def play_replay(path: Path, scene: str, dt: float) -> None:
    """What `engine run SCENE --replay FILE` does with the file before the first step: read
    and check it against the scene, scale its events to the window, apply them to input."""
    from engine.run.app import ReplayFeed
    from engine.run.input import InputState, check_replay, load_replay

    replay = load_replay(str(path))
    check_replay(replay, str(path), scene, dt)
    state = InputState(width=1280, height=720)
    for e in ReplayFeed(replay, 1280, 720).due(2**62):
        state.apply(e)


@pytest.fixture(scope="module")
def replay_scenes() -> dict[Path, tuple[str, float]]:
    """Each seed replay's scene and dt, as the run would load them."""
    import yaml

    from engine.run.app import App

    scenes = {}
    for seed in SEEDS["replay"]:
        path = str(ROOT / yaml.safe_load(seed.read_text())["scene"])
        scenes[seed] = (path, App.load(path).dt)
    return scenes


@FUZZ
@given(data=st.data())
def test_fuzz_replay(folder, replay_scenes, data):
    seed = data.draw(st.sampled_from(SEEDS["replay"]), label="seed")
    mutated = data.draw(mutated_text(seed.read_bytes()), label="mutated")
    outcome(play_replay, _write(folder, seed, mutated), *replay_scenes[seed])


# ---- the same through the command line: exit 0, or one `error:` line and exit 2 ----

CLI_CASES = [  # (seed, how it is broken, the command ({} is the broken file), what the error line says)
    ("games/hw1.yaml", lambda t: t.replace(b"fade: 0.3", b"fade: .nan"), ["validate", "{}"],
     ":14: entities.guy.character.fade: expected a finite number, got nan"),
    ("games/chain.yaml", lambda t: t.replace(b"plugins: [hw4]", b"plugins: [hw4]\nplugins: [hw4]"),
     ["validate", "{}"], ":6: duplicate key 'plugins'"),
    ("tests/replays/hw1_keys.yaml", lambda t: t.replace(b"window: [1280, 720]", b"window: [0, 720]"),
     ["run", "games/hw1.yaml", "--no-render", "--frames", "1", "--replay", "{}"],
     ":5: window: expected [width, height]"),
    ("tests/data/fuzz/strip.gltf", lambda t: t.replace(b'"count": 6', b'"count": 99999999999', 1), ["inspect", "{}"],
     "reads past the end of bufferView"),
    ("assets/lowpoly_guy.glb", lambda t: t[:5000], ["pose", "{}"], "GLB file is truncated (5000 of "),
    ("tests/data/fuzz/skinned_strip.x", lambda t: t.replace(b"4;\n   0, 1, 2, 3;", b"40;\n   0, 1, 2, 3;"),
     ["inspect", "{}"], ":38: SkinWeights: too few values (truncated?)"),
    ("tests/data/fuzz/skinned_strip.x", lambda t: t.replace(b"4;\n   0, 1, 2, 3;", b"4;\n   0, 1.5, 2, 3;", 1),
     ["inspect", "{}"], "SkinWeights: an index is not a whole number from 0 up"),
    ("tests/data/fuzz/skinned_strip.x", lambda t: t.replace(b"0,0,1,1;;", b"0,0,1,1e30;;", 1),
     ["inspect", "{}"], "MeshMaterialList: an index is not a whole number from 0 up"),
    ("tests/data/bvh/orders.bvh", lambda t: b"\n".join(t.split(b"\n")[:-3]), ["pose", "{}", "--clip", "0"],
     "truncated motion: Frames says 4, the file has 2 frame lines"),
]


@pytest.mark.parametrize("seed, breaks, command, needle", CLI_CASES, ids=[c[0].rsplit("/", 1)[-1] for c in CLI_CASES])
def test_broken_files_through_the_command_line(tmp_path, seed, breaks, command, needle):
    """The fuzzers' kinds of damage, through `engine`: one `error:` line, exit 2."""
    original = (ROOT / seed).read_bytes()
    broken = breaks(original)
    assert broken != original, "the mutation must change the file"
    path = tmp_path / Path(seed).name
    path.write_bytes(broken)
    proc = engine(*[str(path) if a == "{}" else a for a in command], timeout=120)
    assert_one_line_error(proc, f"error: {path}", needle)
