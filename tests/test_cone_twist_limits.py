"""Cone (swing) and twist limits on ball joints (engine.physics.cone_twist): the angles
against analytic rotations, their rates against finite differences, and bodies pushed
past the limits stop at them."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_one_line_error, engine

from engine.math import quat
from engine.physics.cone_twist import angles, at_start, rows, violation


def _one(swing=np.inf, lo=-np.inf, hi=np.inf):
    """A body on the world, twist axis its local +Y, start pose the identity."""
    return at_start([0], [-1], [[0.0, 1.0, 0.0]], quat.IDENTITY[None], [swing], [lo], [hi])


@pytest.mark.parametrize("swing_deg, twist_deg, tilt_axis", [(0, 40, [1, 0, 0]), (30, 0, [1, 0, 0]),
                                                             (50, -70, [0.6, 0, 0.8]), (120, 20, [0, 0, 1])])
def test_angles_of_a_swing_after_a_twist(swing_deg, twist_deg, tilt_axis):
    """q = swing(about a perpendicular) * twist(about the axis): the split gives both back."""
    lim = _one()
    twist = quat.from_axis_angle([0.0, 1.0, 0.0], np.radians(twist_deg))
    swing = quat.from_axis_angle(np.asarray(tilt_axis, dtype=float), np.radians(swing_deg))
    s, t = angles(lim, quat.mul(swing, twist)[None])
    assert abs(s[0] - np.radians(swing_deg)) < 1e-12 and abs(t[0] - np.radians(twist_deg)) < 1e-12


def test_rows_are_the_angles_rates():
    """(w_a - w_b) . axis is each angle's rate: finite differences of the angles along a
    random turn, at a random pose."""
    rng = np.random.default_rng(3)
    lim = _one(swing=0.1, lo=-0.1, hi=0.1)   # every row near: the pose is past them all
    for _ in range(20):
        q = quat.normalize(rng.normal(size=4))[None]
        w = rng.normal(size=3)
        a, _, axis, _ = rows(lim, q)
        s0, t0 = angles(lim, q)
        eps = 1e-7
        q2 = quat.mul(quat.from_axis_angle(w / np.linalg.norm(w), eps * np.linalg.norm(w)), q[0])[None]
        s1, t1 = angles(lim, q2)
        rates = {"swing": (s0[0] - s1[0]) / eps, "twist": (t1[0] - t0[0]) / eps}
        if s0[0] < 0.1 or abs(t0[0]) < 0.1 or s0[0] > 3.0:
            continue
        got = axis @ w
        assert abs(got[0] - rates["swing"]) < 1e-5, (got, rates)   # -n: the swing's gap rate
        sign = 1.0 if t0[0] < 0 else -1.0   # the lower limit's row is +t, the upper's -t
        assert len(got) == 2 and abs(got[1] - sign * rates["twist"]) < 1e-5, (got, rates)


def _scene(tmp_path, limit: str, w: str) -> str:
    """A 0.6 m capsule hanging from the world on a ball joint at its top, no gravity or
    floor, spun by its start angular velocity."""
    (tmp_path / "s.yaml").write_text(
        "physics: {integrator: rattle, substeps: 4, floor: false, gravity: [0, 0, 0]}\n"
        "joints:\n  - {type: ball, a: rod, anchor_a: [0, 0.3, 0], b: world, anchor_b: [0, 1.5, 0],"
        f" axis_a: [0, 1, 0], {limit}}}\n"
        "entities:\n  - name: rod\n    transform: {position: [0.0, 1.2, 0.0]}\n"
        "    shape: {kind: capsule, radius: 0.05, height: 0.5}\n"
        f"    rigid_body: {{mass: 1.0, angular_velocity: {w}}}\n")
    return str(tmp_path / "s.yaml")


def _run(path: str, seconds: float):
    from engine.run.app import App

    app = App.load(path)
    ps = app.resources.physics
    out = []
    for _ in range(round(seconds * 60)):
        app.step()
        out.append((*(float(v[0]) for v in angles(ps.cone_limits, ps.bodies.q)),
                    float(violation(ps.cone_limits, ps.bodies.q).max()), float(ps.bodies.w[0] @ ps.bodies.w[0])))
    return np.array(out), app


def test_a_swing_stops_at_the_cone(tmp_path):
    """Spun sideways at 3 rad/s past a 30-degree cone: it reaches 30 degrees and stops
    there (within 0.02 rad at every frame), and the joint holds."""
    out, app = _run(_scene(tmp_path, "swing: 30", "[3.0, 0.0, 1.0]"), 2.0)
    swing = out[:, 0]
    assert swing.max() < np.radians(30) + 0.02 and swing.max() > np.radians(30) - 0.02, np.degrees(swing.max())
    assert out[:, 2].max() < 0.02
    print(f"\n  cone 30 deg: largest swing {np.degrees(swing.max()):.3f} deg, at rest {np.degrees(swing[-1]):.3f}")
    assert app.resources.physics.bodies.x[0] @ [0, 1, 0] < 1.5


def test_a_twist_stops_at_its_limits(tmp_path):
    """Spun about its own axis at 4 rad/s with twist limits [-20, 30] degrees: it stops at
    30 (within 0.02 rad), the swing stays zero; spun the other way, at -20."""
    for w, edge in (("[0.0, 4.0, 0.0]", 30), ("[0.0, -4.0, 0.0]", -20)):
        out, _ = _run(_scene(tmp_path, "twist: [-20, 30]", w), 1.5)
        twist = out[:, 1]
        far = twist.max() if edge > 0 else twist.min()
        assert abs(far - np.radians(edge)) < 0.02, np.degrees(far)
        assert abs(twist[-30:] - np.radians(edge)).max() < 0.02
        assert out[:, 0].max() < 1e-6 and out[:, 2].max() < 0.02


def test_bad_cone_limits_are_one_line_errors(tmp_path):
    path = _scene(tmp_path, "swing: 190", "[0, 0, 0]")
    assert_one_line_error(engine("validate", path), "s.yaml:3:", "swing must lie in (0, 180)")
    path = _scene(tmp_path, "twist: [10, 30]", "[0, 0, 0]")
    assert_one_line_error(engine("validate", path), "s.yaml:3:", "twist limits must")
    (tmp_path / "h.yaml").write_text(
        "joints:\n  - {type: hinge, a: door, swing: 20}\nentities:\n  - name: door\n"
        "    transform: {position: [0, 1, 0]}\n    rigid_body: {mass: 1}\n")
    assert_one_line_error(engine("validate", str(tmp_path / "h.yaml")), "h.yaml:2:", "belong to a ball joint")


@pytest.mark.parametrize("theta", [-2.5, -0.3, 0.0, 0.7, 3.0])
def test_a_hinge_limits_angle_and_axis_against_a_turn_built_about_its_axis(theta):
    """engine.physics.limits' compiled measure: body a set at q_b R(axis_b, theta) rest
    reads theta back (on a body and on the world), with the axis q_b axis_b."""
    from engine.physics.limits import HingeLimits, measure

    rng = np.random.default_rng(3)
    q_b = quat.normalize(rng.normal(size=4))
    rest = quat.normalize(rng.normal(size=4))
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    turn = quat.from_axis_angle(axis, theta)
    q_a = quat.mul(quat.mul(q_b, turn), rest)
    q_world = quat.mul(turn, rest)
    lim = HingeLimits(np.array([0, 2]), np.array([1, -1]), np.stack([axis, axis]), np.stack([rest, rest]),
                      np.full(2, -1.0), np.full(2, 1.0))
    got, world_axis = measure(lim, np.stack([q_a, q_b, q_world]))
    np.testing.assert_allclose(got, [theta, theta], atol=1e-12)
    np.testing.assert_allclose(world_axis, [quat.rotate(q_b, axis), axis], atol=1e-12)


def test_both_kinds_near_rows_in_one_call_are_each_kinds_own():
    """cone_twist.near_rows (hinge and cone-twist limits measured and picked in one
    compiled call, as a World's contact stage asks) gives the rows of limits.rows then
    cone_twist.rows exactly, on random poses where some limits are near and some not."""
    from engine.physics import limits
    from engine.physics.cone_twist import near_rows

    rng = np.random.default_rng(5)
    n = 6
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    cones = at_start(np.arange(1, n), np.arange(n - 1) - 1, axes[1:], quat.normalize(rng.normal(size=(n, 4))),
                     np.full(n - 1, 0.3), np.full(n - 1, -0.2), np.full(n - 1, 0.2))
    hinges = limits.HingeLimits(np.array([1, 3]), np.array([0, -1]), axes[:2], quat.normalize(rng.normal(size=(2, 4))),
                                np.array([-0.5, -0.1]), np.array([0.4, 0.1]))
    seen = 0
    for _ in range(20):
        q = quat.normalize(rng.normal(size=(n, 4)))
        want = [np.concatenate(parts) for parts in zip(limits.rows(hinges, q), rows(cones, q), strict=True)]
        got = near_rows(hinges, cones, q)
        for w, g in zip(want, got, strict=True):
            np.testing.assert_array_equal(g, w)
        seen += len(want[0])
    assert 0 < seen < 20 * (2 * 2 + 3 * (n - 1))   # some limits near, not all
    none = near_rows(None, cones, q)
    np.testing.assert_array_equal(none[3], rows(cones, q)[3])


def test_a_limit_the_bodies_close_on_fast_gets_its_row_early():
    """cone_twist.near_rows with angular velocities and a reach: a hinge 0.2 rad from
    its upper bound (beyond MARGIN, 0.05) gets its row only while body a turns towards
    the bound fast enough to close the 0.15 rad beyond MARGIN within the reach (9 rad/s
    over 4 steps of 1/240 s); turning away, or slower, it does not."""
    from engine.physics import limits
    from engine.physics.cone_twist import near_rows

    axis = np.array([0.0, 0.0, 1.0])
    hinge = limits.HingeLimits(np.array([0]), np.array([-1]), axis[None], quat.IDENTITY[None].copy(),
                               np.array([-1.0]), np.array([0.2]))
    q = quat.IDENTITY[None].copy()
    reach = 4 / 240
    assert limits.MARGIN == 0.05
    for spin, want in ((12.0, 1), (-12.0, 0), (6.0, 0), (0.0, 0)):
        a, b, ax, gap = near_rows(hinge, None, q, np.array([[0.0, 0.0, spin]]), reach)
        assert len(a) == want, spin
        if want:
            np.testing.assert_allclose(gap, [0.2])
            assert np.dot(ax[0], axis) < 0       # pushes back from the upper bound
    assert len(near_rows(hinge, None, q)[0]) == 0   # no velocities: MARGIN alone
