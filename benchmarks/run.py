"""Speed and memory benchmarks: `python -m benchmarks.run [NAME ...]` prints a table of
medians next to their targets (and the comparison each issue names). Not timed tests."""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCHES: dict[str, Callable[[], list[tuple[str, float, str, str]]]] = {}


def bench(fn):
    BENCHES[fn.__name__] = fn
    return fn


def median_time(fn: Callable[[], object], repeat: int = 7, number: int = 1) -> float:
    """Median seconds per call of `fn` over `repeat` runs of `number` calls."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def wall(cmd: list[str], repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


@bench
def engine_overhead():
    """Fixed steps per second of games/empty.yaml with no rendering (target >= 20,000)."""
    from engine.app import App

    app = App.load(str(ROOT / "games/empty.yaml"))
    n = 20000
    per_step = median_time(lambda: [app.step() for _ in range(n)], repeat=5) / n
    return [("empty.yaml --no-render, per step", per_step * 1e6, "us", "< 50 us"),
            ("  steps per second", 1 / per_step, "/s", ">= 20000")]


@bench
def startup():
    """Process start to the first rendered headless frame, beside the bare cost of python +
    numpy + pyglet + an EGL context (the floor no engine can beat)."""
    py = sys.executable
    baseline = ("import pyglet; pyglet.options.headless = True; import numpy; import pyglet.window;"
                "w = pyglet.window.Window(64, 64, visible=False); from pyglet import gl;"
                "gl.glClear(gl.GL_COLOR_BUFFER_BIT); gl.glFinish()")
    bare = wall([py, "-c", baseline])
    full = wall([py, "-m", "engine.cli", "run", "games/empty.yaml", "--headless", "--frames", "0"])
    return [("start-up to first headless frame", full * 1e3, "ms", "< 700 ms"),
            ("  python+numpy+pyglet+EGL alone", bare * 1e3, "ms", "(comparison)"),
            ("  engine's own share", (full - bare) * 1e3, "ms", "")]


@bench
def empty_render():
    """Headless frame time of games/empty.yaml at 1280x720 (llvmpipe here)."""
    import pyglet

    pyglet.options.headless = True
    from engine.app import App
    from engine.graphics.context import open_window

    app = App.load(str(ROOT / "games/empty.yaml"))
    window = open_window(1280, 720, "bench", headless=True, samples=0)
    from pyglet import gl

    from engine.graphics.renderer import Renderer

    r = Renderer(window, app.settings)

    def frame():
        app.step()
        r.render(app)
        gl.glFinish()

    frame()
    t = median_time(frame, repeat=5, number=10)
    window.close()
    return [("empty.yaml headless frame 1280x720", t * 1e3, "ms", "(60 fps = 16.7 ms)")]


def main(argv: list[str]) -> int:
    names = argv or list(BENCHES)
    unknown = [n for n in names if n not in BENCHES]
    if unknown:
        print(f"error: unknown benchmark(s): {', '.join(unknown)} (known: {', '.join(BENCHES)})")
        return 2
    rows = []
    for name in names:
        rows += BENCHES[name]()
    width = max(len(r[0]) for r in rows)
    print(f"{'benchmark':<{width}}  {'median':>12}  target")
    for label, value, unit, target in rows:
        print(f"{label:<{width}}  {value:>9.2f} {unit:<2}  {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
