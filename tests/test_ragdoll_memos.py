"""What a ragdoll's frame keeps from frame to frame (plugins/ragdoll.py, ragdoll_modes.py):
its body index, the same array while the bodies keep their places, and its rows with it
(a slice where the bodies run on by one), made again when a removal renumbers them; a
limp ragdoll's tracking error made when it is read, the number np.linalg.norm gives; the
tracking error's one root."""

from __future__ import annotations

import dataclasses

import numpy as np
from helpers import ROOT, limp_guy

from plugins import ragdoll_modes
from plugins.ragdoll_drive import tracking_error


def test_the_index_is_kept_while_the_bodies_stay_and_made_again_when_renumbered():
    app, ps, st = limp_guy(1)
    index, rows = st.index, ragdoll_modes._rows(st)
    first = int(index[0])
    assert rows[1] == slice(first, first + 17) and np.array_equal(index, np.arange(first, first + 17))
    for _ in range(5):
        app.step()
    assert st.index is index and ragdoll_modes._rows(st) is rows   # nothing made again
    ps.remove(app, app.world.names["ball"])   # a body below his: every one of his moves down by one
    app.step()
    assert st.index is not index and np.array_equal(st.index, index - 1)
    again = ragdoll_modes._rows(st)
    assert again[1] == slice(first - 1, first + 16)
    assert np.array_equal(again[2], st.index[st.fit.child]) and np.array_equal(again[3], st.index[st.fit.parent_of])
    assert np.array_equal(ps.bodies.x[again[1]], ps.bodies.x[st.index])


def test_bodies_out_of_order_are_their_index_not_a_slice():
    _, _, st = limp_guy(1)
    shuffled = dataclasses.replace(st, index=st.index[::-1].copy(), rows=None)
    rows = ragdoll_modes._rows(shuffled)
    assert rows[1] is shuffled.index and np.array_equal(rows[2], shuffled.index[st.fit.child])


def test_a_limp_ragdolls_tracking_error_is_made_when_read_and_is_the_norms_number():
    from engine.animation.character import Character
    from engine.components import Transform

    app, _, st = limp_guy(1)
    ch = app.world.get(st.entity, Character)
    for _ in range(3):
        app.step()
        assert isinstance(st.tracking_of, tuple)   # not made yet: nothing has read it
        now = (app.world.get(st.entity, Transform).matrix() @ ch.world)[:, :3, 3]
        model, world = st.anim_world
        want = float(np.linalg.norm(now - (model @ world)[:, :3, 3], axis=1).max())
        assert st.tracking == want and st.tracking_of == want   # made once, kept
        assert 0.05 < want < 2.0   # he falls away from the walk he would be playing
    got = {}
    for d in app.plugins.call("dump_entity", app=app, entity=st.entity, name="guy"):
        got.update(d or {})
    assert got["ragdoll"] == {"state": "limp", "tracking_error": st.tracking}


def test_a_powered_ragdolls_tracking_error_is_made_each_frame():
    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "stumble.yaml"))
    st = app.resources.ragdolls[0]
    for _ in range(20):
        app.step()
        assert st.state == "powered" and isinstance(st.tracking_of, float)   # the next frame reads it
    assert 0.0 < st.tracking < 0.03


def test_tracking_error_is_the_largest_norm_to_the_last_bit():
    rng = np.random.default_rng(7)
    for _ in range(300):
        a, b = rng.normal(size=(26, 3)) * rng.uniform(0.01, 10.0), rng.normal(size=(26, 3))
        b[5] = a[5] + 1e-9 * rng.normal(size=3)   # a tiny distance beside big ones
        assert tracking_error(a, b) == float(np.linalg.norm(a - b, axis=1).max())
    a[3, 1] = np.nan
    assert np.isnan(tracking_error(a, b))
