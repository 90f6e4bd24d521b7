"""`engine batch JOBS.yaml|DIR|GLOB [--workers N] [--backend local|ray] [--address ADDR]
[--out R.jsonl] [--dumps DIR] [--timeout S]`: run many jobs, report each, exit 0 when all
are ok and 1 otherwise. The results file is written whole at the end, in job order, with
a line for every job (jobs an interrupt left unrun say so)."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

from engine.batch.jobs import Job, is_scene_tests, load_jobs_file, load_scene_tests
from engine.batch.worker import result_line
from engine.core.output import write_atomic
from engine.errors import EngineError
from engine.run.progress import bar, on_terminal


def _label(job: Job) -> str:
    if job.source:
        return job.source
    base = job.name or job.scene
    return f"{base} [{' '.join(job.set)}]" if job.set and not job.name else base


def _note(result: dict) -> str:
    if result["error"]:
        return result["error"]
    for r in result["expect"] or []:
        if not r["ok"]:
            return r["failure"]
    return ""


def summary(jobs: list[Job], results: list[dict]) -> str:
    """The table printed at the end: one row a job, then the counts."""
    rows = [(str(j.index), _label(j), "ok" if r["ok"] else "FAIL", str(r["frames"]), f"{r['seconds']:.2f}",
             _note(r)) for j, r in zip(jobs, results, strict=True)]
    head = ("#", "job", "result", "frames", "wall s", "")
    widths = [max(len(x[i]) for x in [head, *rows]) for i in range(5)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r[:5], widths, strict=True)) + ("  " + r[5] if r[5] else "")
             for r in [head, *rows]]
    passed = sum(r["ok"] for r in results)
    lines.append(f"{passed} passed, {len(results) - passed} failed")
    return "\n".join(line.rstrip() for line in lines)


def batch(target: str, workers: int | None, backend: str, address: str | None, out: str | None,
          dumps: str | None, timeout: float | None) -> int:
    """Run the jobs `target` names; the exit code (0 all ok, 1 otherwise, 130 interrupted)."""
    scene_tests = is_scene_tests(target)
    if not scene_tests and not Path(target).is_file():
        raise EngineError("jobs file not found", target)
    jobs = load_scene_tests(target) if scene_tests else load_jobs_file(target)
    if dumps:
        Path(dumps).mkdir(parents=True, exist_ok=True)
    results: dict[int, dict] = {}
    if on_terminal():
        import tqdm

        tqdm.tqdm.monitor_interval = 0  # no monitor thread: the workers are forked
    progress = bar(len(jobs), "batch", unit="job")

    def done(job: Job, result: dict) -> None:
        results[job.index] = result
        progress.set_postfix(failed=sum(not r["ok"] for r in results.values()), refresh=False)
        progress.update(1)
        if scene_tests:
            note = _note(result)
            progress.write(f"{'PASS' if result['ok'] else 'FAIL'} {job.source}" + (f": {note}" if note else ""))

    interrupted = False
    try:
        if backend == "ray":
            from engine.batch.ray_backend import run_ray

            run_ray(jobs, workers, timeout, dumps, done, address)
        else:
            from engine.batch.local import run_local

            run_local(jobs, workers or os.cpu_count() or 1, timeout, dumps, done)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        progress.close()
    ordered = [results.get(j.index) or result_line(j, False, "not run: the batch was interrupted", 0, 0.0,
                                                   None, None) for j in jobs]
    if out:
        write_atomic(out, "".join(json.dumps(r) + "\n" for r in ordered).encode())
    print(summary(jobs, ordered))
    if interrupted:
        print("interrupted", file=sys.stderr)
        return 130
    return 0 if all(r["ok"] for r in ordered) else 1
