"""The direct solve's size bound (engine.physics.contacts.DIRECT_ROWS): a jointed island
whose direct system would pass it (a 60-link chain lying on the floor: 180 joint rows
and some 60 contacts' threes) has its contacts swept iteratively instead, its joints
held by RATTLE: the chain lies on the floor (no link sinks past its radius and a few
millimetres), its joints hold, and a ragdoll-sized system (a 10-link chain) stays
direct."""

from __future__ import annotations

import pytest
from helpers import ROOT, spy

import engine.physics.contacts as contacts
from engine.physics.constraints import joint_gaps


@pytest.mark.parametrize(("links", "direct"), [(60, False), (10, True)])
def test_a_long_chain_on_the_floor_is_swept_iteratively_and_lies_on_it(links, direct, monkeypatch):
    from engine.run.app import App

    sizes = spy(monkeypatch, contacts, "_direct_rows")
    app = App.load(str(ROOT / "games/chain.yaml"), [f"chain.links={links}", "physics.floor=true",
                                                    "chain.release_angle=60", "chain.anchor=[0.0, 0.8, 0.0]"])
    for _ in range(240):
        app.step()
    ps = app.resources.physics
    radius = 0.012
    assert ps.bodies.x[:, 1].min() > radius - 0.004
    assert joint_gaps(ps.joints, ps.bodies.x, ps.bodies.q).max() < 1e-6
    assert sizes and (max(sizes) <= contacts.DIRECT_ROWS) == direct
