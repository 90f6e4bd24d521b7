"""The engine as a library, for notebooks and scripts: a scene you step, read, render and
send input to from Python, the same fixed steps `engine run` takes.

    import engine

    with engine.open("games/hw4.yaml", set=["physics.substeps=2"]) as sim:
        sim.step(n=60)                          # one simulated second
        bob = sim.state()["entities"]["bob"]    # exactly the --dump-state line of this frame
        image = sim.render(width=640, height=360)   # numpy uint8 (360, 640, 3), headless
        sim.send({"type": "key_press", "key": "SPACE"})  # a replay-format event
        sim.step()

`render` draws offscreen through EGL (no display needed) in one GL context shared by every
Sim of the process, the way `engine run --headless` draws, so it matches `--screenshot`
pixel for pixel. The simulation never needs OpenGL: a Sim that never renders opens none.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from engine.core.schema import Lines, build
from engine.errors import EngineError
from engine.run import dump
from engine.run.app import App
from engine.run.input import Event


class Sim:
    """A loaded scene: `step`, `state`, `render`, `send`, `close` (or use `with`)."""

    def __init__(self, scene: str, set: Iterable[str] = (), dt: float | None = None,
                 size: tuple[int, int] | None = None, watch: bool = False):
        overrides = list(set)
        self.app = App.load(scene, overrides, dt=dt)
        if size is not None:  # as `engine run --size WxH`: the window events are measured in
            self.app.settings.window[:] = size
            self.app.input.width, self.app.input.height = int(size[0]), int(size[1])
        self._pending: list[Event] = []
        self._targets: dict[tuple[int, int], Any] = {}
        self._closed = False
        self.watcher = None
        if watch:  # hot reload between steps, as `engine run --watch`
            from engine.run.watch import Watcher

            self.watcher = Watcher(self.app, lambda: App.load(scene, overrides, dt=dt))

    # -- reading ---------------------------------------------------------------------
    @property
    def frame(self) -> int:
        """Fixed steps taken so far."""
        return self.app.frame

    @property
    def time(self) -> float:
        """Simulated seconds so far (frame * dt)."""
        return self.app.time

    @property
    def dt(self) -> float:
        return self.app.dt

    def state(self, rendered: bool = False) -> dict:
        """The state of the current frame: exactly the object `engine run --no-render
        --dump-state` writes for it, whether or not this Sim has rendered (plain lists,
        floats and strings; a NaN in the state is an EngineError). `rendered=True` keeps
        the renderer's metrics (`draw_calls`, and `instances_drawn` with characters: the
        counts of the last frame `render` drew), the only keys a headless or window run's
        line adds; a Sim that renders after every step then gives that line exactly."""
        self._check_open()
        state = json.loads(dump.line(self.app))
        if not rendered:
            from engine.builtins.core import RENDERER_METRICS

            for key in RENDERER_METRICS:
                state["metrics"].pop(key, None)
        return state

    # -- driving ---------------------------------------------------------------------
    def step(self, n: int = 1) -> Sim:
        """Take `n` fixed steps of dt, delivering the events sent for each step first."""
        self._check_open()
        if n < 0:
            raise ValueError("n must be 0 or more")
        for _ in range(int(n)):
            if self.watcher is not None:
                self.watcher.step(self._one_step)
            else:
                self._one_step()
        return self

    def _one_step(self) -> None:
        due = [e for e in self._pending if e.frame <= self.app.frame]
        self._pending = [e for e in self._pending if e.frame > self.app.frame]
        for e in due:
            self.app.deliver(e)
        self.app.step()

    def send(self, event: Mapping[str, Any] | Event) -> None:
        """Queue an input event for the next step, as a replay file writes it:
        `{"type": "mouse_press", "x": 640, "y": 360, "button": "left"}` in window pixels
        (origin bottom left; the window is the scene's `settings.window` or `size`).
        A `frame` key delays it to that frame; an earlier frame is a ValueError."""
        self._check_open()
        if not isinstance(event, Event):
            data = dict(event)
            data.setdefault("frame", self.app.frame)
            event = build(Event, data, ("event",), Lines("event"))
            if event.key is not None:  # as replay files are checked: a misspelt key never matches
                from engine.keys import check_key

                try:
                    check_key(event.key)
                except ValueError as exc:
                    raise EngineError(f"event.{exc}", "event") from None
        if event.frame < self.app.frame:
            raise ValueError(f"event for frame {event.frame}, but the sim is at frame {self.app.frame}")
        self._pending.append(event)
        self._pending.sort(key=lambda e: e.frame)

    # -- drawing ---------------------------------------------------------------------
    def render(self, width: int = 640, height: int = 360) -> np.ndarray:
        """The current frame drawn offscreen: RGB uint8, shape (height, width, 3), top row
        first, with the scene's multisampling (`settings.msaa`)."""
        self._check_open()
        if width < 16 or height < 16:
            raise ValueError("width and height must be at least 16 pixels")
        from engine.graphics.offscreen import Offscreen, context

        context()
        key = (int(width), int(height))
        target = self._targets.get(key)
        if target is None:
            target = self._targets[key] = Offscreen(*key, samples=self.app.settings.msaa)
        if self.app.renderer is None:
            from engine.graphics.renderer import Renderer

            self.app.renderer = Renderer(target, self.app.settings)
        renderer = self.app.renderer
        renderer.window = target
        target.begin()
        renderer.render(self.app)
        return target.read(renderer)

    # -- notebooks -------------------------------------------------------------------
    preview_size: tuple[int, int] = (480, 270)   # the frame a notebook shows for a Sim

    def _repr_png_(self) -> bytes:
        """The current frame as PNG (`preview_size`): a notebook shows a Sim inline."""
        from engine.run.notebook import png

        return png(self.render(*self.preview_size))

    def video(self, seconds: float, width: int = 480, height: int = 270, fps: float | None = None,
              format: str = "mp4"):
        """Step `seconds` from the current frame, rendering each, as an inline video
        (`InlineVideo`: shown by a notebook, `.save(path)`, `.data`). mp4 needs imageio and
        imageio-ffmpeg (the [video] extra); "gif" needs only Pillow."""
        from engine.run.notebook import video

        self._check_open()
        if format not in ("mp4", "gif"):
            raise ValueError(f"format must be 'mp4' or 'gif', got {format!r}")
        return video(self, seconds, width, height, fps, format)

    def plot(self, what: str, seconds: float, ax=None, label: str | None = None):
        """Step `seconds`, plotting a metric (`kinetic_energy`) or a dotted path of the state
        (`entities.bob.position.1`) against t; into `ax` to compare runs on one axes.
        Returns the matplotlib figure (a notebook shows it inline)."""
        from engine.run.notebook import plot

        self._check_open()
        return plot(self, what, seconds, ax, label)

    # -- ending ----------------------------------------------------------------------
    def close(self) -> None:
        """Shut the plugins down and free the framebuffers; closing twice is harmless."""
        if self._closed:
            return
        self._closed = True
        try:
            self.app.shutdown()
        finally:
            for target in self._targets.values():
                target.delete()
            self._targets.clear()

    def _check_open(self) -> None:
        if self._closed:
            raise EngineError("this Sim is closed", self.app.scene.path)

    def __enter__(self) -> Sim:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<Sim {self.app.scene.path!r} frame {self.app.frame}>"


def open(scene: str, set: Iterable[str] = (), dt: float | None = None,
         size: tuple[int, int] | None = None, watch: bool = False) -> Sim:
    """Load `scene` (with `--set`-style overrides and an optional dt) as a Sim."""
    return Sim(scene, set=set, dt=dt, size=size, watch=watch)
