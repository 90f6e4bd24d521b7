"""`engine batch`: a sweep on local workers, and Ray's cost per job beside the pool's."""

from __future__ import annotations

import os
import time
from pathlib import Path

from benchmarks.registry import bench
from benchmarks.timing import ROOT, median_time


@bench
def batch_runs():
    """engine batch: a 16-job sweep of games/pendulum.yaml (1 s each) on 1 and 2 local
    workers (each job a fresh forked process), and Ray's cost per job beside the pool's."""
    import tempfile

    from engine.batch.jobs import load_jobs_file
    from engine.batch.local import run_local

    with tempfile.TemporaryDirectory() as tmp:
        jobs_file = Path(tmp) / "sweep.yaml"
        jobs_file.write_text(f"sweep:\n  scene: {ROOT / 'games/pendulum.yaml'}\n  seconds: 1\n  set:\n"
                             "    physics.substeps: [1, 2, 4, 8]\n    physics.integrator: [rattle, rk4]\n"
                             "    physics.damping: [0.0, 0.01]\n")
        jobs = load_jobs_file(str(jobs_file))

    def local(workers: int) -> None:
        done = []
        run_local(jobs, workers, None, None, lambda job, r: done.append(r["ok"]))
        assert len(done) == len(jobs) and all(done)

    one = median_time(lambda: local(1), repeat=3)
    two = median_time(lambda: local(2), repeat=3)
    rows = [("batch: 16-job sweep, 1 worker", one, "s", ""),
            ("  2 workers", two, "s", f"speed-up {one / two:.2f}x on {os.cpu_count()} cores"),
            ("  local pool, wall per job at 2 workers", two / len(jobs) * 1e3, "ms", "")]
    try:
        import ray
    except ImportError:
        return rows + [("  Ray: not installed (pip install -e \".[ray]\")", float("nan"), "", "")]
    from engine.batch.ray_backend import run_ray

    t0 = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="error")
    started = time.perf_counter() - t0
    try:
        def on_ray() -> None:
            done = []
            run_ray(jobs, 2, None, None, lambda job, r: done.append(r["ok"]))
            assert len(done) == len(jobs) and all(done)

        with_ray = median_time(on_ray, repeat=3)
    finally:
        ray.shutdown()
    return rows + [("  Ray, 2 local CPUs (runtime already up)", with_ray, "s", ""),
                   ("  Ray's extra cost per job over the local pool", (with_ray - two) / len(jobs) * 1e3, "ms",
                    "(comparison)"),
                   ("  Ray runtime start (once per batch)", started, "s", "")]
