"""The guy's `run` clip (content/lowpoly_guy.py): a planted foot moves back at exactly
the stride / cycle its extras give (so a body moving at that speed leaves it still), a
flight phase with both feet off the ground, and walk and run on one gait phase for
blending (the left foot lands at the same share of each clip)."""

from __future__ import annotations

import numpy as np
from helpers import ROOT

from engine.animation.graph_phase import measure_gait
from engine.animation.local_to_world import world_matrices
from engine.animation.sampling import compile_clip, sample
from engine.assets import load_model


def _feet(model, name, fps=240):
    clip = model.clip(name)
    t = np.arange(0.0, clip.duration, 1 / fps)
    w = world_matrices(model.skeleton, *sample(compile_clip(clip), model.skeleton, t))
    return t, [w[model.skeleton.index(b), :, :3, 3] for b in ("Bone20", "Bone16")]


def test_run_planted_feet_match_the_stride_speed():
    model = load_model(ROOT / "assets" / "lowpoly_guy.glb")
    run = model.clip("run")
    speed = run.extras["stride_length"] / run.extras["cycle"]
    assert speed == np.float64(3.0) or abs(speed - 3.0) < 1e-9
    t, feet = _feet(model, "run")
    down = []
    for p in feet:
        planted = p[:, 1] < p[:, 1].min() + 3e-3   # within 3 mm of the floor
        v = np.gradient(p[:, 2], t)
        assert np.abs(v[planted][2:-2] + speed).max() < 0.05 * speed
        assert abs(planted.mean() - run.extras["stance"]) < 0.03
        down.append(planted)
    assert (~down[0] & ~down[1]).mean() > 0.2   # both feet up: a run, not a fast walk


def test_walk_and_run_share_a_touchdown_phase():
    model = load_model(ROOT / "assets" / "lowpoly_guy.glb")
    names = [c.name for c in model.clips]
    feet = [model.skeleton.index("Bone20"), model.skeleton.index("Bone16")]   # left, right
    walk, run = (measure_gait(model, names.index(n), feet) for n in ("walk", "run"))
    assert walk.cycles == run.cycles == 1
    assert abs(walk.down - run.down) < 0.02
    assert walk.stride == model.clip("walk").extras["stride_length"] and run.stride == model.clip("run").extras[
        "stride_length"]
