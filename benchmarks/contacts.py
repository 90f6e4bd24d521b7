"""Issue 14's contacts at scale: box piles beside PyBullet, the 40-box stack, the
first frame with a cold and a warm numba cache."""

from __future__ import annotations

import os
import statistics

from benchmarks.registry import bench
from benchmarks.timing import first_step


def _first_frame(n: int, cache: str | None) -> float:
    """The first frame of an n-box pile (see first_step)."""
    return first_step(f"from benchmarks.pile import load_engine, scene_text\napp = load_engine(scene_text({n}))",
                      cache)


@bench
def contacts_pile():
    """Issue 14: piles of 100, 300 and 1,000 0.2 m boxes dropped on the floor (dt 1/240 s,
    4 steps a frame, 8 s), beside PyBullet on the same piles in the same run: median ms
    per frame and the ratio, the share at rest after 8 s, the deepest penetration; the
    40-box stack for 10 s with sleep off; the first frame with a cold and a warm numba
    cache. Sizes: BENCH_PILES=100,300 (default 100,300,1000)."""
    import tempfile

    from benchmarks import pile

    sizes = [int(s) for s in os.environ.get("BENCH_PILES", "100,300,1000").split(",")]
    rows = []
    for n in sizes:
        ours = pile.run_engine(n)
        ms = statistics.median(ours["frame"]) * 1e3
        target = "< 8 ms" if n == 100 else "<= 3x PyBullet"
        rows.append((f"pile of {n} boxes, per frame (median of 480)", ms, "ms", target))
        rest = ours["frame"][1:]   # the first frame (numba's cache loaded) has its own rows below
        rows.append(("  mean after the first frame / slowest of them", statistics.mean(rest) * 1e3, "ms",
                     f"{max(rest) * 1e3:.0f} ms" + ("; mean < 8 ms" if n == 100 else "")))
        if pile.available():
            theirs = pile.run_pybullet(n)
            pb_ms = statistics.median(theirs["frame"]) * 1e3
            rows.append(("  PyBullet, same pile / ratio ours:theirs", pb_ms, "ms", f"{ms / pb_ms:.1f}x"))
        rows.append(("  at rest after 8 s (< 0.05 m/s)", 100 * ours["rest"], "%", ">= 95% (300 boxes)"))
        if pile.available():
            rows.append(("    PyBullet", 100 * theirs["rest"], "%", ""))
        rows.append(("  deepest penetration (every 10th frame)", ours["depth"] * 1e3, "mm", "<= 5 mm"))
        if pile.available():
            rows.append(("    PyBullet", theirs["depth"] * 1e3, "mm", ""))
        rows.append(("  lowest box centre", ours["lowest"], "m", "> 0 (nothing through the floor)"))
    if not pile.available():
        rows.append(("  PyBullet: not installed (pip install pybullet)", float("nan"), "", ""))
    st = pile.run_stack(40, 10.0)
    rows.append(("40-box stack, 10 s, sleep off: drift", st["drift"] * 1e3, "mm", "stands"))
    rows.append(("  tilt / sink", st["tilt"], "deg", f"sink {st['sink'] * 1e3:.2f} mm"))
    rows.append(("first frame, 300 boxes, cold numba cache", _first_frame(300, tempfile.mkdtemp()) * 1e3, "ms", ""))
    rows.append(("first frame, 300 boxes, warm cache", _first_frame(300, None) * 1e3, "ms", ""))
    return rows
