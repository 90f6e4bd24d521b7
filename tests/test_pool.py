"""Character pools against the single-character reference path: the same clocks, clips,
cross-fades and switches give every joint's world matrix and every palette to 1e-9."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import skin_once

from engine.animation import character as ch_mod
from engine.animation.character import Character
from engine.animation.playback import advance, switch
from engine.animation.pool import Pool
from engine.animation.pool_playback import PoolPlayback, switch_members, sync_walk_members
from engine.assets import character_models

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
GUY = ROOT / "assets/lowpoly_guy.glb"

# (clip, start time, speed, loop): idle, walk, wave, the rest pose, a clamped clip
MEMBERS = [("idle", 0.3, 1.0, True), ("walk", 0.1, 1.7, True), ("wave", 2.2, 0.6, True), ("", 0.0, 1.0, True),
           ("wave", 2.2, 1.3, False), ("walk", 0.77, 0.9, True), ("idle", 2.9, 2.0, True)]
# frame -> (member, clip index, fade, restart); paused members at a frame
SWITCHES = {5: [(0, 1, 0.25, True), (3, 2, 0.25, True)], 9: [(1, 0, 0.4, False)], 12: [(5, 2, 0.0, True)],
            20: [(0, 2, 0.3, True), (6, 1, 0.1, False)], 33: [(2, 1, 0.5, False)]}
PAUSE = {15: 4, 25: 4}


def _make(spec, precision: str = "float64") -> Character:
    clip, t, speed, loop = spec
    ch = Character(model=str(GUY), clip=clip, speed=speed, loop=loop, precision=precision)
    character_models.attach(ch, GUY)
    ch.playback.time = t
    return ch


def _reference_step(ch: Character, dt: float) -> None:
    advance(ch.playback, dt, ch.compiled)
    ch_mod.update_pose(ch)
    ch_mod.finish_pose(ch)


def _run_both(frames: int = 45, dt: float = 1 / 60, precision: str = "float64", members=MEMBERS,
              switches=None):
    switches = SWITCHES if switches is None else switches
    singles = [_make(s) for s in members]
    pooled = [_make(s, precision) for s in members]
    pool = Pool(str(GUY), list(enumerate(pooled)))
    worst = 0.0
    for frame in range(frames):
        for i, clip, fade, restart in switches.get(frame, []):
            switch(singles[i].playback, clip, fade, restart)
            switch(pooled[i].playback, clip, fade, restart)
        if frame in PAUSE and PAUSE[frame] < len(members):
            k = PAUSE[frame]
            singles[k].playback.paused = pooled[k].playback.paused = not singles[k].playback.paused
        for ch in singles:
            _reference_step(ch, dt)
        pool.animate(dt)
        pool.finish()
        for i, ch in enumerate(singles):
            w = pooled[i].world
            assert w.shape == ch.world.shape
            worst = max(worst, float(np.abs(w - ch.world).max()))
            for a, b in zip(pooled[i].palettes, ch.palettes, strict=True):
                worst = max(worst, float(np.abs(a - b).max()))
    return singles, pool, worst


def test_pool_equals_single_characters_for_every_joint():
    singles, pool, worst = _run_both()
    assert worst < 1e-9, worst
    # the run covered what it claims: fades, the rest pose and a clamped clip happened
    assert pool.playback.clip.tolist() == [2, 0, 1, 2, 2, 2, 1]
    assert not pool.playback.rest.any()
    assert not pool.playback.loop[4] and pool.playback.time[4] > pool.clips[2].duration  # clamped at its end


def test_pool_where_most_members_play_one_clip():
    """The clip most members play is sampled for all of them, the others written over it."""
    members = [("walk", 0.13 * k, 0.8 + 0.1 * k, True) for k in range(9)] + [("idle", 1.0, 1.0, True)]
    switches = {4: [(2, 0, 0.3, True)], 10: [(9, 1, 0.2, False)], 20: [(5, 2, 0.25, True)]}
    _, pool, worst = _run_both(members=members, switches=switches)
    assert worst < 1e-9, worst
    assert sorted(pool.playback.clip.tolist()) == [0] + [1] * 8 + [2]


def test_float32_pool_stays_within_float32_precision_of_the_reference():
    _, pool, worst = _run_both(precision="float32")
    assert pool.T.dtype == np.float32 and pool.clips[0].dtype == np.float32
    assert 1e-9 < worst < 2e-5, worst     # float32 rounding, no more (metres / matrix entries)


def test_pool_of_one_runs_the_reference_path():
    single, pooled = _make(("walk", 0.2, 1.0, True)), _make(("walk", 0.2, 1.0, True))
    pool = Pool(str(GUY), [(0, pooled)])
    for _ in range(20):
        _reference_step(single, 1 / 60)
        pool.animate(1 / 60)
        pool.finish()
    assert np.array_equal(pooled.world, single.world)


def test_pool_palette_rows_are_the_palettes():
    _, pool, _ = _run_both(frames=3)
    rows = pool.palette_rows(0)
    pal = pool.palettes[0]                                  # (J, B, 4, 4)
    assert rows.shape == (pool.count, pal.shape[0], 3, 4)
    assert np.allclose(rows, pal.transpose(1, 0, 2, 3)[:, :, :3, :], atol=1e-6)


def test_edits_through_a_member_view_land_in_the_pool():
    chars = [_make(("walk", 0.1 * i, 1.0, True)) for i in range(3)]
    pool = Pool(str(GUY), list(enumerate(chars)))
    T, R, S = chars[1].pose
    R[5] = [0.0, 0.0, 0.0, 1.0]
    T[0] += [0.0, 2.0, 0.0]
    assert np.array_equal(pool.R[5, 1], [0.0, 0.0, 0.0, 1.0])
    chars[2].pose = tuple(a + 1.0 for a in chars[0].pose)     # assigning copies into the column
    assert np.array_equal(pool.S[:, 2], pool.S[:, 0] + 1.0)
    pool.finish()
    assert chars[1].world[0, 1, 3] == pytest.approx(pool.T[0, 1, 1])


def test_switch_members_and_sync_walk_match_the_scalar_versions():
    from engine.animation.locomotion import STOP_SPEED, sync_walk
    from engine.animation.playback import Playback

    rng = np.random.default_rng(3)
    n = 40
    speeds = np.concatenate([[0.0, 0.0, 0.01, 0.5, 1.3], rng.uniform(0, 1.5, n - 5)])
    speeds[rng.integers(0, n, 8)] = 0.0
    clips = rng.integers(0, 2, n)
    arrays = PoolPlayback(n)
    arrays.clip[:] = clips
    arrays.time[:] = rng.uniform(0, 3, n)
    singles = []
    for i in range(n):
        singles.append(Playback(clip=int(clips[i]), time=float(arrays.time[i])))
    sync_walk_members(arrays, np.arange(n), speeds, 1, 0, 1.0, STOP_SPEED)

    class _Ch:
        def __init__(self, pb):
            self.playback = pb

    for i, pb in enumerate(singles):
        sync_walk(_Ch(pb), float(speeds[i]), 1, 0, 1.0)
        assert (pb.clip, pb.speed, pb.time) == (arrays.clip[i], arrays.speed[i], arrays.time[i]), i
        assert (pb.fade_from if pb.fade_from is not None else -1) == arrays.fade_from[i], i
    switch_members(arrays, np.array([0, 1]), 1, 0.25, True)
    assert arrays.clip[0] == arrays.clip[1] == 1


def test_bounds_follow_the_skinned_pose_and_pick_a_raised_arm():
    """Every CPU-skinned vertex of every member lies inside its bounds sphere; during the
    wave the sphere reaches the raised hand, which a ray through the hand then hits."""
    from engine.animation.bounds import member_sphere, member_spheres, model_matrices
    from engine.core.camera import ray_sphere
    from engine.math.quat import from_axis_angle

    chars = [_make(s) for s in (("wave", 1.2, 1.0, True), ("walk", 0.4, 1.0, True), ("idle", 0.0, 1.0, True))]
    pool = Pool(str(GUY), list(enumerate(chars)))
    models = model_matrices(np.array([[0.0, 0, 0], [3.0, 0, 1], [-2.0, 0, 4]]),
                            np.array([from_axis_angle([0, 1, 0], a) for a in (0.0, 1.0, -2.0)]), np.ones((3, 3)))
    centres, radii = member_spheres(pool, models)
    for i, ch in enumerate(chars):
        for prim in pool.asset.primitives:
            local = skin_once(ch.palettes[prim.skin], prim.positions, prim.joints, prim.weights)
            world = local @ models[i][:3, :3].T + models[i][:3, 3]
            assert np.linalg.norm(world - centres[i], axis=1).max() <= radii[i] + 1e-9
    hand = (models[0] @ chars[0].world[pool.skeleton.index("Bone09")])[:3, 3]
    rest_hand_height = 1.0
    assert hand[1] > rest_hand_height       # the wave raises it
    c, r = member_sphere(pool, 0, models[0])
    origin = hand + np.array([0.0, 0.0, 5.0])
    assert ray_sphere(origin, np.array([0.0, 0.0, -1.0]), c, r) is not None
    assert ray_sphere(origin + [0.0, 3.0, 0.0], np.array([0.0, 0.0, -1.0]), c, r) is None
