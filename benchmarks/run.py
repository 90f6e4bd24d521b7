"""Speed and memory benchmarks: `python -m benchmarks.run [NAME ...]` prints a table of
medians next to their targets (and the comparison each issue names). Not timed tests."""

from __future__ import annotations

import json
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


def python_json(code: str, env: dict | None = None) -> dict:
    """Run Python source in a fresh process from the repository root; the JSON object on
    its last line of output (a fresh process: start-up, caches and GL contexts its own)."""
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True,
                          env=env)
    return json.loads(proc.stdout.strip().splitlines()[-1])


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
def empty_render():
    """Headless frame time of games/empty.yaml at 1280x720 (llvmpipe here)."""
    import pyglet

    pyglet.options.headless = True
    from engine.graphics.context import open_window
    from engine.run.app import App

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


@bench
def pose_eval():
    """hw1: sample every channel, local-to-world and palette for the 22-joint guy; one
    character, and 1,000 characters at 1,000 distinct clip times evaluated together."""
    import numpy as np

    from engine.animation.local_to_world import world_affine_soa, world_matrices
    from engine.animation.palette import palette, palette_soa
    from engine.animation.sampling import compile_clip, sample
    from engine.assets import load_model

    model = load_model(ROOT / "assets/lowpoly_guy.glb")
    sk, skin = model.skeleton, model.skins[0]
    clip = compile_clip(model.clip("walk"))
    state = {"t": 0.0}

    def one():
        state["t"] = (state["t"] + 0.0137) % 1.0
        T, R, S = sample(clip, sk, state["t"])
        return palette(world_matrices(sk, T, R, S), skin)

    times = np.linspace(0.0, clip.duration, 1000)
    clip32 = compile_clip(model.clip("walk"), np.float32)

    def crowd(c):
        T, R, S = sample(c, sk, times)
        return palette_soa(*world_affine_soa(sk, T, R, S), skin)

    t1 = median_time(one, repeat=7, number=500)
    t2 = median_time(lambda: crowd(clip32), repeat=7, number=3)
    t3 = median_time(lambda: crowd(clip), repeat=7, number=3)
    return [("pose eval, 1 character", t1 * 1e6, "us", "< 150 us"),
            ("pose eval, 1000 characters, per character (float32)", t2 / 1000 * 1e6, "us", "< 10 us"),
            ("  the same in float64", t3 / 1000 * 1e6, "us", "")]


@bench
def cpu_skinning():
    """hw1: CPU skinning of 100,000 vertices with 4 influences (the per-frame job on a
    mesh prepared once), float32 and float64; linear blend and dual quaternions timed in
    turn, run by run, so both see the same load."""
    import numpy as np

    from engine.animation import dqs
    from engine.animation.skinning import prepare, skin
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
        lin, dq = [], []
        for _ in range(7):
            lin.append(median_time(lambda m=mesh: skin(pal, m), repeat=1))
            dq.append(median_time(lambda m=mesh: dqs.skin("dqs", pal, m), repeat=1))
        lin_ms, dq_ms = statistics.median(lin) * 1e3, statistics.median(dq) * 1e3
        rows.append((f"CPU skinning 100k vertices, {name}", lin_ms, "ms", "< 10 ms"))
        rows.append((f"  dual quaternions, {name} / ratio to linear blend", dq_ms, "ms",
                     f"{dq_ms / lin_ms:.2f}x (target <= 2x)"))
    return rows


@bench
def hw1_headless():
    """hw1: games/hw1.yaml headless at 1280x720 (llvmpipe here), update and render
    together, in a fresh process; and that process's peak memory."""

    code = (
        "import json, resource, time, sys\n"
        "from engine.run.app import App\n"
        "from engine.graphics.context import open_window\n"
        "app = App.load('games/hw1.yaml')\n"
        "w = open_window(640, 360, 'bench', headless=True, samples=4)\n"
        "from pyglet import gl\n"
        "from engine.graphics.renderer import Renderer\n"
        "r = Renderer(w, app.settings)\n"
        "def frame():\n"
        "    app.step(); r.render(app); gl.glFinish()\n"
        "for _ in range(10): frame()\n"
        "ts = []\n"
        "for _ in range(7):\n"
        "    t0 = time.perf_counter()\n"
        "    for _ in range(20): frame()\n"
        "    ts.append((time.perf_counter() - t0) / 20)\n"
        "ts.sort()\n"
        "upd = []\n"
        "for _ in range(200):\n"
        "    t0 = time.perf_counter(); app.step(); upd.append(time.perf_counter() - t0)\n"
        "upd.sort()\n"
        "print(json.dumps({'frame': ts[3], 'update': upd[100],"
        " 'rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))\n"
    )
    r = python_json(code)
    return [("hw1.yaml headless 1280x720, update+render", 1 / r["frame"], "fps", ">= 60 fps"),
            ("  frame time", r["frame"] * 1e3, "ms", ""),
            ("  update alone (no render)", r["update"] * 1e3, "ms", ""),
            ("  peak memory of that process", r["rss_mb"], "MB", "< 300 MB")]


@bench
def offscreen():
    """Headless drawing into framebuffers (what `engine run --headless` and Sim.render do)
    beside drawing into the EGL pbuffer of the same context; Sim.render with read-back;
    and the video encoders' cost per frame. In a fresh process, llvmpipe here."""

    code = (
        "import json, statistics, tempfile, time\n"
        "from pyglet import options\n"
        "from engine.run.app import App\n"
        "from engine.graphics.context import open_window\n"
        "w = open_window(640, 360, 'bench', headless=True, samples=4)\n"
        "from pyglet import gl\n"
        "from engine.graphics.offscreen import Offscreen\n"
        "from engine.graphics.renderer import Renderer\n"
        "from engine.run.video import Video\n"
        "app = App.load('games/hw4.yaml')\n"
        "fbo = Offscreen(640, 360, 4)\n"
        "r_win, r_fbo = Renderer(w, app.settings), Renderer(fbo, app.settings)\n"
        "def med(fn, n=10):\n"
        "    ts = []\n"
        "    for _ in range(5):\n"
        "        t0 = time.perf_counter()\n"
        "        for _ in range(n): fn()\n"
        "        ts.append((time.perf_counter() - t0) / n)\n"
        "    return statistics.median(ts)\n"
        "def win():\n"
        "    gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0); r_win.render(app); r_win.read_pixels()\n"
        "def off():\n"
        "    fbo.begin(); r_fbo.render(app); fbo.read(r_fbo)\n"
        "win(); off()\n"
        "out = {'win': med(win), 'off': med(off), 'win2': med(win), 'off2': med(off)}\n"
        "import engine\n"
        "sim = engine.open('games/hw4.yaml'); sim.render(640, 360)\n"
        "out['sim'] = med(lambda: (sim.step(), sim.render(640, 360)))\n"
        "img = sim.render(640, 360)\n"
        "with tempfile.TemporaryDirectory() as d:\n"
        "    for ext in ('mp4', 'gif'):\n"
        "        v = Video(f'{d}/v.{ext}', 1 / 60); v.add(img)\n"
        "        out[ext] = med(lambda: v.add(img), n=30); v.commit()\n"
        "print(json.dumps(out))\n"
    )
    r = python_json(code)
    return [("hw4 frame + read-back 640x360 msaa 4, framebuffer", min(r["off"], r["off2"]) * 1e3, "ms",
             "(no slower than the pbuffer)"),
            ("  the same in the EGL pbuffer (before)", min(r["win"], r["win2"]) * 1e3, "ms", "(comparison)"),
            ("Sim.step + Sim.render(640, 360), hw4, msaa 4", r["sim"] * 1e3, "ms", ""),
            ("--video: add one 640x360 frame, mp4", r["mp4"] * 1e3, "ms", ""),
            ("  the same, gif", r["gif"] * 1e3, "ms", "")]


def _scene_update(scene: str, warm: int = 30, steps: int = 300) -> float:
    """Median seconds of one fixed step of `scene` with no rendering."""
    from engine.run.app import App

    app = App.load(str(ROOT / scene))
    for _ in range(warm):
        app.step()
    return median_time(app.step, steps)


@bench
def hw2_path():
    """hw2: arc-length table of a 100-segment path; 100,000 distance-to-parameter look-ups
    together; and games/hw2.yaml's update with no rendering."""
    import numpy as np

    from engine.geom.arc_length import build
    from engine.geom.bezier import spline_through

    rng = np.random.default_rng(0)
    pts = np.cumsum(rng.normal(size=(101, 3)) * [1, 0, 1], axis=0)
    spline = spline_through(pts)
    table = build(spline)
    s = rng.uniform(0, table.total, 100_000)
    return [("arc-length table, 100 segments", median_time(lambda: build(spline)) * 1e3, "ms", "< 5 ms"),
            ("100,000 distance -> parameter look-ups", median_time(lambda: table.param_at(s)) * 1e3, "ms",
             "< 20 ms"),
            ("hw2.yaml update (no render), per frame", _scene_update("games/hw2.yaml") * 1e3, "ms", "< 1 ms")]


@bench
def hw3_ik():
    """hw3: one CCD pass over the 7-joint priority list, at a target out of reach (every
    joint slerped back on every pass: the worst case) and averaged over the first 8 passes
    towards 200 reachable targets; 1,000 chains solved together for 10 passes; the three
    solvers on the same 1,000 reachable targets (share within 1 mm in 30 frames of 8
    passes, median passes); and games/hw3.yaml's update."""
    import numpy as np

    from engine.animation.ik import ccd_batch
    from engine.animation.ik.ccd import ccd_pass
    from engine.animation.ik.chain import distance
    from engine.animation.ik.solvers import SOLVERS
    from engine.animation.ik.testing import guy_chain, random_reachable
    from engine.assets import load_model
    from plugins.hw3 import SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY

    model = load_model(ROOT / "assets/lowpoly_guy.glb")
    chain = guy_chain(model, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
    chain.forward()
    far = (0.6, 1.3, 0.6)  # out of reach: every joint works, and is slerped back, on every pass
    one = median_time(lambda: ccd_pass(chain, far, 0.5), repeat=15, number=200)
    rng = np.random.default_rng(1)
    targets = [random_reachable(chain, rng) for _ in range(1000)]
    fresh = [guy_chain(model, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY) for _ in range(200)]

    def reaching():   # the first 8 passes from the rest pose towards 200 reachable targets
        for c, t in zip(fresh, targets, strict=False):
            c.rotations = list(c.rest)
            c.forward()
            for _ in range(8):
                ccd_pass(c, t, 0.5)

    reach_one = median_time(reaching, repeat=5) / (8 * len(fresh))
    b = len(targets)
    offsets, rest, limits = np.array(chain.offsets), np.array(chain.rest), np.array(chain.max_angle)
    bp, br = np.tile(chain.base_pos, (b, 1)), np.tile(chain.base_rot, (b, 1))
    tg = np.array(targets)

    def batch(dtype=np.float64):
        rot = np.tile(rest, (b, 1, 1))
        ccd_batch.solve(offsets, rest, limits, chain.priority, rot, bp, br, tg, 0.5, 10, dtype)

    rows = [("one CCD pass, 7 joints, target out of reach", one * 1e6, "us", "< 50 us"),
            ("one CCD pass, 7 joints, reachable targets", reach_one * 1e6, "us", "< 50 us"),
            ("1000 chains x 10 CCD passes, vectorised", median_time(batch, repeat=7) * 1e3, "ms", "< 20 ms"),
            ("  the same in float32", median_time(lambda: batch(np.float32), repeat=7) * 1e3, "ms", "")]
    damping = {"ccd": 0.5, "fabrik": 1.0, "dls": 0.05}
    for name, solve in SOLVERS.items():
        ok, used_all = 0, []
        t0 = time.perf_counter()
        for t in targets:
            c = guy_chain(model, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
            used = 0
            for _frame in range(30):
                used += solve(c, t, 8, damping[name], 1e-4)
                if distance(c.effector, t) < 1e-3:
                    ok += 1
                    used_all.append(used)
                    break
        per = (time.perf_counter() - t0) / len(targets)
        rows.append((f"  {name}: share within 1 mm", 100 * ok / len(targets), "%", ">= 95% (CCD), 99% (best)"))
        rows.append((f"  {name}: median passes / time per target", float(np.median(used_all)), "",
                     f"{per * 1e3:.2f} ms"))
    rows.append(("hw3.yaml update (no render), per frame", _scene_update("games/hw3.yaml") * 1e3, "ms", "< 1 ms"))
    return rows


@bench
def hw4_chain():
    """hw4: one step (dt = 1/240 s) of the hanging chain at 10, 50 and 200 links after 1 s
    of swinging, beside PyBullet's on the same chain (optional: pip install pybullet), and
    games/hw4.yaml's update per frame."""
    from benchmarks import pybullet_chain
    from engine.run.app import App

    rows, ours = [], {}
    for links in (10, 50, 200):
        app = App.load(str(ROOT / "games/chain.yaml"), [f"chain.links={links}", "physics.substeps=1"], dt=1 / 240)
        for _ in range(240):
            app.step()
        ours[links] = median_time(app.step, repeat=7, number=10) * 1e3
        rows.append((f"chain step, {links} links (dt 1/240 s)", ours[links], "ms",
                     "<= 10x PyBullet at 50 links"))
        if pybullet_chain.available():
            pb = pybullet_chain.Chain(links)
            for _ in range(240):
                pb.step()
            theirs = median_time(pb.step, repeat=7, number=10) * 1e3
            pb.close()
            rows.append(("  PyBullet, same chain / ratio ours:theirs", theirs, "ms", f"{ours[links] / theirs:.1f}x"))
    if not pybullet_chain.available():
        rows.append(("  PyBullet: not installed (pip install pybullet)", float("nan"), "", ""))
    rows.append(("  chain cost 50 -> 200 links", ours[200] / ours[50], "x", "<= 6x"))
    rows.append(("hw4.yaml update (no render), per frame", _scene_update("games/hw4.yaml") * 1e3, "ms", "< 4 ms"))
    return rows


@bench
def batch_runs():
    """engine batch: a 16-job sweep of games/pendulum.yaml (1 s each) on 1 and 2 local
    workers (each job a fresh forked process), and Ray's cost per job beside the pool's."""
    import os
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


@bench
def mocap():
    """Issue 13: reading the CMU capture 01_01.bvh (2,752 frames, 31 joints) beside numpy's
    loadtxt of its motion numbers alone (the floor for the parse), and retargeting it onto
    the guy, feet free and locked. Without the conformance file, the committed synthetic
    walk (121 frames) stands in."""
    import numpy as np

    from engine.animation import joint_maps
    from engine.animation.retarget import retarget
    from engine.assets import load_model
    from engine.assets.bvh import load_bvh

    path = ROOT.parent / "shared" / "conformance" / "bvh" / "01_01.bvh"
    label = "01_01.bvh"
    if not path.exists():
        path, label = ROOT / "assets" / "mocap" / "synthetic_walk.bvh", "synthetic_walk.bvh (01_01.bvh absent)"
    text = path.read_text()
    body = text[text.index("Frame Time"):].split("\n", 1)[1]
    guy = load_model(ROOT / "assets/lowpoly_guy.glb")
    src = load_bvh(path)
    jmap = joint_maps.choose(src.skeleton.names, str(path))
    read = median_time(lambda: load_bvh(path), repeat=7)
    floor = median_time(lambda: np.loadtxt(body.splitlines()), repeat=5)
    free = median_time(lambda: retarget(src, src.clips[0], guy, jmap, "r"), repeat=7)
    lock = median_time(lambda: retarget(src, src.clips[0], guy, jmap, "r", "lock"), repeat=5)
    return [(f"read {label}", read * 1e3, "ms", "< 500 ms"),
            ("  numpy.loadtxt of its motion numbers alone", floor * 1e3, "ms", "(comparison)"),
            (f"retarget {label} onto the guy", free * 1e3, "ms", "< 1000 ms"),
            ("  with --feet lock", lock * 1e3, "ms", "")]


@bench
def hw4_rotation():
    """Issue 19: a step with the splitting rotation update beside one with the old
    first-order update (Params.rotation), on the 200-link chain (dt 1/240 s) and
    games/hw4.yaml: one run of each scene, the two updates taking turns at ten steps each
    (so both are timed on the same states, with the same bodies asleep); and the drift of
    |L| and energy of the free box over 20 s, ours before / after and PyBullet's."""
    from benchmarks import pybullet_chain, tumble
    from engine.run.app import App

    scenes = {"200-link chain step (dt 1/240 s)": ("games/chain.yaml", ["chain.links=200", "physics.substeps=1"],
                                                   1 / 240),
              "hw4.yaml update (no render), per frame": ("games/hw4.yaml", [], None)}
    rows = []
    for label, (scene, sets, dt) in scenes.items():
        app = App.load(str(ROOT / scene), sets, dt=dt)
        params = app.resources["physics"].params
        for _ in range(240):
            app.step()
        times = {"first_order": [], "splitting": []}
        for _ in range(25):
            for rotation, ts in times.items():
                params.rotation = rotation
                ts.append(median_time(app.step, repeat=1, number=10))
        old, new = (statistics.median(times[r]) * 1e3 for r in ("first_order", "splitting"))
        rows.append((f"{label}, first-order rotation", old, "ms", ""))
        rows.append(("  the same, splitting rotation / ratio", new, "ms", f"{new / old:.3f}x (<= 1.10x)"))
    for dt, name in ((1 / 60, "1/60"), (1 / 240, "1/240"), (1 / 960, "1/960")):
        for rotation, what in (("first_order", "first order (before)"), ("splitting", "splitting (after)")):
            dl, de = tumble.ours(dt, rotation)
            rows.append((f"free box 20 s at {name} s, {what}: energy drift", 1e6 * de, "ppm",
                         f"|L| drift {dl:.2g}, energy {de:.2g} (relative)"))
    if pybullet_chain.available():
        dl, de = tumble.pybullet(1 / 240)
        rows.append(("free box 20 s at 1/240 s, PyBullet: energy drift", 1e6 * de, "ppm",
                     f"|L| drift {dl:.2g}, energy {de:.2g} (relative)"))
    else:
        rows.append(("  PyBullet: not installed (pip install pybullet)", float("nan"), "", ""))
    return rows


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


@bench
def crowd():
    """issue 12: the crowd's update per member at 100 / 1,000 / 10,000, fps, memory
    (benchmarks/crowd.py), beside three.js's AnimationMixer figure."""
    from benchmarks.crowd import rows

    return rows()


def first_step(setup: str, cache: str | None) -> float:
    """Seconds of the first fixed step of the `app` that `setup` (Python source) makes,
    in a fresh process; `cache`: a numba cache folder (a fresh one: cold, the compiled
    loops built on that step), None: the checkout's own (warm once it has run)."""
    import os

    code = (f"import json, time\n{setup}\nt0 = time.perf_counter()\napp.step()\n"
            "print(json.dumps({'seconds': time.perf_counter() - t0}))\n")
    env = dict(os.environ)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    return python_json(code, env)["seconds"]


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
    import os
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


@bench
def ragdoll():
    """issue 14: games/ragdoll.yaml per frame while the guy falls and at rest, beside
    PyBullet stepping the same capsules on ball joints (benchmarks/ragdoll.py)."""
    from benchmarks.ragdoll import rows

    return rows()


@bench
def physics_piles():
    """issue 23: piles of 100 and 300 boxes, mean and p95 ms per frame over the first 5 s
    after the drop, beside PyBullet (benchmarks/pile.py; sizes: BENCH_PILES=100)."""
    import os

    from benchmarks.pile import impact_rows

    return impact_rows([int(s) for s in os.environ.get("BENCH_PILES", "100,300").split(",")])


@bench
def physics_faults():
    """issue 23: the fault corpus (creep, slide, overlaps, fast ball, mass ratio), the
    World beside PyBullet on the same bodies (benchmarks/physics_faults.py)."""
    from benchmarks.physics_faults import rows

    return rows()


def main(argv: list[str]) -> int:
    if any(a in ("-h", "--help") for a in argv):
        print("python -m benchmarks.run [NAME ...]: run the named benchmarks (all by default) and print\n"
              "a table of medians beside their targets. Names: " + ", ".join(BENCHES))
        return 0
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
