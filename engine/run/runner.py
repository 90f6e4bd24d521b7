"""Running an App: with no OpenGL, offscreen (EGL) or in a window, feeding replayed or
live input, dumping state, taking a screenshot or a video, reloading edited files
(`--watch`). Every mode runs the same fixed steps, so the same scene, replay and dt give
the same dump."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from engine.core.output import AtomicLines
from engine.core.system import RENDER_HZ, FixedClock, log
from engine.errors import EngineError
from engine.run import dump
from engine.run.app import App, ReplayFeed
from engine.run.extras import Extras
from engine.run.input import Event, Recorder, Replay, check_replay, load_replay
from engine.run.length import given_steps, suggested_seconds

DEFAULT_SECONDS = 1.0  # headless and --no-render runs without --frames/--seconds/--replay
FALLBACK_SECONDS = 10.0  # a window was asked for but there is no display: offscreen instead


@dataclass
class RunOptions:
    headless: bool = False
    no_render: bool = False
    frames: int | None = None
    seconds: float | None = None
    replay: str | None = None
    record: str | None = None
    dump_state: str | None = None
    screenshot: str | None = None
    size: tuple[int, int] | None = None
    video: str | None = None
    video_fps: float | None = None
    watch: Callable[[], App] | None = None  # --watch: how to load the scene again
    render_last_only: bool = False  # headless: simulate, then render the final frame once


def frame_count(opts: RunOptions, dt: float, replay: Replay | None) -> int | None:
    """How many fixed steps to run; None means until the window closes."""
    n = given_steps(dt, opts.frames, opts.seconds, replay)
    if n is not None:
        return n
    if opts.headless or opts.no_render:
        return round(DEFAULT_SECONDS / dt)
    return None


def run(app: App, opts: RunOptions) -> None:
    """Run the app as `opts` say; outputs are complete or absent."""
    if opts.size is not None:
        app.settings.window[:] = opts.size
        app.input.width, app.input.height = opts.size
    replay = None
    if opts.replay:
        replay = load_replay(opts.replay)
        check_replay(replay, opts.replay, app.scene.path, app.dt)
    if opts.screenshot and opts.no_render:
        raise EngineError("--screenshot needs rendering; drop --no-render or use --headless")
    if opts.video_fps is not None and not opts.video:
        raise EngineError("--video-fps needs --video OUT.mp4|OUT.gif")
    if opts.video and opts.no_render:
        raise EngineError("--video needs rendering; drop --no-render or use --headless")
    _check_record(opts)
    n = frame_count(opts, app.dt, replay)
    width, height = int(app.settings.window[0]), int(app.settings.window[1])
    feed = ReplayFeed(replay, width, height) if replay else None
    if opts.record:
        app.recorder = Recorder(app.scene.path, app.dt, (width, height))
    extras = Extras(app, opts.video, opts.video_fps, opts.watch)
    dumper = AtomicLines(opts.dump_state) if opts.dump_state else None
    ok = False
    try:
        if opts.no_render:
            _run_steps(app, n, feed, dumper, None, extras)
        elif opts.headless:
            _run_headless(app, n, feed, dumper, opts.screenshot, width, height, extras,
                          opts.render_last_only)
        else:
            _run_window(app, n, feed, dumper, opts.screenshot, width, height, extras)
        ok = True
    finally:
        extras.close(ok)
        if dumper is not None:
            dumper.commit() if ok else dumper.discard()
        if app.recorder is not None:
            app.recorder.write(opts.record)
        app.shutdown()


def offscreen_instead(app: App, opts: RunOptions) -> str:
    """No display for the window a plain `engine run` wants: render offscreen instead, for
    the length the scene suggests (or FALLBACK_SECONDS), into a screenshot. Returns the
    one line that says so."""
    opts.headless = True
    opts.render_last_only = not opts.video  # a video wants every frame drawn
    _check_record(opts)
    if opts.frames is None and opts.seconds is None and not opts.replay:
        opts.seconds = suggested_seconds(app, FALLBACK_SECONDS)
    if not opts.screenshot:
        opts.screenshot = f"{app.scene.name}-offscreen.png"
    length = (f"{opts.frames} frames" if opts.frames is not None else f"{opts.seconds:.4g} s" if opts.seconds
              else "the replay")
    return (f"engine: no display, so rendering offscreen instead: {length} of {app.scene.path}, "
            f"the last frame saved to {opts.screenshot}")


def _check_record(opts: RunOptions) -> None:
    if opts.record and (opts.headless or opts.no_render) and not opts.replay:
        raise EngineError("--record: there is no live input to record without a window (open one on "
                          "a display, or give --replay FILE to record a replayed session again)")


def _deliver(app: App, event: Event) -> None:
    if event.type == "key_press" and event.key == "F1" and app.renderer is not None:
        app.renderer.show_overlay = not app.renderer.show_overlay
    app.deliver(event)


def _one_step(app: App, feed: ReplayFeed | None, dumper, extras: Extras | None = None) -> None:
    if extras is not None and extras.watcher is not None:  # polls the files; errors pause
        return extras.watcher.step(lambda: _one_step(app, feed, dumper))
    if feed is not None:
        feed.apply(app, lambda e: _deliver(app, e))
    app.step()
    if dumper is not None:
        dumper.write(dump.line(app))


def _run_steps(app: App, n: int, feed, dumper, render, extras: Extras) -> None:
    from engine.run.progress import bar

    with bar(n, "run") as progress:
        for _ in range(n):
            _one_step(app, feed, dumper, extras)
            if render is not None:
                render()
            progress.update()


def _run_headless(app: App, n: int, feed, dumper, screenshot, width, height, extras: Extras,
                  last_only: bool = False) -> None:
    from engine.graphics.offscreen import Offscreen, context

    # Multisampling costs a software rasteriser about 2x: only pay it for a picture. With a
    # screenshot and no video, the frames before the last are drawn (hooks and metrics as
    # ever) into a plain framebuffer that nobody reads, and only the last one multisampled.
    samples = app.settings.msaa if screenshot or extras.video else 0
    context()  # the process's hidden EGL context; frames go to a framebuffer of the run's size
    target = Offscreen(width, height, samples)
    draft = Offscreen(width, height, 0) if target.samples and not extras.video and not last_only else target
    from engine.graphics.renderer import Renderer  # pyglet.gl only after the options are set

    try:
        app.renderer = Renderer(target, app.settings)
        drawn = [0]

        def render() -> None:
            c = app.counters
            c.steps = 1
            busy = c.update_ms + c.render_ms  # headless: frames as fast as they are made
            c.fps = 1e3 / busy if busy > 0 else 0.0
            t0 = time.perf_counter()
            into = target if last_only or drawn[0] == n else draft   # frame n is the last
            drawn[0] += 1
            app.renderer.window = into
            into.begin()
            extras.frame(lambda: app.renderer.render(app))
            c.render_ms = (time.perf_counter() - t0) * 1e3
            extras.offer(lambda: target.read(app.renderer))

        render()  # frame 0, so zero steps still give a picture
        _run_steps(app, n, feed, dumper, None if last_only else render, extras)
        if last_only and n:
            render()
        if screenshot:
            target.finish()
            app.renderer.screenshot(screenshot)
    finally:
        target.delete()
        if draft is not target:
            draft.delete()


def _run_window(app: App, n: int | None, feed, dumper, screenshot, width, height, extras: Extras) -> None:
    from engine.graphics.context import open_window

    window = open_window(width, height, app.settings.title, headless=False,
                         samples=app.settings.msaa)
    import pyglet

    from engine.graphics.renderer import Renderer
    from engine.run.window_events import attach

    app.renderer = Renderer(window, app.settings)
    extras.window_video(app, width, height)  # frame 0 of the video, drawn offscreen
    clock = FixedClock(app.dt, app.settings.max_steps_per_frame)
    pending: list[Event] = []
    attach(window, pending, live=feed is None)
    state = {"last": time.perf_counter(), "done": n == 0, "error": None}

    def tick(_dt: float) -> None:
        now = time.perf_counter()
        elapsed = now - state["last"]
        steps = clock.advance(elapsed)
        state["last"] = now
        if elapsed > 0:  # a smoothed frame rate for the overlay
            app.counters.fps = 0.9 * app.counters.fps + 0.1 / elapsed if app.counters.fps else 1 / elapsed
        t0 = time.perf_counter()
        try:
            for _ in range(steps):
                if state["done"]:
                    break
                while pending:
                    _deliver(app, pending.pop(0))
                _one_step(app, feed, dumper, extras)
                extras.window_video(app, width, height)
                if n is not None and app.frame >= n:
                    state["done"] = True
        except BaseException as exc:  # surfaced after the loop ends
            state["error"] = exc
            pyglet.app.exit()
        app.counters.steps = steps
        app.counters.update_ms = (time.perf_counter() - t0) * 1e3

    @window.event
    def on_draw() -> None:
        t0 = time.perf_counter()
        extras.frame(lambda: app.renderer.render(app))
        app.counters.render_ms = (time.perf_counter() - t0) * 1e3
        if state["done"]:
            if screenshot:
                app.renderer.screenshot(screenshot)
            pyglet.app.exit()  # the window closes after the loop returns

    pyglet.clock.schedule_interval(tick, 1.0 / RENDER_HZ)
    log.info("window open: %dx%d, dt=%g", width, height, app.dt)
    try:
        pyglet.app.run(1.0 / RENDER_HZ)
    finally:
        pyglet.clock.unschedule(tick)
        window.close()
    if state["error"] is not None:
        raise state["error"]
