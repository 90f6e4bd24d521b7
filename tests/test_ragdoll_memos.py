"""What a ragdoll's frame keeps from frame to frame (plugins/ragdoll.py, ragdoll_modes.py):
its body index, the same array while the bodies keep their places, and its rows with it
(a slice where the bodies run on by one), made again when a removal renumbers them."""

from __future__ import annotations

import dataclasses

import numpy as np
from helpers import limp_guy

from plugins import ragdoll_modes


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
