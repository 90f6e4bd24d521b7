"""`Sim.state()` against the dumps of every mode: it is the `--no-render` line whether or
not the Sim has drawn anything; `state(rendered=True)` of a Sim that draws every frame is
the `--headless` line; and the two lines differ only by the renderer's metrics."""

from __future__ import annotations

import json

import pytest
from helpers import ROOT, engine

import engine as engine_pkg
from engine.builtins.core import RENDERER_METRICS

FRAMES = 12


def dump(tmp_path, scene: str, mode: str) -> list[dict]:
    out = tmp_path / f"{mode}.jsonl"
    proc = engine("run", scene, f"--{mode}", "--frames", str(FRAMES), "--size", "320x180",
                  "--dump-state", str(out))
    assert proc.returncode == 0, proc.stderr
    return [json.loads(line) for line in out.read_text().splitlines()]


@pytest.mark.parametrize("scene", ["games/hw1.yaml", "games/crowd.yaml"])
def test_state_is_the_no_render_line_and_with_rendered_the_headless_one(tmp_path, scene):
    plain, headless = dump(tmp_path, scene, "no-render"), dump(tmp_path, scene, "headless")
    for p, h in zip(plain, headless, strict=True):   # what differs, exactly
        extra = set(h["metrics"]) - set(p["metrics"])
        assert "draw_calls" in extra and extra <= set(RENDERER_METRICS)
        assert {**h, "metrics": {k: v for k, v in h["metrics"].items() if k not in extra}} == p
    if scene == "games/crowd.yaml":
        assert "instances_drawn" in headless[-1]["metrics"]
    with engine_pkg.open(str(ROOT / scene), size=(320, 180)) as drawn, \
            engine_pkg.open(str(ROOT / scene), size=(320, 180)) as blind:
        drawn.render(320, 180)            # frame 0, as the headless run draws it
        for n in range(FRAMES):
            drawn.step()
            blind.step()
            assert drawn.state(rendered=True) == headless[n]
            assert drawn.state() == plain[n] == blind.state()   # drawing changes no state
            assert blind.state(rendered=True) == plain[n]       # nothing drawn: no renderer metrics
            drawn.render(320, 180)
