"""The Ray backend (`pip install -e ".[ray]"`): each job is a Ray task in a worker process
of its own (`max_calls=1`, the local backend's fresh process), on a local Ray runtime or a
cluster given by `--address`. Every node must see the jobs' files at the same paths (a
shared file system, or the same checkout at the same place) and have the project installed."""

from __future__ import annotations

import time
from collections.abc import Callable

from engine.batch.jobs import Job
from engine.batch.worker import discard_partial_dump, result_line, run_job
from engine.errors import EngineError


def _ray():
    try:
        import ray
    except ImportError:
        raise EngineError("--backend ray needs Ray: pip install -e \".[ray]\"", "engine batch") from None
    return ray


def run_ray(jobs: list[Job], workers: int | None, timeout: float | None, dumps: str | None,
            done: Callable[[Job, dict], None], address: str | None = None) -> None:
    """Run every job as a Ray task, calling `done(job, result)` as each finishes."""
    ray = _ray()
    started_here = not ray.is_initialized()
    if started_here:
        options = {"include_dashboard": False, "log_to_driver": False, "logging_level": "error"}
        try:
            if address:
                ray.init(address=address, **options)
            else:
                ray.init(num_cpus=workers, **options)
        except Exception as exc:  # an unreachable cluster, a runtime that cannot start
            raise EngineError(f"cannot start or reach Ray: {type(exc).__name__}: "
                              f"{str(exc).splitlines()[0] if str(exc) else ''}", address or "engine batch") from None
    task = ray.remote(num_cpus=1, max_calls=1)(run_job)
    slots = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
    pending = list(jobs)
    refs: dict = {}  # in flight: ref -> (job, when it was handed to Ray)
    try:
        while pending or refs:
            while pending and len(refs) < slots:  # a window, so a job's clock starts near its start
                job = pending.pop(0)
                refs[task.remote(job, dumps)] = (job, time.monotonic())
            ready, _ = ray.wait(list(refs), num_returns=1, timeout=0.5)
            for ref in ready:
                job, _ = refs.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as exc:  # the worker process died, or Ray lost the task
                    result = result_line(job, False, f"worker died ({type(exc).__name__})", 0, 0.0, None, None)
                done(job, result)
            if timeout is not None:
                now = time.monotonic()
                for ref, (job, handed) in list(refs.items()):
                    if now - handed >= timeout:
                        ray.cancel(ref, force=True)
                        del refs[ref]
                        discard_partial_dump(dumps, job)
                        done(job, result_line(job, False, f"timed out after {timeout:g} s", 0, timeout,
                                              None, None))
    finally:
        for ref, (job, _) in refs.items():
            ray.cancel(ref, force=True)
            discard_partial_dump(dumps, job)
        if started_here:
            ray.shutdown()
