"""One job, run in the process it is given: the scene with no rendering, the steps `engine
run --no-render` takes, so its dump is byte for byte the same for the same length (a job
with no length runs its replay, its plugins' suggested length or 10 s, where `engine run
--no-render` runs 1 s). Never raises: any failure becomes the result's one-line `error`."""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

from engine.batch.jobs import Job
from engine.errors import EngineError, PluginError, StateError
from engine.run.length import given_steps, suggested_seconds


def result_line(job: Job, ok: bool, error: str | None, frames: int, seconds: float,
                metrics: dict | None, expect: list[dict] | None) -> dict:
    """A results-file object, keys in the documented order."""
    return {"name": job.name, "scene": job.scene, "set": list(job.set), "ok": ok, "error": error,
            "frames": frames, "seconds": round(seconds, 3), "metrics": metrics, "expect": expect}


def dump_name(job: Job) -> str:
    """The job's dump file name in `--dumps DIR`: its index, then its name or scene stem."""
    stem = job.name or Path(job.scene).stem
    return f"{job.index:04d}-{re.sub(r'[^A-Za-z0-9_.-]+', '_', stem)}.jsonl"


def discard_partial_dump(dumps: str | None, job: Job) -> None:
    """Remove what a killed job left of its dump (AtomicLines' temporary file)."""
    if dumps:
        for tmp in Path(dumps).glob(f".{dump_name(job)}.*"):
            tmp.unlink(missing_ok=True)


def _length(job: Job, app, replay) -> int:
    n = given_steps(app.dt, job.frames, job.seconds, replay)
    if n is not None:
        return n
    if job.needs_length:
        raise EngineError("scene test: give frames (or a replay)", job.source)
    return max(1, round(suggested_seconds(app) / app.dt))


def _simulate(job: Job, dumps: str | None, progress: list[int]) -> tuple[int, dict, list[dict] | None]:
    """Load and run the job's scene; (frames, last metrics, expectation results)."""
    from engine.core.output import AtomicLines
    from engine.run import dump
    from engine.run.app import App, replay_feed
    from engine.run.scenetest import Expect, evaluate

    app = App.load(job.scene_path, job.set, dt=job.dt)
    try:
        replay = feed = None
        if job.replay:
            replay, feed = replay_feed(app, job.replay, job.scene_path)
        n = _length(job, app, replay)
        expects = [Expect(**e) for e in job.expect]
        states = [dump.state(app)] if expects else None
        sink = AtomicLines(Path(dumps) / dump_name(job)) if dumps else None
        record = sink is not None or states is not None  # else only the last frame is dumped
        try:
            for _ in range(n):
                if feed is not None:
                    feed.apply(app)
                app.step()
                if record:
                    line = dump.line(app)
                    if sink is not None:
                        sink.write(line)
                    if states is not None:
                        states.append(json.loads(line))
                progress[0] = app.frame
        except BaseException:
            if sink is not None:
                sink.discard()
            raise
        if sink is not None:
            sink.commit()
        metrics = json.loads(dump.line(app))["metrics"]  # the last frame's (frame 0 if none ran)
        results = None
        if expects:
            results = [{"expect": e, "ok": f is None, "failure": f}
                       for e, f in zip(job.expect, evaluate(expects, states, n), strict=True)]
        return n, metrics, results
    finally:
        app.shutdown()


def run_job(job: Job, dumps: str | None = None) -> dict:
    """Run one job and return its result line; failures are reported, never raised."""
    t0 = time.perf_counter()
    progress = [0]
    if job.error is not None:
        return result_line(job, False, job.error, 0, 0.0, None, None)
    try:
        n, metrics, expect = _simulate(job, dumps, progress)
    except EngineError as exc:
        if exc.file is None:
            exc.file = job.scene
        return result_line(job, False, str(exc), progress[0], time.perf_counter() - t0, None, None)
    except (PluginError, StateError) as exc:
        return result_line(job, False, str(exc), progress[0], time.perf_counter() - t0, None, None)
    except Exception as exc:  # an engine bug: still one line, and the other jobs go on
        message = f"internal error: {type(exc).__name__}: {exc}".splitlines()[0]
        return result_line(job, False, message, progress[0], time.perf_counter() - t0, None, None)
    ok = expect is None or all(r["ok"] for r in expect)
    return result_line(job, ok, None, n, time.perf_counter() - t0, metrics, expect)
