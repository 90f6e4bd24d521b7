"""Notebooks: a Sim shows its frame inline (PNG), `video` gives an inline mp4 of the next
seconds, `plot` a metric in one call; docs/quickstart.ipynb runs through a real Jupyter
kernel with no error output."""

from __future__ import annotations

import io

import numpy as np
import pytest
from helpers import ROOT
from PIL import Image

import engine
from engine.errors import EngineError

PENDULUM = str(ROOT / "games/pendulum.yaml")


def test_a_sim_shows_its_current_frame_as_png():
    with engine.open(PENDULUM) as sim:
        sim.preview_size = (160, 90)
        sim.step(20)
        shown = np.asarray(Image.open(io.BytesIO(sim._repr_png_())).convert("RGB"))
        assert np.array_equal(shown, sim.render(160, 90))   # the frame it is at, losslessly
        sim.step(20)
        assert not np.array_equal(np.asarray(Image.open(io.BytesIO(sim._repr_png_())).convert("RGB")), shown)


def test_video_is_the_next_seconds_as_an_inline_mp4(tmp_path):
    import imageio.v3 as iio

    with engine.open(PENDULUM) as sim:
        sim.step(6)
        clip = sim.video(0.5, width=160, height=96, fps=30)
        assert sim.frame == 36                   # it stepped half a second
        last = sim.render(160, 96)
    assert (clip.mimetype, clip.frames, clip.fps) == ("video/mp4", 16, 30)  # frames 6, 8, ..., 36
    assert clip._repr_html_().startswith("<video") and "base64," in clip._repr_html_()
    clip.save(tmp_path / "v.mp4")
    frames = iio.imread(tmp_path / "v.mp4")
    assert frames.shape == (16, 96, 160, 3)
    assert np.abs(frames[-1].astype(int) - last).mean() < 4   # lossy, but the same picture
    with engine.open(PENDULUM) as sim:
        gif = sim.video(0.1, 64, 32, format="gif")
        assert gif.mimetype == "image/gif" and gif._repr_html_().startswith("<img")
        with pytest.raises(ValueError, match="mp4"):
            sim.video(0.1, format="avi")


def test_plot_draws_a_metric_or_a_state_path_against_time():
    with engine.open(PENDULUM) as sim, engine.open(PENDULUM, set=["physics.damping=0.5"]) as damped:
        fig = sim.plot("kinetic_energy", seconds=1.0)
        (line,) = fig.axes[0].lines
        t, ke = line.get_data()
        assert len(t) == 61 and t[0] == 0 and t[-1] == pytest.approx(1.0)
        v = np.array(sim.state()["entities"]["bob"]["linear_velocity"])
        assert ke[-1] == pytest.approx(0.5 * v @ v)        # the 1 kg bob's own energy
        assert Image.open(io.BytesIO(fig._repr_png_())).size == (600, 320)
        damped.plot("entities.bob.position.0", 1.0, ax=fig.axes[0], label="damped")
        assert len(fig.axes[0].lines) == 2 and fig.axes[0].lines[1].get_label() == "damped"
        with pytest.raises(EngineError, match="kinetic_energy"):
            sim.plot("kinetic_enrgy", 1.0)


def test_the_quickstart_notebook_runs_through_a_kernel():
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    path = ROOT / "docs/quickstart.ipynb"
    nb = nbformat.read(path, as_version=4)
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    errors = [o for o in outputs if o.output_type == "error" or o.get("name") == "stderr"]
    assert not errors, errors
    kinds = {k for o in outputs for k in o.get("data", {})}
    assert {"image/png", "text/html"} <= kinds      # frames and plots; the video player
    html = [o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    assert any(h.startswith("<video") for h in html)
    printed = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "free" in printed and "damped" in printed
