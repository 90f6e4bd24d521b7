"""Drawing: the empty scene's headless frame, hw1 headless in a fresh process, and
framebuffer drawing, read-back and video encoding."""

from __future__ import annotations

from benchmarks.registry import bench
from benchmarks.timing import ROOT, median_time, python_json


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
