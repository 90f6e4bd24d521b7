"""`engine plot SCENE OUT.png`: run the scene with no rendering and plot what its plugins
show (hw2: the path from above with the arc-length samples, distance and speed over
time); a scene whose plugins draw nothing gets its dumped metrics over time."""

from __future__ import annotations

import io

from engine.core.output import write_atomic
from engine.errors import EngineError
from engine.run import dump
from engine.run.app import App
from engine.run.length import suggested_seconds


def plot_scene(app: App, out: str, seconds: float | None = None, replay=None) -> int:
    """Run `app` for `seconds` (or what a plugin suggests) and write the figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if seconds is None:
        seconds = suggested_seconds(app)
    frames = max(1, round(seconds / app.dt))
    history = dump.history(app, frames, replay, progress="plot")
    fig = plt.figure(figsize=(15, 4.8), dpi=100)
    drew = any(app.plugins.call("plot", app=app, history=history, figure=fig))
    if not drew:
        names = sorted({k for h in history for k in h["metrics"]})
        if not names:
            raise EngineError("nothing to plot: the scene's plugins draw no plot and dump no metrics",
                              app.scene.path)
        t = [h["t"] for h in history]
        for i, name in enumerate(names):
            ax = fig.add_subplot(1, len(names), i + 1)
            ax.plot(t, [h["metrics"].get(name, float("nan")) for h in history])
            ax.set_xlabel("t (s)")
            ax.set_title(name)
    fig.suptitle(f"{app.scene.name}: {frames} steps of {app.dt:.6g} s")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    write_atomic(out, buf.getvalue())
    return frames
