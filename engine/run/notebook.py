"""What a Sim shows in a notebook (Jupyter, VS Code, Colab): its frame as PNG, a video of
the next seconds as an inline mp4, and a metric over the next seconds as a matplotlib
figure. No IPython import: the objects returned carry the `_repr_*_` methods Jupyter
calls, so a plain script can use them too (`.data`, `.save(path)`).

    sim = engine.open("games/hw4.yaml")
    sim                              # the current frame, inline (Sim._repr_png_)
    sim.video(2.0)                   # the next 2 s as an mp4 player, inline
    sim.plot("kinetic_energy", 2.0)  # the next 2 s of a metric, inline
"""

from __future__ import annotations

import base64
import io
import tempfile
from pathlib import Path

import numpy as np

from engine.errors import EngineError


def png(rgb: np.ndarray) -> bytes:
    """PNG bytes of an RGB uint8 image."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="PNG")
    return buf.getvalue()


class InlineVideo:
    """An encoded video that a notebook shows as a player (`_repr_html_`)."""

    def __init__(self, data: bytes, mimetype: str, frames: int, fps: float):
        self.data, self.mimetype, self.frames, self.fps = data, mimetype, frames, fps

    def save(self, path: str | Path) -> None:
        from engine.core.output import write_atomic

        write_atomic(path, self.data)

    def _repr_html_(self) -> str:
        if self.mimetype == "image/gif":
            return f'<img src="data:image/gif;base64,{base64.b64encode(self.data).decode()}"/>'
        return (f'<video controls loop autoplay muted playsinline><source type="{self.mimetype}" '
                f'src="data:{self.mimetype};base64,{base64.b64encode(self.data).decode()}"></video>')

    def __repr__(self) -> str:
        return f"<InlineVideo {self.mimetype}, {self.frames} frames at {self.fps:g} fps, {len(self.data)} bytes>"


def video(sim, seconds: float, width: int, height: int, fps: float | None, fmt: str) -> InlineVideo:
    """Render the current frame, then step `seconds` and render each frame, encoded."""
    from engine.run.video import Video

    if not seconds >= 0:
        raise ValueError("seconds must be 0 or more")
    steps = round(seconds / sim.dt)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / f"sim.{fmt}"
        v = Video(str(out), sim.dt, fps)
        try:
            v.offer(lambda: sim.render(width, height))
            for _ in range(steps):
                sim.step()
                v.offer(lambda: sim.render(width, height))
            v.commit()
        except BaseException:
            v.discard()
            raise
        return InlineVideo(out.read_bytes(), "video/mp4" if fmt == "mp4" else "image/gif", v.count, v.fps)


def lookup(state: dict, what: str) -> float:
    """A number of a state by metric name (`kinetic_energy`) or dotted path
    (`entities.bob.position.1`)."""
    from engine.run.dump import state_value

    if what in state["metrics"]:
        return float(state["metrics"][what])
    try:
        return float(state_value(state, what))
    except (KeyError, TypeError, ValueError):
        metrics = ", ".join(sorted(state["metrics"])) or "none"
        raise EngineError(f"no '{what}' in the state (metrics: {metrics}; or a dotted path like "
                          f"entities.NAME.position.1)", "sim") from None


def _figure_class():
    """matplotlib's Figure that shows itself as PNG in a notebook, pyplot or not."""
    from matplotlib.figure import Figure

    class PlotFigure(Figure):
        def _repr_png_(self) -> bytes:
            buf = io.BytesIO()
            self.savefig(buf, format="png")
            return buf.getvalue()

    return PlotFigure


def plot(sim, what: str, seconds: float, ax=None, label: str | None = None):
    """Step `seconds`, plotting `what` against t from the current frame on; into `ax`
    when given (to compare runs on one axes). Returns the figure."""
    states = [sim.state()]
    lookup(states[0], what)   # a misspelt name fails before the run
    for _ in range(round(seconds / sim.dt)):
        sim.step()
        states.append(sim.state())
    if ax is None:
        fig = _figure_class()(figsize=(6, 3.2), dpi=100)
        ax = fig.add_subplot(1, 1, 1)
        ax.set_xlabel("t (s)")
        ax.set_title(what)
    ax.plot([s["t"] for s in states], [lookup(s, what) for s in states],
            label=label or Path(sim.app.scene.path).stem)
    ax.legend(loc="best", fontsize="small")
    ax.figure.tight_layout()
    return ax.figure
