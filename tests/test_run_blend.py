"""engine/animation/run_blend.py on the guy: one stride-speed rule shared with sync_walk
(graph_phase.stride_speed), its gait phase on `Gait.share`, and the clips it blends."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from engine.animation import graph_phase, run_blend
from engine.animation.character import Character
from engine.animation.locomotion import stride_speed
from engine.animation.pool import Pool
from engine.assets import character_models as ch_mod

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
GUY = ROOT / "assets/lowpoly_guy.glb"


def _pool(count: int = 1, walk_extras: dict | None = None) -> Pool:
    """A pool of the guy; `walk_extras` replace keys of his walk clip's extras (on a copy of
    the model: the loaded one is shared)."""
    members = []
    for i in range(count):
        ch = Character(model=str(GUY), clip="walk")
        ch_mod.attach(ch, GUY)
        if walk_extras:
            clips = [dataclasses.replace(c, extras={**c.extras, **walk_extras}) if c.name == "walk" else c
                     for c in ch.asset.clips]
            ch.asset = dataclasses.replace(ch.asset, clips=clips)
        members.append((i, ch))
    return Pool(str(GUY), members)


def _blend(pool: Pool, walk_max: float = 1.5) -> run_blend.RunBlend:
    ch = pool.characters[0]
    return run_blend.RunBlend(pool, ch.clip_index("walk"), ch.clip_index("run"), ch.clip_index("idle"), walk_max)


def test_walk_stride_speed_is_one_rule_for_sync_walk_and_the_run_blend():
    """The guy's walk (1 m a cycle, 1 s long) told by its extras it holds two 0.5 s cycles:
    sync_walk's stride speed and the run blend's walk speed are both 2 m/s (they were 2 and
    1 when each worked it out itself), and the graph's rule gives the same from the gait."""
    pool = _pool(walk_extras={"cycle": 0.5})
    ch, blend = pool.characters[0], _blend(pool, walk_max=1.0)   # 2 m/s: under the run's 2.1
    walk = ch.asset.clip("walk")
    assert graph_phase.clip_cycles(walk) == 2
    assert stride_speed(ch) == pytest.approx(2.0)
    assert blend.speeds[0] == pytest.approx(2.0) and blend.cycle[0] == pytest.approx(0.5)
    gait = graph_phase.measure_gait(ch.asset, ch.clip_index("walk"))
    assert graph_phase.stride_speed(walk, gait) == pytest.approx(2.0)
    plain = _pool()   # his own extras: 1 m per 1 s cycle, the run 2.1 m per 0.7 s
    assert stride_speed(plain.characters[0]) == pytest.approx(1.0)
    assert _blend(plain).speeds == [pytest.approx(1.0), pytest.approx(3.0)]


def test_gait_share_takes_arrays_as_the_run_blend_samples_them():
    """Gait.share and share_inverse give, for an array, the floats they give one by one."""
    model = _pool().characters[0].asset
    walk = model.clips.index(model.clip("walk"))
    gait = dataclasses.replace(graph_phase.measure_gait(model, walk),
                               warp=(np.array([0.0, 0.3, 1.0]), np.array([0.0, 0.5, 1.0])))
    x = np.linspace(0.0, 1.0, 11)
    assert np.array_equal(gait.share(x), [gait.share(float(v)) for v in x])
    assert np.array_equal(gait.share_inverse(x), [gait.share_inverse(float(v)) for v in x])
    assert isinstance(gait.share(0.15), float) and gait.share(0.15) == pytest.approx(0.25)
