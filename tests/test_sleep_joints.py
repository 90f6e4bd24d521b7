"""Jointed islands sleep whole (engine.physics.sleep, engine.physics.awake): a ragdoll
lying still, a chain on the floor, a pendulum hanging still fall asleep as one island,
hold exactly still and leave the joints' solves; a ball thrown at the sleeping ragdoll,
a kick through the World API or a new motor wakes the whole island, joints and all, and
the joints still hold to the solver's tolerance; an island with a motor never sleeps; a
fixed body joins no island; until something sleeps, sleep on steps the same bits as
sleep off; and runs are bit-identical run to run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engine.physics import World
from engine.physics.awake import view
from engine.physics.constraints import joint_gaps
from engine.physics.sleep import FRAMES

ROOT = Path(__file__).resolve().parents[1]
DT = 1 / 60
R, H = 0.05, 0.2   # the chain's capsules: radius, length between the end spheres


def _chain(w: World, n: int = 6, y: float = 0.1) -> list[int]:
    """n capsules end to end along x at height y (lying along x), joined by ball joints."""
    turn = (0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4))   # local y along world x
    step = H + 2 * R
    ids = [w.add_body("capsule", radius=R, height=H, mass=1.0, position=(k * step, y, 0.0), rotation=turn)
           for k in range(n)]
    for a, b in zip(ids, ids[1:], strict=False):
        w.add_joint("ball", a, b, anchor_a=(0.0, 0.5 * step, 0.0), anchor_b=(0.0, -0.5 * step, 0.0))
    return ids


def _asleep(w: World, ids: list[int]) -> np.ndarray:
    return np.array([not w.awake(k) for k in ids])


def _gap(w: World) -> float:
    return float(joint_gaps(w.joints, w.bodies.x, w.bodies.q).max())


def test_a_chain_on_the_floor_sleeps_whole_holds_still_and_wakes_whole_when_kicked():
    """Six capsules jointed end to end, dropped 5 cm onto the floor: they settle and fall
    asleep in one frame as one island (the joints join them: no contact does), with every
    joint and limit out of the step; asleep, not a bit of a pose changes. A kick on the
    last link through World.set_velocity wakes all six at once, and the chain swings with
    its joints held to 1e-10 m."""
    w = World(substeps=4)
    ids = _chain(w)
    slept = None
    for f in range(400):
        w.step(DT)
        asleep = _asleep(w, ids)
        assert asleep.all() or not asleep.any()   # never half of it
        if asleep.all():
            slept = f
            break
    assert slept is not None and slept >= FRAMES
    assert len(w.island(ids[0])) == 6 and len(set(w.sleep.group[[w.index(k) for k in ids]].tolist())) == 1
    assert len(view(w).joints.kind) == 0 and not view(w).jointed.any()
    gap_asleep = _gap(w)
    x, q = w.bodies.x.copy(), w.bodies.q.copy()
    for _ in range(30):
        w.step(DT)
        assert np.array_equal(w.bodies.x, x) and np.array_equal(w.bodies.q, q)
    assert _gap(w) == gap_asleep < 1e-10
    w.set_velocity(ids[-1], velocity=(0.0, 2.0, 1.0))
    assert not _asleep(w, ids).any()
    assert len(view(w).joints.kind) == len(w.joints.kind)
    worst, moved = 0.0, 0.0
    for _ in range(30):
        w.step(DT)
        worst = max(worst, _gap(w))
        moved = max(moved, float(np.abs(w.bodies.x - x).max()))
    assert moved > 0.05 and worst < 1e-10


def test_a_pendulum_hanging_still_sleeps_and_a_motor_keeps_its_twin_awake():
    """Two 0.1 m balls hang still on rods from the world; one's hinge to the world has a
    velocity motor (target 0 rad/s) on it. The plain one sleeps after FRAMES still frames
    (Box2D's rule: hanging from the world is no reason to stay awake), the motored one
    never does (an island with a motor never sleeps). Adding a motor to the sleeping one
    wakes it."""
    w = World(substeps=2)
    plain = w.add_body("sphere", radius=0.1, position=(0.0, 1.0, 0.0))
    motored = w.add_body("sphere", radius=0.1, position=(1.0, 1.0, 0.0))
    w.add_joint("distance", plain, None, anchor_b=(0.0, 2.0, 0.0))
    w.add_joint("hinge", motored, None, anchor_a=(0.0, 1.0, 0.0), anchor_b=(1.0, 2.0, 0.0), axis_a=(0, 0, 1),
                axis_b=(0, 0, 1), motor={"velocity": 0.0, "max_torque": 5.0})
    for _ in range(FRAMES + 5):
        w.step(DT)
    assert not w.awake(plain) and w.awake(motored)
    x = w.position(plain)
    for _ in range(100):
        w.step(DT)
    assert np.array_equal(w.position(plain), x) and w.awake(motored)
    w.add_motor(plain, None, velocity=[0.0, 0.0, 0.0], max_torque=1.0)
    assert w.awake(plain)


def test_a_fixed_beam_joins_no_island():
    """Two balls hung still from one fixed beam sleep as two islands: a kick to one
    (World.set_velocity) wakes it and leaves the other asleep, its rod's rows out of the
    step (one joint of the two solved)."""
    w = World(substeps=2, floor=False)
    beam = w.add_body("box", size=(2.0, 0.1, 0.1), fixed=True, position=(0.0, 2.0, 0.0))
    balls = [w.add_body("sphere", radius=0.1, position=(x, 1.0, 0.0)) for x in (-0.5, 0.5)]
    for k, x in zip(balls, (-0.5, 0.5), strict=True):
        w.add_joint("distance", k, beam, anchor_b=(x, 0.0, 0.0))
    for _ in range(FRAMES + 5):
        w.step(DT)
    assert _asleep(w, balls).all() and w.sleep.group[w.index(balls[0])] != w.sleep.group[w.index(balls[1])]
    w.set_velocity(balls[0], velocity=(1.0, 0.0, 0.0))
    w.step(DT)
    assert w.awake(balls[0]) and not w.awake(balls[1])
    assert len(view(w).joints.kind) == 1 and int(view(w).joints.a[0]) == w.index(balls[0])
    assert abs(float(np.linalg.norm(w.position(balls[0]) - (-0.5, 2.0, 0.0))) - 1.0) < 1e-9


def test_until_something_sleeps_sleep_on_steps_the_same_bits_as_sleep_off():
    """The chain dropped with sleep on and off: frame for frame the same bits up to the
    frame before it falls asleep (an awake world's joints are the World's own, not a
    copy); with sleep off it never sleeps."""
    on, off = World(substeps=4), World(substeps=4, sleep=False)
    a, b = _chain(on), _chain(off)
    for _ in range(FRAMES):
        on.step(DT)
        off.step(DT)
        assert np.array_equal(on.bodies.x, off.bodies.x) and np.array_equal(on.bodies.w, off.bodies.w)
    for _ in range(200):
        off.step(DT)
    assert off.sleep is None and all(off.awake(k) for k in b) and a


@pytest.fixture(scope="module")
def ragdoll():
    """games/ragdoll.yaml stepped until his 17 capsules are all asleep: the app, the frame
    he fell asleep in, the frames' hashes on the way."""
    return _ragdoll_to_sleep()


def _ragdoll_to_sleep():
    from engine.run.app import App

    app = App.load(str(ROOT / "games/ragdoll.yaml"))
    ps, st = app.resources.physics, app.resources.ragdolls[0]
    states = []
    for _ in range(400):
        app.step()
        states.append(hash(ps.bodies.x.tobytes() + ps.bodies.q.tobytes()))
        asleep = ps.sleep.asleep[st.index]
        assert asleep.all() or not asleep.any()
        if asleep.all():
            return app, app.frame, states
    raise AssertionError("the ragdoll did not fall asleep in 400 frames")


def test_the_ragdoll_lying_still_sleeps_whole_and_does_not_move(ragdoll):
    """Hit at about 0.5 s (frame 32), he settles and falls asleep whole after frame 150
    and by frame 250 (his contacts' passes finished by Newton's method, engine.physics.
    island_newton: still by about frame 150, asleep at 188; with 120 passes alone their
    unconverged friction kept him creeping at 0.1 rad/s to about 4 s); asleep, his 16 joints and their
    limits are out of the step, and not a bit of his pose changes over 30 frames."""
    app, slept, _ = ragdoll
    ps, st = app.resources.physics, app.resources.ragdolls[0]
    assert 150 < slept <= 250   # 278 with the passes alone: the bound catches losing Newton's finish
    live = view(ps)
    assert len(live.joints.kind) == 0 and not live.jointed[st.index].any()
    assert (live.limits is None or not len(live.limits)) and (live.cones is None or not len(live.cones))
    x, q = ps.bodies.x[st.index].copy(), ps.bodies.q[st.index].copy()
    for _ in range(30):
        app.step()
        assert np.array_equal(ps.bodies.x[st.index], x) and np.array_equal(ps.bodies.q[st.index], q)
    assert ps.sleep.asleep[st.index].all() and st.state == "limp"


def test_the_ragdoll_falls_asleep_the_same_way_run_to_run(ragdoll):
    """The rule reads only the state: a second run falls asleep in the same frame through
    the same bits."""
    _, slept, states = ragdoll
    _, again, states_again = _ragdoll_to_sleep()
    assert again == slept and states_again == states


def test_a_ball_thrown_at_the_sleeping_ragdoll_wakes_all_of_him(ragdoll):
    """The scene's ball, put 0.6 m beside his chest and thrown at it at 6 m/s
    (World.set_pose, set_velocity): the broadphase wake reaches him and all 17 capsules
    wake in one frame, joints and all; he is knocked (a body moves over 1 cm) and his
    joints hold to the scene's tolerance (1e-8 m) while he moves."""
    app, _, _ = ragdoll
    ps, st = app.resources.physics, app.resources.ragdolls[0]
    ball = next(e for e in ps.keys if ps.bodies.names[ps.keys.index(e)] == "ball")
    chest = ps.bodies.x[st.index].mean(axis=0)
    ps.set_pose(ball, position=chest + (0.6, 0.1, 0.0))
    ps.set_velocity(ball, velocity=(-6.0, 0.0, 0.0), angular_velocity=(0.0, 0.0, 0.0))
    x = ps.bodies.x[st.index].copy()
    woke, moved, worst = None, 0.0, 0.0
    for _ in range(40):
        app.step()
        asleep = ps.sleep.asleep[st.index]
        assert asleep.all() or not asleep.any()
        if woke is None and not asleep.any():
            woke = app.frame
        moved = max(moved, float(np.abs(ps.bodies.x[st.index] - x).max()))
        worst = max(worst, _gap(ps))
    assert woke is not None and moved > 0.01 and worst < 1e-8


def test_a_push_wakes_the_sleeping_ragdoll_whole():
    """A scripted push (the ragdoll's pending hits: a click or `hits:`) on his chest while
    he sleeps: asleep he is held fixed, so the push must wake him first; the next frame
    all 17 capsules are awake and the chest moves at about the push's speed."""
    app, _, _ = _ragdoll_to_sleep()
    ps, st = app.resources.physics, app.resources.ragdolls[0]
    chest = st.fit.bones.index("Bone03") if "Bone03" in st.fit.bones else 0
    k = int(st.index[chest])
    st.pending.append((chest, np.array([0.0, 0.0, 40.0])))
    app.step()
    assert not ps.sleep.asleep[st.index].any()
    assert float(ps.bodies.v[k, 2]) > 0.1


def test_a_sleeping_ragdoll_made_kinematic_and_limp_again_never_sleeps_fixed():
    """The mode changes on a sleeping ragdoll (the get-up's go_fixed, then limp again):
    going kinematic wakes his island, his capsules take inverse mass 0 and are never
    counted to sleep while the animation places them (100 frames); going limp gives
    them their masses back, his joints rejoin the step and he falls with them held (to
    1e-7 m: the scene's 1e-8 m and the contacts' push-out, as going limp from the walk)."""
    from plugins.ragdoll_modes import go_fixed

    app, _, _ = _ragdoll_to_sleep()
    ps, st = app.resources.physics, app.resources.ragdolls[0]
    go_fixed(app, ps, st, "kinematic")
    assert not ps.sleep.asleep[st.index].any() and not ps.bodies.inv_mass[st.index].any()
    assert not ps.sleep.inv_mass[st.index].any() and not ps.sleep.can_sleep[st.index].any()
    for _ in range(100):
        app.step()
        assert not ps.sleep.asleep[st.index].any()
    st.pending.append(None)   # the key: limp
    app.step()
    assert st.state == "limp" and (ps.bodies.inv_mass[st.index] > 0).all()
    assert len(view(ps).joints.kind) == len(ps.joints.kind) > 0
    worst = 0.0
    for _ in range(30):
        app.step()
        worst = max(worst, _gap(ps))
    assert worst < 1e-7 and not ps.sleep.asleep[st.index].any()   # as limp from a walk (1e-8 m, and the push-out)
