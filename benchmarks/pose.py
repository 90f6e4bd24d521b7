"""hw1's pose jobs: sampling, local-to-world and palette for one character and for
1,000 (one CesiumMan beside three.js), and CPU skinning of 100,000 vertices."""

from __future__ import annotations

import os
import statistics
from pathlib import Path

from benchmarks.registry import bench
from benchmarks.timing import ROOT, median_time, python_json

CESIUM_MAN = ROOT.parent / "shared" / "conformance" / "gltf" / "CesiumMan.glb"
ROUNDS = 5   # ours and three.js's, taking turns
FIRST_FRAME = ("import json, time\nt0 = time.perf_counter()\nfrom engine.run.app import App\n"
               "app = App.load('games/hw1.yaml')\napp.step()\n"
               "print(json.dumps({'seconds': time.perf_counter() - t0}))\n")


def pool_of(path, count: int, precision: str = "float64"):
    """A pool of `count` characters playing `path`'s first clip, at distinct times."""
    import numpy as np

    from engine.animation import character as ch_mod
    from engine.animation.pool import Pool
    from engine.assets import character_models

    members = []
    for i in range(count):
        ch = ch_mod.Character(model=str(path), precision=precision)
        character_models.attach(ch, Path(path), pose=False)
        members.append((i, ch))
    pool = Pool(str(path), members)
    if count > 1:
        pool.playback.time[:] = np.linspace(0.0, pool.clips[0].duration, count)
    return pool


def frame_cost(pool, number: int) -> float:
    """Median seconds of one frame of a pool: clocks and sampling, world matrices, palettes."""
    def frame():
        pool.animate(1 / 60)
        pool.finish()
        return pool.palettes

    frame()
    return median_time(frame, repeat=7, number=number)


@bench
def pose_eval():
    """hw1: sample every channel, local-to-world and palette for the 22-joint guy: one
    character (a pool of one), and a pool of 1,000 at 1,000 distinct clip times; one
    CesiumMan (19 joints) beside three.js r187's AnimationMixer + updateMatrixWorld +
    skeleton.update in the same run; the first frame of games/hw1.yaml (load and one step,
    fresh process) with a cold and a warm numba cache."""
    import tempfile

    from benchmarks import threejs

    guy = ROOT / "assets/lowpoly_guy.glb"
    t1 = frame_cost(pool_of(guy, 1), 500)
    t2 = frame_cost(pool_of(guy, 1000, "float32"), 3)
    t3 = frame_cost(pool_of(guy, 1000), 3)
    rows = [("pose eval, 1 character (a pool of one)", t1 * 1e6, "us", "< 150 us"),
            ("pose eval, 1000 characters, per character (float32)", t2 / 1000 * 1e6, "us", "< 10 us"),
            ("  the same in float64", t3 / 1000 * 1e6, "us", "")]
    why = threejs.unavailable() or (None if CESIUM_MAN.exists() else "CesiumMan.glb not found beside the repo")
    if why:
        rows.append((f"  three.js comparison skipped: {why}", float("nan"), "", ""))
    else:   # rounds taking turns, so both see the same load; the medians of the rounds
        pool = pool_of(CESIUM_MAN, 1)
        ours, theirs = [], []
        for _ in range(ROUNDS):
            ours.append(frame_cost(pool, 500) * 1e6)
            theirs.append(threejs.pose(CESIUM_MAN)["frame_us"])
        ratio = statistics.median(a / b for a, b in zip(ours, theirs, strict=True))
        rows += [("pose, 1 CesiumMan: sample, world, palette", statistics.median(ours), "us",
                  f"{ratio:.2f}x three.js (<= 1.0x; median of {ROUNDS} rounds' ratios)"),
                 ("  three.js r187 mixer + updateMatrixWorld + skeleton.update", statistics.median(theirs), "us",
                  "(comparison)")]
    cold = python_json(FIRST_FRAME, dict(os.environ, NUMBA_CACHE_DIR=tempfile.mkdtemp()))["seconds"]
    warm = python_json(FIRST_FRAME)["seconds"]
    rows += [("hw1.yaml load + first step, cold numba cache", cold * 1e3, "ms", "(compiles the pose loops)"),
             ("  warm cache", warm * 1e3, "ms", "")]
    return rows


@bench
def cpu_skinning():
    """hw1: CPU skinning of 100,000 vertices with 4 influences (the per-frame job on a
    mesh prepared once), float32 and float64; linear blend and dual quaternions timed in
    turn, run by run, so both see the same load."""
    import numpy as np

    from engine.animation import dqs
    from engine.animation.skinning import output, prepare, skin
    from engine.math import quat

    rng = np.random.default_rng(0)
    v, j = 100_000, 22
    pal = np.tile(np.eye(4), (j, 1, 1))
    pal[:, :3, :3] = quat.to_matrix(quat.normalize(rng.normal(size=(j, 4))))  # rigid, as DQS needs
    pal[:, :3, 3] = rng.normal(size=(j, 3))
    pos = rng.normal(size=(v, 3))
    joints = rng.integers(0, j, size=(v, 4))
    w = rng.uniform(size=(v, 4))
    w /= w.sum(1, keepdims=True)
    rows = []
    for dtype, name in ((np.float32, "float32"), (np.float64, "float64")):
        mesh = prepare(pos, joints, w, dtype)
        out = output(mesh)
        lin, dq = [], []
        for _ in range(7):
            lin.append(median_time(lambda m=mesh, o=out: skin(pal, m, o), repeat=1))
            dq.append(median_time(lambda m=mesh, o=out: dqs.skin("dqs", pal, m, o), repeat=1))
        lin_ms, dq_ms = statistics.median(lin) * 1e3, statistics.median(dq) * 1e3
        rows.append((f"CPU skinning 100k vertices, {name}", lin_ms, "ms", "< 10 ms"))
        rows.append((f"  dual quaternions, {name} / ratio to linear blend", dq_ms, "ms",
                     f"{dq_ms / lin_ms:.2f}x (target <= 2x)"))
    return rows
