"""The crowd benchmark (`python -m benchmarks.run crowd`): games/crowd.yaml's fixed step
per member with no rendering at 100, 1,000 and 10,000 members (the floor area grows with
the count, so the density stays that of 1,000 on 30 x 30 m), wandering (after 10 s) and,
at 1,000, setting off (at 2 s, many cross-fades from idle), the steering share, the
batched pose kernels alone in the same run (to judge the machine's load), headless
frames per second at 1,000 members, memory per member, and the first step with a cold and
a warm numba cache; beside three.js's figure."""

from __future__ import annotations

import math
import os
from pathlib import Path

from benchmarks.registry import bench
from benchmarks.timing import first_step, median_time, python_json

ROOT = Path(__file__).resolve().parents[1]
THREE_JS = "three.js r187 AnimationMixer, 1,000 CesiumMen: 19-38 us (quoted from issue 12)"


def _sets(count: int) -> list[str]:
    side = 30.0 * math.sqrt(count / 1000)
    return [f"crowd.count={count}", f"crowd.area=[{side:g},{side:g}]"]


def step_cost(count: int, steps: int, warm: int) -> tuple[float, float]:
    """Median seconds of one whole fixed step, and of the crowd plugin's own step
    (steering, grid, separation, walk sync), per member, after `warm` steps."""
    from engine.run.app import App
    from plugins import crowd

    app = App.load(str(ROOT / "games/crowd.yaml"), _sets(count))
    for _ in range(warm):
        app.step()
    whole = median_time(app.step, steps)
    own = median_time(lambda: crowd.fixed_update(app, app.dt), steps)
    return whole / count, own / count


def kernels(count: int = 1000) -> float:
    """The pose jobs alone per character (sample the walk at `count` times, compose world
    matrices, float32), outside any pool: a gauge of the machine's load in the same run."""
    import numpy as np

    from engine.animation.local_to_world import world_matrices
    from engine.animation.sampling import compile_clip, sample
    from engine.assets import load_model

    model = load_model(ROOT / "assets/lowpoly_guy.glb")
    clip = compile_clip(model.clip("walk"), np.float32)
    times = np.linspace(0.0, clip.duration, count)
    sk = model.skeleton
    out = np.empty((len(sk.parents), count, 4, 4), np.float32)
    return median_time(lambda: world_matrices(sk, *sample(clip, sk, times), out=out), 15) / count


def memory_per_member() -> float:
    """Bytes per member: traced allocations of a 1,100-member crowd minus a 100-member
    one, after one step each, over the 1,000 members between them."""
    import tracemalloc

    from engine.run.app import App

    sizes = []
    for count in (100, 1100):
        tracemalloc.start()
        app = App.load(str(ROOT / "games/crowd.yaml"), _sets(count))
        app.step()
        sizes.append(tracemalloc.get_traced_memory()[0])
        tracemalloc.stop()
        del app
    return (sizes[1] - sizes[0]) / 1000


HEADLESS = """
import json, time
from engine.run.app import App
from engine.graphics.context import open_window
app = App.load('games/crowd.yaml', {sets!r})
w = open_window(1280, 720, 'bench', headless=True, samples=0)
from pyglet import gl
from engine.graphics.renderer import Renderer
r = Renderer(w, app.settings)
def frame():
    app.step(); r.render(app); gl.glFinish()
for _ in range(5): frame()
ts = []
for _ in range(5):
    t0 = time.perf_counter(); frame(); frame(); ts.append((time.perf_counter() - t0) / 2)
ts.sort()
print(json.dumps({{'frame': ts[2], 'draw_calls': r.draw_calls, 'instances': r.instances}}))
"""


def headless(count: int = 1000) -> dict:
    code = HEADLESS.format(sets=_sets(count))
    return python_json(code, {"PYGLET_HEADLESS": "true", **os.environ})


def rows() -> list[tuple[str, float, str, str]]:
    out = []
    # wandering: after 10 s (5 s for 10,000), most members walk; setting off: at 2 s, a
    # third of them are starting to walk, fading out of idle (two clips sampled each)
    for count, steps, warm, when in ((100, 60, 600, "wandering"), (1000, 30, 600, "wandering"),
                                     (1000, 30, 120, "setting off"), (10000, 7, 300, "wandering")):
        whole, own = step_cost(count, steps, warm)
        target = "<= 5 us" if count == 1000 else ""
        out.append((f"crowd update, {count:,} members {when}, per member per frame", whole * 1e6, "us",
                    target))
        out.append(("  of which steering, grid, walk sync", own * 1e6, "us", ""))
    kern = kernels()
    out.append(("  numpy batched kernels alone, 1,000 (sample + world), per char", kern * 1e6, "us",
                "(a gauge of this run's load)"))
    out.append(("  comparison: " + THREE_JS, 28.5, "us", "(midpoint, not measured here)"))
    h = headless()
    out.append(("crowd 1,000 members headless 1280x720, update+render", 1 / h["frame"], "fps", ""))
    out.append(("  draw calls / members drawn (of 1,000)", float(h["draw_calls"]), "",
                f"{h['instances']} drawn"))
    out.append(("crowd memory per member", memory_per_member() / 1024, "KB", ""))
    setup = f"from engine.run.app import App\napp = App.load('games/crowd.yaml', {_sets(1000)!r})"
    import tempfile

    out.append(("first step, 1,000 members, cold numba cache", first_step(setup, tempfile.mkdtemp()) * 1e3, "ms",
                "(compiles the pool's loops)"))
    out.append(("first step, 1,000 members, warm cache", first_step(setup, None) * 1e3, "ms", ""))
    return out


bench(rows, "crowd")
