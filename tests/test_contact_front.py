"""engine.physics.contact_front (a jointed world's rotations, broadphase, floor and round
pairs, near limits, island link and exact pick in one compiled call, with the direct
solve after them: engine.physics.jointed_contacts) against those stages run apart
(engine.physics.contacts with _front off): the same contacts, limit rows, islands and
pick at every sub-step of a ragdoll's fall, the same run bit for bit, and a world with a
box goes back to the stages apart."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from helpers import ROOT, a_call_a_sub_step, no_sub_step_calls, spy, the_stages_apart

import engine.physics.contacts as contacts
from engine.physics import collide, islands, joint_kernels, near_limits
from engine.physics.world import World


def _apart(c, b, limits, held, joints, reach):
    """The stages one by one on a copy of the islands: (rot, contacts, rows, label, pick)."""
    c = copy.copy(c)
    c.islands = copy.deepcopy(c.islands)
    rot = joint_kernels.rotations(np.ascontiguousarray(b.q, dtype=np.float64))
    con = collide.find(c, b, rot)
    lim = near_limits.rows(limits, b, reach)
    label = islands.link(c.islands, con.a, con.b, b.inv_mass > 0)
    return rot, con, lim, label, contacts._pick(label, held, lim, con, joints), c.islands


def _same(got, want) -> None:
    rot, con, lim, label, picked = got
    rot_w, con_w, lim_w, label_w, picked_w, isl_w = want
    assert np.array_equal(rot, rot_w)
    for f in ("a", "b", "point", "normal", "depth"):
        assert np.array_equal(getattr(con, f), getattr(con_w, f)), f
    for x, y in zip((*lim, label, *picked), (*lim_w, label_w, *picked_w), strict=True):
        assert x.dtype == y.dtype and np.array_equal(x, y)


def _ragdoll_frames(frames: int, front: bool, check: bool = False, one_call: bool = False,
                    many: bool = False) -> list:
    """The ragdoll's states over `frames` frames: with the front's compiled call (`front`)
    or the stages apart, and the sub-steps in compiled calls (`one_call`: step.
    _many_calls, a frame's in one where `many`, else a call each) or not; `check`: each
    sub-step's front held against the stages apart."""
    from engine.run.app import App

    app = App.load(str(ROOT / "games/ragdoll.yaml"))
    seen = []
    real, solve = contacts._front, contacts.solve

    def checked(c, b, h, limits=None, held=None, reproject=None, joints=None, gravity=None, motors=None):
        want = _apart(c, b, limits, held, joints, contacts.REACH * h)
        got = []
        inner = pytest.MonkeyPatch()
        inner.setattr(contacts, "_front", lambda *a: got.append(real(*a)) or got[-1])
        try:
            out = solve(c, b, h, limits, held, reproject, joints, gravity, motors)
        finally:
            inner.undo()
        if got and got[0] is not None:
            _same(got[0][:5], want)
            for f in ("label", "split", "links"):
                assert np.array_equal(getattr(c.islands, f), getattr(want[5], f))
            seen.append((len(got[0][1]), got[0][5] is not None))
        return out

    mp = pytest.MonkeyPatch()
    if not one_call:
        no_sub_step_calls(mp)
    elif not many:
        a_call_a_sub_step(mp)
    if not front:
        mp.setattr(contacts, "_front", lambda *a: None)
    if check:   # the step imports contacts.solve as it runs
        mp.setattr(contacts, "solve", checked)
    try:
        states = []
        for _ in range(frames):
            app.step()
            b = app.resources.physics.bodies
            states.append(tuple(a.copy() for a in (b.x, b.q, b.v, b.w)))
    finally:
        mp.undo()
    return states if not check else seen


def test_the_front_gives_the_stages_answers_at_every_sub_step_of_a_fall():
    """Hit at frame 32, falling and landing by 110: each sub-step's fused answer is the
    stages' own, contacts with the floor among them."""
    seen = _ragdoll_frames(110, True, check=True)
    assert len(seen) > 100 and max(n for n, _ in seen) > 3
    assert sum(direct for n, direct in seen if n) > 50   # the direct solve ran in the same call


def test_a_ragdoll_runs_the_same_with_the_stages_apart():
    on, off = _ragdoll_frames(90, True), _ragdoll_frames(90, False)
    for a, b in zip(on, off, strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_a_ragdoll_runs_the_same_with_its_sub_step_in_one_call(monkeypatch):
    """A sub-step a call (engine.physics.jointed_frame.sub_steps of one: RATTLE, the fast
    test, the contacts' front to the direct solve and the iterative islands) against the
    stages fully apart (no call, no front), bit for bit over the hit, the fall and the
    landing; the call finished most sub-steps itself."""
    from engine.physics import jointed_frame, jointed_step

    seen = spy(monkeypatch, jointed_frame, "sub_steps", lambda out: out[1])
    one = _ragdoll_frames(110, True, one_call=True)
    monkeypatch.undo()
    apart = _ragdoll_frames(110, False)
    for a, b in zip(one, apart, strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert seen.count(jointed_step.SOLVED) > 300


def test_a_ragdoll_runs_the_same_with_a_frames_sub_steps_in_one_call(monkeypatch):
    """engine.physics.jointed_frame.sub_steps (a frame's sub-steps in one call, the ball's
    iterative island and the kept islands, direct system and warm start carried between
    them) against one call a sub-step, bit for bit over the hit, the fall and the landing;
    it finished most frames whole, and handed a sub-step back only where it could not."""
    from engine.physics import jointed_frame

    done = spy(monkeypatch, jointed_frame, "sub_steps", lambda out: (out[0], out[1]))
    many = _ragdoll_frames(110, True, one_call=True, many=True)
    monkeypatch.undo()
    one = _ragdoll_frames(110, True, one_call=True)
    for a, b in zip(many, one, strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    whole = sum(1 for n, _ in done if n == 4)
    assert whole > 70, done   # he is limp from the hit at frame 32


def test_a_box_among_the_pairs_sends_the_stages_apart():
    """A pair of spheres on a limited ball joint falling onto a box: the front sees the
    box's pair, says so once (Colliders.cache), and the run is the stages' own."""

    def run(front: bool):
        w = World(substeps=2)
        w.add_body("box", size=(1.0, 0.2, 1.0), fixed=True, position=(0.0, 0.1, 0.0))
        s = [w.add_body("sphere", radius=0.1, position=(x, 0.5, 0.0)) for x in (-0.1, 0.15)]
        w.add_joint("ball", s[0], s[1], anchor_a=(0.125, 0.0, 0.0), anchor_b=(-0.125, 0.0, 0.0), swing=0.5)
        mp = pytest.MonkeyPatch()
        if not front:
            the_stages_apart(mp)
        try:
            for _ in range(40):
                w.step(1 / 60)
        finally:
            mp.undo()
        return w

    on, off = run(True), run(False)
    assert on.colliders.cache.get("boxes") is True and "boxes" not in off.colliders.cache
    assert np.array_equal(on.bodies.x, off.bodies.x) and np.array_equal(on.bodies.w, off.bodies.w)
