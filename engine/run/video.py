"""`--video OUT.mp4|OUT.gif`: rendered frames at the simulation's rate (or thinned to
`--video-fps`), encoded as H.264 through imageio's ffmpeg plugin (imageio-ffmpeg ships
the encoder) or as a GIF through Pillow. The file is complete or absent: frames go to a
temporary file beside it, renamed into place by `commit()` and removed by `discard()`.

    video = Video("out.gif", dt=1 / 60, fps=15)
    video.offer(lambda: pixels)      # once per simulated frame, frame 0 first
    video.commit()
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from engine.core.output import umask_mode
from engine.errors import EngineError

FORMATS = (".mp4", ".gif")
GIF_MAX_FPS = 50.0  # browsers play GIF delays under 20 ms as 100 ms
MP4_ARGS = ["-preset", "medium", "-crf", "20", "-threads", "1",  # one thread: the same bytes every run
            "-fflags", "+bitexact", "-flags:v", "+bitexact", "-map_metadata", "-1"]


def check_path(path: str) -> str:
    """The container from the file name (.mp4 or .gif), or a clear error."""
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise EngineError(f"--video {path}: give a file ending in .mp4 or .gif", path)
    if ext == ".mp4":
        try:
            import imageio  # noqa: F401
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise EngineError("--video .mp4 needs imageio and imageio-ffmpeg: pip install "
                              "'engine[video]' (a .gif needs nothing more)", path) from None
    return ext


def kept_frames(dt: float, fps: float) -> Callable[[int], bool]:
    """Which simulated frames a video at `fps` keeps: frame i when it is the first at or
    after a sample time k / fps (all of them when fps is the simulation's rate or more)."""
    rate = fps * dt

    def keep(i: int) -> bool:
        return i == 0 or math.floor(i * rate + 1e-9) > math.floor((i - 1) * rate + 1e-9)

    return keep


class Video:
    """Collects frames (RGB uint8, H x W x 3) for one output file."""

    def __init__(self, path: str, dt: float, fps: float | None = None):
        self.path = Path(path)
        self.ext = check_path(path)
        sim_rate = 1.0 / dt
        self.fps = min(sim_rate if fps is None else float(fps), sim_rate)
        if self.ext == ".gif":
            self.fps = min(self.fps, GIF_MAX_FPS)
        self._keep = kept_frames(dt, self.fps)
        self.offered = 0
        self.count = 0
        self.tmp: Path | None = None  # made with the first frame, beside the output
        self._writer = None  # mp4: the ffmpeg writer, opened with the first frame's size
        self._gif: list = []  # gif: palette images, written at commit
        self._size: tuple[int, int] | None = None

    def offer(self, read: Callable[[], np.ndarray]) -> None:
        """One simulated frame went by; `read()` gives its pixels, called only if kept."""
        i = self.offered
        self.offered += 1
        if self._keep(i):
            self.add(read())

    def add(self, rgb: np.ndarray) -> None:
        h, w = rgb.shape[:2]
        if self._size is None:
            self._size = (w, h)
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=self.ext, dir=self.path.parent)
            os.close(fd)
            self.tmp = Path(tmp)
        elif self._size != (w, h):
            raise EngineError(f"--video: frame size changed from {self._size[0]}x{self._size[1]} "
                              f"to {w}x{h}", str(self.path))
        if self.ext == ".mp4":
            self._add_mp4(rgb)
        else:
            self._add_gif(rgb)
        self.count += 1

    def _add_mp4(self, rgb: np.ndarray) -> None:
        if self._writer is None:
            import imageio.v2 as iio

            self._writer = iio.get_writer(str(self.tmp), format="FFMPEG", mode="I", fps=self.fps,
                                          codec="libx264", pixelformat="yuv420p", quality=None,
                                          macro_block_size=2, ffmpeg_log_level="error",
                                          output_params=MP4_ARGS)
        self._writer.append_data(np.ascontiguousarray(rgb))

    def _add_gif(self, rgb: np.ndarray) -> None:
        from PIL import Image

        img = Image.fromarray(np.ascontiguousarray(rgb))
        if not self._gif:  # one palette from the first frame: stable colours, a smaller file
            self._gif.append(img.quantize(colors=255, method=Image.Quantize.MEDIANCUT,
                                          dither=Image.Dither.NONE))
        else:
            self._gif.append(img.quantize(palette=self._gif[0], dither=Image.Dither.NONE))

    def commit(self) -> None:
        """Finish the file and rename it into place."""
        try:
            if self.count == 0:
                raise EngineError("--video: no frames were rendered", str(self.path))
            if self.ext == ".mp4":
                self._writer.close()
                self._writer = None
            else:
                self._write_gif()
            os.chmod(self.tmp, umask_mode())
            os.replace(self.tmp, self.path)
        except BaseException:
            self.discard()
            raise

    def _write_gif(self) -> None:
        # GIF delays are whole centiseconds: round the running time, so the mean rate is exact
        ends = [round((k + 1) * 100 / self.fps) for k in range(len(self._gif))]
        delays = [10 * (b - a) for a, b in zip([0] + ends[:-1], ends, strict=True)]
        first, *rest = self._gif
        first.save(self.tmp, format="GIF", save_all=True, append_images=rest, duration=delays,
                   loop=0, optimize=False)
        self._gif.clear()

    def discard(self) -> None:
        """The run failed: close the encoder and remove the temporary file."""
        if self._writer is not None:
            try:
                self._writer.close()
            except Exception:  # the encoder's own failure must not hide the run's
                pass
            self._writer = None
        self._gif.clear()
        if self.tmp is not None:
            self.tmp.unlink(missing_ok=True)

