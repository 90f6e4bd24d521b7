"""What a run does beside stepping and drawing: `--video` (frames to a file) and `--watch`
(hot reload, errors shown instead of ending the run). The runner calls these at fixed
points of every mode's loop; with neither option each is a plain pass-through."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


class Extras:
    """The run's video and watcher, either of which may be absent."""

    def __init__(self, app, video: str | None = None, video_fps: float | None = None,
                 watch: Callable | None = None):
        from engine.run.video import Video
        from engine.run.watch import Watcher

        self.video = Video(video, app.dt, video_fps) if video else None
        self.watcher = Watcher(app, watch) if watch is not None else None
        self._target = None  # windowed video: a framebuffer of the run's size

    def frame(self, draw: Callable[[], None]) -> None:
        """Draw one frame (under --watch an error is shown and the run goes on)."""
        if self.watcher is not None:
            self.watcher.frame(draw)
        else:
            draw()

    def offer(self, read: Callable[[], np.ndarray]) -> None:
        """A simulated frame was drawn: the video keeps it (reading its pixels) if due."""
        if self.video is not None:
            self.video.offer(read)

    def window_video(self, app, width: int, height: int) -> None:
        """In a window: draw the simulated frame offscreen at the run's size for the video,
        so resizing the window or its frame rate never changes what is recorded."""
        if self.video is None:
            return
        from engine.graphics.offscreen import Offscreen, render_into

        if self._target is None:
            self._target = Offscreen(width, height, app.settings.msaa)
        self.offer(lambda: render_into(app.renderer, self._target, app))

    def close(self, ok: bool) -> None:
        """The run ended: the video is written (ok) or removed (failed)."""
        self._target = None  # freed with the window's context, which is gone by now
        if self.video is not None:
            self.video.commit() if ok else self.video.discard()
