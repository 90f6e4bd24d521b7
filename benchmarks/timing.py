"""How the benchmarks measure: medians of repeated calls, fresh processes for start-up
and first-frame figures, a scene's step with no rendering."""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def median_time(fn: Callable[[], object], repeat: int = 7, number: int = 1) -> float:
    """Median seconds per call of `fn` over `repeat` runs of `number` calls."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def alternating(fns: dict[str, Callable[[], object]], repeat: int = 15, number: int = 10) -> dict[str, float]:
    """Median seconds per call of each of `fns` over `repeat` blocks of `number` calls, the
    functions taking turns block by block (so a drift in a shared machine's speed while it
    runs reaches them all alike, and their ratios hold)."""
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            for _ in range(number):
                fn()
            times[k].append((time.perf_counter() - t0) / number)
    return {k: statistics.median(v) for k, v in times.items()}


def python_json(code: str, env: dict | None = None) -> dict:
    """Run Python source in a fresh process from the repository root; the JSON object on
    its last line of output (a fresh process: start-up, caches and GL contexts its own)."""
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True,
                          env=env)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def wall(cmd: list[str], repeat: int = 5) -> float:
    """Median wall-clock seconds of a command run from the repository root."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def first_step(setup: str, cache: str | None) -> float:
    """Seconds of the first fixed step of the `app` that `setup` (Python source) makes,
    in a fresh process; `cache`: a numba cache folder (a fresh one: cold, the compiled
    loops built on that step), None: the checkout's own (warm once it has run)."""
    code = (f"import json, time\n{setup}\nt0 = time.perf_counter()\napp.step()\n"
            "print(json.dumps({'seconds': time.perf_counter() - t0}))\n")
    env = dict(os.environ)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    return python_json(code, env)["seconds"]


def scene_update(scene: str, warm: int = 30, steps: int = 300) -> float:
    """Median seconds of one fixed step of `scene` with no rendering."""
    from engine.run.app import App

    app = App.load(str(ROOT / scene))
    for _ in range(warm):
        app.step()
    return median_time(app.step, steps)
