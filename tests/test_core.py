"""Unit tests of the small core pieces: fixed clock, world queries, camera maths, schema."""

from __future__ import annotations

import math

import numpy as np
import pytest

from engine.components import Camera, Material, Transform
from engine.core import camera as cm
from engine.core.objects import World
from engine.core.system import FixedClock


def test_fixed_clock_keeps_remainder_and_cannot_spiral():
    c = FixedClock(1 / 60, max_steps=4)
    steps = [c.advance(1 / 120) for _ in range(10)]
    assert sum(steps) == 5 and max(steps) == 1
    assert c.advance(10.0) == 4  # a stall runs at most max_steps
    assert c.accumulator < 1 / 60 + 1e-12
    assert c.dropped == pytest.approx(10.0 - 4 / 60)


def test_fixed_clock_at_render_rate_is_one_step_per_frame():
    c = FixedClock(1 / 60)
    assert [c.advance(1 / 60) for _ in range(600)] == [1] * 600


def test_world_queries():
    w = World()
    a = w.create("a", Transform(), Material())
    b = w.create(None, Transform())
    assert [e for e, _ in w.query(Transform)] == [a, b]
    assert [e for e, *_ in w.query(Transform, Material)] == [a]
    assert w.by_name("a") == a and w.name_of(b) is None
    with pytest.raises(ValueError):
        w.create("a")
    w.remove(a, Material)
    assert list(w.query(Material)) == []


def test_screen_ray_passes_through_projected_points():
    cam = Camera(target=np.array([0.3, 1.0, -0.2]), distance=4.0, yaw=0.7, pitch=0.4)
    rng = np.random.default_rng(1)
    for p in rng.uniform(-1, 1, size=(20, 3)):
        clip = cm.projection_matrix(cam, 800, 600) @ cm.view_matrix(cam) @ np.append(p, 1)
        ndc = clip[:3] / clip[3]
        x, y = (ndc[0] + 1) / 2 * 800, (ndc[1] + 1) / 2 * 600
        o, d = cm.screen_to_ray(cam, x, y, 800, 600)
        off = (p - o) - np.dot(p - o, d) * d
        assert np.linalg.norm(off) < 1e-9
        assert abs(np.linalg.norm(d) - 1) < 1e-12


def test_ray_hits():
    o, d = np.zeros(3), np.array([0.0, 0.0, -1.0])
    assert cm.ray_sphere(o, d, np.array([0, 0, -5.0]), 1.0) == pytest.approx(4.0)
    assert cm.ray_sphere(o, d, np.array([0, 3, -5.0]), 1.0) is None
    hit = cm.ray_plane(np.array([0, 2.0, 0]), np.array([0, -1.0, 0]), np.zeros(3), np.array([0, 1.0, 0]))
    assert np.allclose(hit, 0)


def test_camera_orbit_clamps_pitch_and_eye_distance():
    cam = Camera(distance=3.0)
    cm.orbit(cam, 0.5, 10.0)
    assert cam.pitch == cm.MAX_PITCH
    assert np.linalg.norm(cm.eye(cam) - cam.target) == pytest.approx(3.0)
    q = cm.orientation(cam)
    from engine.math.quat import rotate

    forward = rotate(q, [0.0, 0.0, -1.0])
    to_target = (cam.target - cm.eye(cam)) / 3.0
    assert np.allclose(forward, to_target, atol=1e-12)


def test_transform_matrix_and_normalised_rotation():
    t = Transform(position=np.array([1.0, 2, 3]), rotation=np.array([0, 0, 2.0, 0]),
                  scale=np.array([2.0, 2, 2]))
    assert np.allclose(t.rotation, [0, 0, 1, 0])
    m = t.matrix()
    assert np.allclose(m @ [1, 0, 0, 1], [1 - 2, 2, 3, 1])
    assert math.isclose(np.linalg.det(m[:3, :3]), 8.0)


def test_transform_matrix_follows_every_change_and_is_never_shared():
    """Asked again unchanged it is the same numbers (a new array, so a caller's edit cannot
    reach the next caller); written in place, replaced, or scaled, it follows, bit for bit
    as a new transform's."""
    from engine.math import quat

    t = Transform(position=np.array([1.0, 2, 3]), rotation=quat.normalize(np.array([0.1, 0.2, 0.3, 0.9])))
    first = t.matrix()
    first[0, 0] = 99.0
    again = t.matrix()
    assert again is not first and again[0, 0] != 99.0
    for edit in (lambda: t.position.__setitem__(1, -4.0), lambda: setattr(t, "rotation", quat.about_y(0.7)),
                 lambda: t.scale.__setitem__(2, 3.0), lambda: t.rotation.__setitem__(0, 0.0)):
        edit()
        fresh = Transform(position=t.position.copy(), rotation=t.rotation.copy(), scale=t.scale.copy())
        fresh.rotation = t.rotation.copy()   # exactly these numbers, not normalised again
        assert np.array_equal(t.matrix(), fresh.matrix())


def test_a_ragdolls_model_matrix_follows_its_transform():
    """plugins.ragdoll_modes._model, made once while the character's transform stays the
    same: after a move, a turn or an edit in place it is the transform's matrix again."""
    from pathlib import Path

    from engine.math import quat
    from engine.run.app import App
    from plugins.ragdoll_modes import _model

    app = App.load(str(Path(__file__).resolve().parents[1] / "games/ragdoll.yaml"))
    st = app.resources.ragdolls[0]
    tr = app.world.get(st.entity, Transform)
    assert np.array_equal(_model(app, st), tr.matrix()) and _model(app, st) is _model(app, st)
    for edit in (lambda: setattr(tr, "position", tr.position + 0.5), lambda: setattr(tr, "rotation", quat.about_y(0.3)),
                 lambda: tr.position.__setitem__(0, -2.0)):
        edit()
        assert np.array_equal(_model(app, st), tr.matrix())
