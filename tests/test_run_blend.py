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


def test_sync_walk_sets_the_walk_clocks_at_the_blends_cadence_from_its_unit_speeds():
    """The run blend hands sync_walk the stride speed to follow instead of rewriting the
    clocks after it: members at 0, 0.01, 1, 1.5, 1.8 and 2.5 m/s (the band 1.5 to 2.1 m/s)
    get walk rates speed / ((1 - u) 1 m + u 2.1 m) / 1 s, their own walk's 1 m/s below the
    band; the one at 0 fades to idle at rate 1; one member alone through sync_walk gets the
    same rate as the pool's row."""
    from engine.animation.locomotion import STOP_SPEED, sync_walk
    from engine.animation.pool_playback import sync_walk_members

    pool = _pool(6)
    blend, ch = _blend(pool), pool.characters[0]
    walk, idle = ch.clip_index("walk"), ch.clip_index("idle")
    v = np.array([0.0, 0.01, 1.0, 1.5, 1.8, 2.5])
    members = np.arange(6)
    pb = pool.playback
    pb.clip[:], pb.speed[:] = walk, 7.0
    unit = blend.unit_speeds(members, v)
    u = np.clip((v - 1.5) / 0.6, 0.0, 1.0)
    assert np.allclose(blend.u, u) and np.array_equal(blend.speed, v)
    assert np.allclose(unit, (1 - u) * 1.0 + u * 2.1)
    sync_walk_members(pb, members, v, walk, idle, unit, STOP_SPEED)
    assert pb.clip[0] == idle and pb.speed[0] == 1.0
    assert np.allclose(pb.speed[1:], v[1:] / ((1 - u[1:]) * 1.0 + u[1:] * 2.1))
    assert pb.speed[4] == pytest.approx(1.8 / 1.55)   # inside the band: u = 0.5
    one = _pool(1)
    solo = _blend(one)
    sync_walk(one.characters[0], 1.8, walk, idle, solo.unit_speed(0, 1.8))
    assert one.playback.speed[0] == pytest.approx(pb.speed[4]) and solo.u[0] == pytest.approx(0.5)


def test_attach_looks_the_run_clip_up_once_and_a_required_one_must_exist():
    """attach: '' is no blend; a clip the model lacks is no blend (hw2 and hw3's default
    `run`), or with `required` (the crowd's) a KeyError listing the clips; a named clip
    makes the pool's blend once and gives it back after."""
    pool = _pool(2)
    walk, idle = pool.characters[0].clip_index("walk"), pool.characters[0].clip_index("idle")
    assert run_blend.attach(pool, walk, "", idle) is None
    assert run_blend.attach(pool, walk, "sprint", idle) is None and pool.blend is None
    with pytest.raises(KeyError, match=r"no clip 'sprint' \(clips: 0: idle, 1: walk"):
        run_blend.attach(pool, walk, "sprint", idle, required=True)
    blend = run_blend.attach(pool, walk, "run", idle, required=True)
    assert isinstance(blend, run_blend.RunBlend) and pool.blend is blend
    assert blend.run == pool.characters[0].clip_index("run")
    assert run_blend.attach(pool, walk, "run", idle) is blend
