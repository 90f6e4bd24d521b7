"""plugins/crowd.py and games/crowd.yaml: members in one pool, wandering with seek and
arrive, kept apart, walk clocks synced to speed, idle when stopped, bit-identical reruns,
a small dump; and the spatial grid against all pairs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from engine.animation.character import Character
from engine.assets.character_models import compiled_clips
from engine.geom.grid import close_pairs
from engine.run import dump
from engine.run.app import App
from tests.helpers import assert_one_line_error, engine

SCENE = "games/crowd.yaml"
SCENE_MODEL = __import__("pathlib").Path(__file__).resolve().parents[1] / "assets/lowpoly_guy.glb"


def _crowd(*sets: str) -> App:
    return App.load(SCENE, list(sets))


def test_members_are_named_entities_in_one_pool_sharing_compiled_clips():
    app = _crowd("crowd.count=30")
    names = [n for n in app.world.names if n.startswith("guy")]
    assert sorted(names) == [f"guy{i:04d}" for i in range(30)]
    pools = app.resources.pools
    assert len(pools) == 1 and pools[0].count == 30
    chars = [app.world.get(app.world.by_name(n), Character) for n in names]
    shared = compiled_clips(pools[0].path, "float32")
    assert all(c.compiled[k] is shared[k] for c in chars for k in range(len(shared)))
    assert all(c.asset is pools[0].asset for c in chars)


def test_count_from_the_command_line_and_reruns_bit_identical():
    a, b = _crowd("crowd.count=60"), _crowd("crowd.count=60")
    assert len(a.resources.crowd.entities) == 60
    for _ in range(150):
        a.step()
        b.step()
        assert dump.line(a) == dump.line(b)
    c = _crowd("crowd.count=60", "crowd.seed=2")
    for _ in range(150):
        c.step()
    assert dump.line(c) != dump.line(a)


def _all_pairs_min(pos: np.ndarray) -> float:
    d = np.hypot(pos[:, None, 0] - pos[None, :, 0], pos[:, None, 2] - pos[None, :, 2])
    d[np.diag_indices(len(pos))] = np.inf
    return float(d.min())


def test_members_keep_half_a_metre_apart_and_reach_goals():
    app = _crowd("crowd.count=120", "crowd.area=[11,11]", "crowd.pause=[0.2,1.0]")
    st = app.resources.crowd
    worst, arrivals, moved = np.inf, 0, np.zeros(120, dtype=bool)
    start = st.pos.copy()
    for _ in range(900):
        was = st.moving.copy()
        app.step()
        arrivals += int((was & ~st.moving).sum())
        moved |= st.moving
        worst = min(worst, _all_pairs_min(st.pos))
    assert worst >= 0.5, worst
    assert moved.all() and arrivals > 60
    assert np.median(np.hypot(*(st.pos - start)[:, [0, 2]].T)) > 1.0
    half = np.asarray(st.spec.area) / 2 + 1.0     # goals in the area; pushes stay near it
    assert np.all(np.abs(st.pos[:, [0, 2]]) <= half)


def test_walk_clock_follows_speed_idle_when_stopped_and_phases_differ():
    app = _crowd("crowd.count=80")
    st = app.resources.crowd
    pool = st.pool
    pb = pool.playback
    assert len(np.unique(np.round(pb.time[st.slots], 9))) == 80     # different phases
    seen_walk = seen_idle = 0
    for _ in range(400):
        app.step()
        walking = (pb.clip[st.slots] == st.walk) & (st.speed >= 0.02)
        assert np.allclose(pb.speed[st.slots][walking], st.speed[walking] / st.unit_speed, rtol=0, atol=1e-12)
        settled = (st.speed == 0.0) & ~st.moving & (pb.fade_from[st.slots] < 0)
        assert np.all(pb.clip[st.slots][settled] == st.idle)
        seen_walk += int(walking.sum())
        seen_idle += int(settled.sum())
    assert seen_walk > 1000 and seen_idle > 1000
    assert st.spec.max_speed >= st.speed.max()
    assert st.unit_speed == pytest.approx(1.0)   # the guy's walk: 1 m per 1 s cycle


def test_dump_gives_position_rotation_clip_and_time_joints_only_when_asked():
    app = _crowd("crowd.count=5")
    app.step()
    state = json.loads(dump.line(app))
    guy = state["entities"]["guy0003"]
    assert set(guy) == {"position", "rotation", "clip", "clip_time", "speed"}
    assert guy["clip"] in ("idle", "walk")
    assert state["metrics"]["crowd_moving"] >= 0
    app2 = _crowd("crowd.count=5", "crowd.dump_joints=true")
    app2.step()
    joints = json.loads(dump.line(app2))["entities"]["guy0003"]["joints"]
    assert len(joints) == len(app2.resources.pools[0].skeleton.keys)


def test_grid_pairs_are_all_close_pairs():
    rng = np.random.default_rng(5)
    for n, side, r in ((500, 20.0, 1.2), (300, 3.0, 0.7), (2, 1.0, 5.0), (1, 1.0, 1.0)):
        x, z = rng.uniform(-side, side, n), rng.uniform(-side, side, n)
        i, j = close_pairs(x, z, r)
        got = set(zip(i.tolist(), j.tolist(), strict=True))
        d = np.hypot(x[:, None] - x[None], z[:, None] - z[None])
        want = {(a, b) for a, b in zip(*np.nonzero(d < r), strict=True) if a < b}
        assert got == want and len(got) == len(i)


@pytest.mark.parametrize(("setting", "needle"), [("crowd.count=0", "count must be 1 to 100000"),
                                                 ("crowd.count=5000", "do not fit"),
                                                 ("crowd.walk_clip=sprint", "sprint"),
                                                 ("crowd.run_clip=sprint", "run_clip: no clip 'sprint'")])
def test_bad_crowd_settings_are_one_line_errors(setting, needle):
    assert_one_line_error(engine("validate", SCENE, "--set", setting), "crowd", needle)


def _rendered_metrics(tmp_path, *sets: str) -> dict:
    out = tmp_path / "d.jsonl"
    args = ["run", SCENE, "--headless", "--frames", "2", "--size", "320x180", "--dump-state", str(out)]
    for s in sets:
        args += ["--set", s]
    proc = engine(*args, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return json.loads(out.read_text().splitlines()[-1])["metrics"]


def test_instanced_draw_calls_do_not_grow_with_the_crowd_and_culling_skips_the_unseen(tmp_path):
    """One draw call per primitive per pool (and one for its shadow) whatever the count;
    members outside the view are not drawn."""
    from engine.assets.character_models import load_cached

    prims = len(load_cached(str(SCENE_MODEL)).primitives)
    few = _rendered_metrics(tmp_path, "crowd.count=4", "crowd.area=[4,4]")
    many = _rendered_metrics(tmp_path, "crowd.count=40", "crowd.area=[8,8]")
    assert few["draw_calls"] == many["draw_calls"]
    assert few["instances_drawn"] == 4 and many["instances_drawn"] == 40
    away = _rendered_metrics(tmp_path, "crowd.count=40", "crowd.area=[8,8]",
                             "entities.camera.camera.target=[300,0,300]", "entities.camera.camera.distance=4")
    assert away["instances_drawn"] == 0
    assert away["draw_calls"] == many["draw_calls"] - 2 * prims   # the pool's draws left out


def test_the_crowd_runs_with_a_run_clip():
    """`run_clip: run` and a top speed of 3 m/s: members above 1.5 m/s blend the run in (its
    share linear in speed up to 1 at 2.1 m/s), their walk clocks at the blend's cadence,
    T_walk * speed / ((1 - u) L_walk + u L_run), so the blend's ground speed is theirs;
    the pool's run slot carries each walking member's share."""
    app = _crowd("crowd.count=60", "crowd.run_clip=run", "crowd.max_speed=3.0", "crowd.max_accel=2.0")
    st = app.resources.crowd
    pb, blend = st.pool.playback, st.run
    assert blend.stride == [1.0, pytest.approx(2.1)] and blend.band == (1.5, pytest.approx(2.1))
    ran = blended = 0
    for _ in range(400):
        app.step()
        v = st.speed
        u = np.clip((v - 1.5) / 0.6, 0.0, 1.0)
        assert np.allclose(blend.u[st.slots], u, atol=1e-6)
        walking = (pb.clip[st.slots] == st.walk) & (v >= 0.02)
        want = 1.0 * v / ((1 - u) * 1.0 + u * 2.1)
        assert np.allclose(pb.speed[st.slots][walking], want[walking], rtol=1e-6)
        steady = walking & (pb.fade_from[st.slots] < 0)
        assert np.allclose(blend.slots[-1].weights[st.slots][steady], u[steady], atol=1e-6)
        ran += int((u[walking] > 0.999).sum())
        blended += int(((u > 0.01) & (u < 0.99))[walking].sum())
    assert ran > 500 and blended > 100
    state = json.loads(dump.line(app))
    assert "run_share" in state["entities"]["guy0003"]
