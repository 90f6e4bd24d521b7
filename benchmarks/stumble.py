"""Issue 24's row: games/stumble.yaml (the powered guy walks, is shoved, floored, gets up
and walks on) simulated for 14 s without rendering: the wall time of the whole run
against the 14 s it simulates (real time), the median of RUNS runs, and per state the
mean and p95 ms per frame (the frames differ: powered and limp frames step the jointed
bodies, getting up moves fixed ones)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from benchmarks.registry import bench

ROOT = Path(__file__).resolve().parents[1]
SECONDS = 14.0
RUNS = 3


def one_run() -> tuple[float, float, dict[str, list[float]]]:
    """Wall and CPU seconds (this process's) of SECONDS simulated (loading apart), and ms
    per frame by state."""
    from engine.run.app import App

    app = App.load(str(ROOT / "games/stumble.yaml"))
    st = app.resources.ragdolls[0]
    frames: dict[str, list[float]] = {}
    start, cpu = time.perf_counter(), time.process_time()
    for _ in range(round(SECONDS / app.dt)):
        state = st.state
        t0 = time.perf_counter()
        app.step()
        frames.setdefault(state, []).append((time.perf_counter() - t0) * 1e3)
    return time.perf_counter() - start, time.process_time() - cpu, frames


def rows() -> list[tuple[str, float, str, str]]:
    runs = [one_run() for _ in range(RUNS)]
    wall = float(np.median([w for w, _, _ in runs]))
    cpu = float(np.median([c for _, c, _ in runs]))
    out = [(f"stumble.yaml, {SECONDS:g} s simulated (no render): wall, median of {RUNS}", wall, "s",
            f"<= {SECONDS:g} s (real time)"),
           ("  the same runs' CPU time (this process; less than the wall on a loaded machine)", cpu, "s", "")]
    for state in ("powered", "limp", "getting_up", "animated"):
        ms = np.concatenate([np.array(f.get(state, [])) for _, _, f in runs])
        if len(ms):
            out += [(f"  {state}: mean ms per frame", float(ms.mean()), "ms", ""),
                    (f"  {state}: p95 ms per frame", float(np.percentile(ms, 95)), "ms", "")]
    return out


bench(rows, "stumble")
