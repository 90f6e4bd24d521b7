"""The engine's own cost: a fixed step of the empty scene, start-up to the first
headless frame, and the per-step non-finite check."""

from __future__ import annotations

import sys
import time

from benchmarks.registry import bench
from benchmarks.timing import ROOT, median_time, wall


@bench
def engine_overhead():
    """Fixed steps per second of games/empty.yaml with no rendering (target >= 20,000)."""
    from engine.run.app import App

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
def state_check():
    """The non-finite check after each fixed step (engine/run/state_check.py): empty.yaml's step
    as loaded (no scene plugins, so the world is not walked) and with the check forced on,
    as for a scene whose plugins step it; hw2.yaml (two plugins, a character) and the
    10-link chain with and without it. The variants are timed interleaved, round after
    round in the same run, and each row is the fastest round: the machine is shared, and
    the fastest round is the one least disturbed."""
    from engine.run.app import App

    def rounds(app, variants: dict[str, bool], n: int, repeat: int) -> dict[str, float]:
        best = dict.fromkeys(variants, float("inf"))
        for _ in range(repeat):
            for name, on in variants.items():
                app.check_steps = on
                t0 = time.perf_counter()
                for _ in range(n):
                    app.step()
                best[name] = min(best[name], (time.perf_counter() - t0) / n)
        return best

    def alone(app, n: int) -> float:  # the check by itself, on the state the scene is in
        return min(median_time(lambda: [app.state_check(app) for _ in range(n)], repeat=5) / n for _ in range(3))

    app = App.load(str(ROOT / "games/empty.yaml"))
    e = rounds(app, {"off": False, "loaded": app.check_steps, "on": True}, 5000, 15)
    pct = lambda a, b: f"{a / b * 100:.1f}% of a step"  # noqa: E731
    rows = [("empty.yaml step, no check", e["off"] * 1e6, "us", ""),
            ("  as loaded (no scene plugins: world not walked)", e["loaded"] * 1e6, "us",
             f"{(e['loaded'] / e['off'] - 1) * 100:+.1f}% (target < 5%)"),
            ("  check forced on (3 transforms, 10 components)", e["on"] * 1e6, "us",
             f"{(e['on'] / e['off'] - 1) * 100:+.1f}%"),
            ("  the check alone", alone(app, 2000) * 1e6, "us", pct(alone(app, 2000), e["off"]))]
    # scenes whose steps cost more: the check alone beside a step (a simulation that moves
    # on between rounds makes off / on rounds of the step itself incomparable)
    for scene, label in (("games/hw2.yaml", "hw2.yaml (character, path)"),
                         ("games/chain.yaml", "chain.yaml (10 links)")):
        app = App.load(str(ROOT / scene))
        app.check_steps = False
        step = rounds(app, {"off": False}, 50, 5)["off"]
        check = alone(app, 500)
        rows += [(f"{label} step, no check", step * 1e6, "us", ""),
                 ("  the check alone", check * 1e6, "us", pct(check, step))]
    # a crowd: 1,000 members whose transforms are rows of the crowd's arrays (pooled blocks)
    app = App.load(str(ROOT / "games/crowd.yaml"), ["crowd.count=1000"])
    app.check_steps = False
    step = rounds(app, {"off": False}, 20, 5)["off"]
    check = alone(app, 50)
    rows += [("crowd.yaml, 1,000 members, step per member, no check", step / 1000 * 1e6, "us", ""),
             ("  the check alone, per member (pooled transforms)", check / 1000 * 1e6, "us", pct(check, step))]
    return rows
