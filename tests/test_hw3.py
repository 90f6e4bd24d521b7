"""hw3: the solvers on 1,000 reachable targets, the seed's limit model, CCD's edge cases,
the recorded drag replay (walk, stop, reach, frozen camera, limits every frame, no
jitter), and bad input."""

from __future__ import annotations

import json
import logging
import math

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine

from engine.animation.ik.ccd import ccd_pass, solve_many
from engine.animation.ik.chain import Chain, distance
from engine.animation.ik.solvers import SOLVERS
from engine.animation.ik.testing import guy_chain, random_reachable
from engine.assets import load_model
from engine.math import small as sm
from plugins.hw3 import SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY

DAMPING = {"ccd": 0.5, "fabrik": 1.0, "dls": 0.05}


@pytest.fixture(scope="module")
def guy():
    return load_model(ROOT / "assets" / "lowpoly_guy.glb")


def share_within(guy, solver: str, n: int, seed: int = 7) -> tuple[float, float]:
    """Share of n reachable targets reached within 1 mm in 30 frames of 8 passes."""
    rng = np.random.default_rng(seed)
    ok, passes = 0, []
    for _ in range(n):
        chain = guy_chain(guy, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
        target = random_reachable(chain, rng)
        used = 0
        for _frame in range(30):
            used += SOLVERS[solver](chain, target, 8, DAMPING[solver], 1e-4)
            if distance(chain.effector, target) < 1e-3:
                ok += 1
                passes.append(used)
                break
        assert chain.limit_error() < 1e-12
    return ok / n, float(np.median(passes)) if passes else math.inf


def test_ccd_reaches_95_percent(guy):
    share, _ = share_within(guy, "ccd", 1000)
    assert share >= 0.95


def test_best_solver_reaches_99_percent(guy):
    share, _ = share_within(guy, "dls", 1000)
    assert share >= 0.99


def test_fabrik_mostly_reaches(guy):
    share, _ = share_within(guy, "fabrik", 200)
    assert share >= 0.9


def seed_pass(chain: Chain, target, damping: float) -> None:
    """The seed's SolveIK pseudo-code, line by line, as an independent reference: destPos
    and endEffector in the joint's parent space (4x4 matrices inverted), normalised vcurr
    and vdest, acos of their dot, tempRot = [cos, sin axis] * currentRot, Slerp back from
    the pose rotation by maxAngle / c (c measured on |q . q_pose|, chain.py's model)."""
    from engine.math import quat

    def local(i):
        m = np.eye(4)
        m[:3, :3] = quat.to_matrix(np.array(chain.rotations[i]))
        m[:3, 3] = chain.offsets[i]
        return m

    base = np.eye(4)
    base[:3, :3] = quat.to_matrix(np.array(chain.base_rot))
    base[:3, 3] = chain.base_pos
    for index in chain.priority:
        parent = base.copy()
        for j in range(index):
            parent = parent @ local(j)
        world_end = base.copy()
        for j in range(len(chain)):
            world_end = world_end @ local(j)
        inv = np.linalg.inv(parent)
        dest = (inv @ np.append(target, 1.0))[:3]
        end = (inv @ world_end[:, 3])[:3]
        joint = np.array(chain.offsets[index])
        if np.linalg.norm(end - joint) < 1e-6:
            break
        vcurr = (end - joint) / np.linalg.norm(end - joint)
        vdest = (dest - joint) / np.linalg.norm(dest - joint)
        axis = np.cross(vcurr, vdest)
        if np.linalg.norm(axis) < 1e-9:
            continue
        angle = damping * math.acos(min(1.0, max(-1.0, float(vcurr @ vdest))))
        turn = np.append(math.sin(0.5 * angle) * axis / np.linalg.norm(axis), math.cos(0.5 * angle))
        temp = quat.mul(turn, np.array(chain.rotations[index]))
        pose = np.array(chain.rest[index])
        c = math.acos(min(1.0, abs(float(temp @ pose))))
        if c > chain.max_angle[index]:
            temp = quat.slerp(pose, temp, chain.max_angle[index] / c)
        chain.rotations[index] = tuple(temp.tolist())
    chain.forward()


def test_ccd_pass_is_the_seed_pseudo_code(guy):
    """The fast pass (model-space angle by atan2, written-out slerp) turns every joint as
    the seed's pseudo-code does, to 1e-9, over five passes at 30 targets in and out of reach."""
    rng = np.random.default_rng(11)
    probe = guy_chain(guy, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
    targets = [random_reachable(probe, rng) for _ in range(20)] + [tuple(rng.uniform(-1.5, 1.5, 3)) for _ in range(10)]
    clamped = 0
    for t in targets:
        fast, seed = (guy_chain(guy, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY) for _ in range(2))
        fast.forward()
        seed.forward()
        for _ in range(5):
            ccd_pass(fast, t, 0.5)
            seed_pass(seed, t, 0.5)
            assert np.abs(np.array(fast.rotations) - np.array(seed.rotations)).max() < 1e-9
            assert np.abs(np.array(fast.effector) - np.array(seed.effector)).max() < 1e-9
            clamped += sum(c > m - 1e-12 for c, m in zip(
                [math.acos(min(1.0, abs(sm.qdot(q, r)))) for q, r in zip(fast.rotations, fast.rest, strict=True)],
                fast.max_angle, strict=True))
    assert clamped > 50   # the slerp-back was exercised, not only free turns


def test_rotations_stay_unit_over_many_passes(guy):
    """The hot loop never renormalises (every turn * rotation and slerp-back is unit by
    construction) nor re-poses the effector: 10,000 passes at targets that change every 50
    keep |q| within 1e-12 of 1, and the carried effector within 1e-10 m of its pose (3.6e-12
    seen; solve() re-poses every frame, so this drift never builds up in a scene)."""
    rng = np.random.default_rng(5)
    chain = guy_chain(guy, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
    chain.forward()
    for k in range(10_000):
        if k % 50 == 0:
            target = tuple(rng.uniform(-1.2, 1.2, 3) + (0.0, 1.0, 0.0))
        ccd_pass(chain, target, 0.5)
    assert max(abs(math.sqrt(sm.qdot(q, q)) - 1.0) for q in chain.rotations) < 1e-12
    assert chain.limit_error() < 1e-12
    carried = chain.effector   # carried along by the passes, never re-posed: rounding only
    chain.forward()
    assert distance(carried, chain.effector) < 1e-10


def test_solve_leaves_the_effector_where_its_pose_puts_it(guy):
    """ccd.solve re-poses the chain at its start, so the effector it leaves (carried through
    the passes) is its forward-kinematics position to 1e-13 m."""
    from engine.animation.ik.ccd import solve

    rng = np.random.default_rng(8)
    chain = guy_chain(guy, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
    for _ in range(50):
        solve(chain, tuple(rng.uniform(-1.2, 1.2, 3) + (0.0, 1.0, 0.0)), 8, 0.5, 0.0)
        carried = chain.effector
        chain.forward()
        assert distance(carried, chain.effector) < 1e-13


@pytest.mark.parametrize("damping", [0.5, 0.3, 1.0])
def test_batched_ccd_matches_the_single_chain_pass(guy, damping):
    """ccd.solve_many over 50 chains at once gives, chain by chain, the rotations and
    effector of the pass run on each chain alone (five passes), at several dampings."""
    tol = 1e-12

    rng = np.random.default_rng(3)
    chain = guy_chain(guy, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
    chain.forward()
    targets = np.array([random_reachable(chain, rng) for _ in range(40)]
                       + [tuple(rng.uniform(-1.5, 1.5, 3)) for _ in range(10)])  # some out of reach
    rot = np.tile(np.array(chain.rest), (len(targets), 1, 1))
    eff = solve_many(np.array(chain.offsets), np.array(chain.rest), np.array(chain.max_angle), chain.priority,
                     rot, np.tile(chain.base_pos, (len(targets), 1)), np.tile(chain.base_rot, (len(targets), 1)),
                     targets, damping, 5)
    for k, t in enumerate(targets):
        one = guy_chain(guy, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
        one.forward()
        for _ in range(5):
            ccd_pass(one, tuple(t), damping)
        assert np.abs(np.array(one.rotations) - rot[k]).max() < tol
        assert np.abs(np.array(one.effector) - eff[k]).max() < tol


@pytest.mark.parametrize("damping", [0.5, 1.0])
def test_batched_ccd_matches_the_single_chain_pass_at_edge_cases(damping):
    """Opposite, parallel and already-reached targets on a two-link chain: the batch turns
    as one chain alone does (a damped half turn about a perpendicular where opposite)."""

    targets = [(0.0, 0.5, 0.0), (0.0, 5.0, 0.0), (0.0, 2.0, 0.0), (1.0, 1.0, 0.0), (0.3, -0.5, 0.2)]
    c = two_link()
    rot = np.tile(np.array(c.rest), (len(targets), 1, 1))
    eff = solve_many(np.array(c.offsets, dtype=float), np.array(c.rest), np.array(c.max_angle), c.priority,
                     rot, np.tile(c.base_pos, (len(targets), 1)), np.tile(c.base_rot, (len(targets), 1)),
                     np.array(targets), damping, 3)
    for k, t in enumerate(targets):
        one = two_link()
        one.forward()
        for _ in range(3):
            ccd_pass(one, t, damping)
        assert np.abs(np.array(one.rotations) - rot[k]).max() < 1e-9
        assert np.abs(np.array(one.effector) - eff[k]).max() < 1e-9


def test_batched_ccd_refuses_bad_damping_and_priority(guy):
    chain = guy_chain(guy, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
    args = (np.array(chain.offsets), np.array(chain.rest), np.array(chain.max_angle), chain.priority,
            np.array([chain.rest]), np.array([chain.base_pos]), np.array([chain.base_rot]), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="damping"):
        solve_many(*args, 1.5, 1)
    with pytest.raises(ValueError, match="priority"):
        solve_many(*args[:3], [0, 9], *args[4:], 0.5, 1)


def test_limit_measure_is_the_seed_half_angle():
    c = Chain(["a", "b"], [(0, 0, 0), (0, 1, 0)], [sm.IDENTITY] * 2, [sm.IDENTITY] * 2, [0.3, 0.1])
    q = sm.axis_angle((0.0, 0.0, 1.0), 1.0)   # a 1 rad turn: half-angle 0.5 > 0.3
    clamped = c.clamp(0, q)
    assert math.acos(abs(sm.qdot(clamped, sm.IDENTITY))) == pytest.approx(0.3)
    assert 2 * math.acos(clamped[3]) == pytest.approx(0.6)   # the turn itself: twice the limit
    assert c.clamp(0, sm.axis_angle((0.0, 0.0, 1.0), 0.5)) == pytest.approx(sm.axis_angle((0.0, 0.0, 1.0), 0.5))
    assert c.clamp(0, tuple(-x for x in q))[3] > 0  # -q is the same rotation


def two_link():
    return Chain(["a", "b", "c"], [(0, 0, 0), (0, 1, 0), (0, 1, 0)], [sm.IDENTITY] * 3, [sm.IDENTITY] * 3,
                 [math.pi / 2] * 3, priority=[1, 0, 2])


def test_ccd_edge_cases():
    c = two_link()
    c.forward()
    before = list(c.rotations)
    ccd_pass(c, (0.0, 2.0, 0.0), 1.0)  # already there: nothing turns
    assert c.rotations == before
    ccd_pass(c, (0.0, 5.0, 0.0), 1.0)  # parallel, beyond reach: nothing to turn
    assert c.rotations == before
    c2 = two_link()
    c2.forward()
    ccd_pass(c2, (0.0, 0.5, 0.0), 0.5)  # exactly opposite for joint 1: turns about a perpendicular
    assert all(math.isfinite(x) for q in c2.rotations for x in q)
    assert 2 * math.acos(c2.rotations[1][3]) == pytest.approx(0.5 * math.pi, abs=1e-12)  # damping x pi
    assert abs(c2.rotations[1][1]) < 1e-12   # and the axis is perpendicular to vcurr (y)
    c3 = two_link()
    c3.forward()
    ccd_pass(c3, (1.0, 1.0, 0.0), 0.5)  # damping halves the turn of the first joint visited
    angle = 2 * math.acos(c3.rotations[1][3])
    assert angle == pytest.approx(0.5 * math.pi / 2, abs=1e-9)


@pytest.fixture(scope="module")
def replay_dump(tmp_path_factory):
    out = tmp_path_factory.mktemp("hw3") / "d.jsonl"
    proc = engine("run", "games/hw3.yaml", "--no-render", "--replay", "tests/replays/hw3_drag.yaml",
                  "--dump-state", str(out))
    assert proc.returncode == 0, proc.stderr
    return [json.loads(line) for line in out.read_text().splitlines()]


def test_replay_walks_stops_and_reaches(replay_dump):
    last = replay_dump[-1]
    assert last["metrics"]["ik_error"] < 1e-3
    start = np.array(replay_dump[0]["entities"]["guy"]["position"])
    end = np.array(last["entities"]["guy"]["position"])
    assert np.linalg.norm(end - start) > 1.0  # he walked to the target
    assert max(s["metrics"]["speed"] for s in replay_dump) > 1.0
    assert last["metrics"]["speed"] == 0.0
    target = np.array(last["entities"]["target"]["position"])
    assert np.linalg.norm(target - [-0.45, 1.15, 0.35]) > 1.5  # it was dragged out of reach
    # frames 129-169 drag with SHIFT: along the floor, at one height
    shift = np.array([s["entities"]["target"]["position"] for s in replay_dump[129:170]])
    assert np.ptp(shift[:, 1]) < 1e-9 and np.ptp(shift[:, 2]) > 0.3


def test_pick_mode_froze_the_camera(replay_dump):
    cams = [s["entities"]["camera"]["camera"] for s in replay_dump]
    frozen = [s for s, c in zip(replay_dump, cams, strict=True) if c["frozen"]]
    assert len(frozen) > 500 and all(s["metrics"]["pick_mode"] for s in frozen)
    assert {c["yaw"] for c in cams} == {0.5} and {c["distance"] for c in cams} == {4.2}


def test_limits_hold_on_every_frame(replay_dump):
    assert max(s["metrics"]["limit_error"] for s in replay_dump) < 1e-12


def test_no_jitter_when_the_target_rests(replay_dump):
    hand = np.array([s["entities"]["guy"]["joints"]["Bone09"][12:15] for s in replay_dump])
    rest = hand[-150:]  # long after he reached the released target
    assert np.linalg.norm(np.diff(rest, axis=0), axis=1).max() < 1e-4


def scene(tmp_path, reach: str) -> str:
    text = (ROOT / "games" / "hw3.yaml").read_text()
    start = text.index("    reach:")
    end = text.index("  - name: target")
    (tmp_path / "s.yaml").write_text(text[:start] + reach + text[end:])
    return str(tmp_path / "s.yaml")


@pytest.mark.parametrize("reach, needles", [
    ("    reach: {chain: [Bone01, Bone03, Bone06]}\n", ["reach.chain: Bone03's parent is not Bone01"]),
    ("    reach: {priority: [Bone08, Bone12]}\n", ["reach.priority: 'Bone12' is not in the chain"]),
    ("    reach: {limits: {Bone08: -0.2}}\n", ["limits: Bone08 must be a finite angle"]),
    ("    reach: {limits: {Bone08: .nan}}\n", ["reach.limits.Bone08: expected a finite number"]),
    ("    reach: {damping: -1}\n", ["damping must lie in (0, 1]"]),
    ("    reach: {damping: .nan}\n", ["expected a finite number"]),
    ("    reach: {chain: [Bone01, Bone99]}\n", ["no joint 'Bone99'"]),
    ("    reach: {target: nobody}\n", ["no entity 'nobody'"]),
])
def test_bad_reach(tmp_path, reach, needles):
    proc = engine("validate", scene(tmp_path, reach))
    assert_one_line_error(proc, "s.yaml:", *needles)


def test_nan_target_holds_the_pose(caplog):
    from engine.components import Transform
    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "hw3.yaml"))
    for _ in range(40):
        app.step()
    guy = app.world.by_name("guy")
    from engine.animation.character import Character

    ch = app.world.get(guy, Character)
    app.world.get(app.world.by_name("target"), Transform).position = np.array([np.nan, 1.0, 0.0])
    app.check_steps = False  # hw3's own guard, under the engine's state check (tested below)
    with caplog.at_level(logging.WARNING, logger="engine"):
        app.step()
        held = ch.palettes[0].copy()
        for _ in range(5):
            app.step()
    assert caplog.text.count("is at NaN") == 1
    assert np.all(np.isfinite(ch.palettes[0]))
    assert np.abs(ch.palettes[0][8] - held[8]).max() < 0.02  # the reaching arm holds (idle breathes)


def test_nan_target_stops_the_run_at_its_step():
    """With the engine's state check on (as in every run), the NaN target stops the run
    at the step it is seen, naming the target's field."""
    from engine.components import Transform
    from engine.errors import StateError
    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "hw3.yaml"))
    for _ in range(3):
        app.step()
    app.world.get(app.world.by_name("target"), Transform).position[0] = np.nan
    with pytest.raises(StateError, match="frame 4: entity 'target': transform.position holds a non-finite"):
        app.step()


def test_the_guy_runs_to_a_far_target():
    """With a top speed of 3 m/s and the target 14 m away the guy walks, runs (the run's
    share 0 up to 1.5 m/s, rising linearly to 1 at 2.1 m/s) and slows back to a walk to
    stop and reach; at a run his planted feet stay put (under 5% of his speed)."""
    from engine.animation.character import Character
    from engine.components import Transform
    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "hw3.yaml"), ["entities.guy.steering.max_speed=3.0",
                                                     "entities.target.transform.position=[0,1.2,14]"])
    guy = app.world.by_name("guy")
    ch, tr = app.world.get(guy, Character), app.world.get(guy, Transform)
    feet = [ch.asset.skeleton.index(b) for b in ("Bone16", "Bone20")]
    rows = []
    for _ in range(int(10 / app.dt)):
        app.step()
        m = app.plugins.call("dump_metrics", app=app)[0]
        world = tr.matrix() @ ch.world
        rows.append((m["speed"], m["run_share"], tr.position.copy(), world[feet, :3, 3]))
    speed = np.array([r[0] for r in rows])
    share = np.array([r[1] for r in rows])
    assert speed.max() == pytest.approx(3.0) and speed[-1] < 0.05
    assert np.all(share[speed <= 1.5] == 0.0) and np.allclose(share[speed >= 2.1], 1.0)
    mid = (speed > 1.5) & (speed < 2.1)
    assert mid.sum() > 5 and np.allclose(share[mid], (speed[mid] - 1.5) / 0.6, atol=1e-6)
    pos = np.array([r[2] for r in rows])
    feet_w = np.array([r[3] for r in rows])          # (frames, 2, 3)
    body = np.linalg.norm(np.diff(pos[:, [0, 2]], axis=0), axis=1)
    running = (speed[1:] == 3.0) & (speed[:-1] == 3.0)
    assert running.sum() > 60
    for f in range(2):
        y = feet_w[:, f, 1]
        down = (y[1:] < y.min() + 0.02) & (y[:-1] < y.min() + 0.02) & running
        moved = np.linalg.norm(np.diff(feet_w[:, f, [0, 2]], axis=0), axis=1)
        assert down.sum() > 10
        assert moved[down].sum() < 0.05 * body[down].sum()
