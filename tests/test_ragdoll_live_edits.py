"""The ragdoll and cone-twist limits with the physics resource's live edits
(engine.builtins.physics_joints, physics_edit): a body removed below the ragdoll's
renumbers its bodies and the ragdoll keeps its joints and limits; its joints are one id
that `remove_joint` takes out whole; a cone limit added with `add_joint` holds, and is
gone with its joint."""

from __future__ import annotations

import numpy as np
from helpers import limp_guy

from engine.physics import constraints as cons


def _metric(app) -> float:
    got = {}
    for d in app.plugins.call("dump_metrics", app=app):
        got.update(d or {})
    return got["ragdoll_limit_error"]


def test_removing_the_ball_renumbers_the_ragdoll_and_it_holds():
    app, ps, st = limp_guy()
    names = [ps.bodies.names[k] for k in st.index]
    assert ps.bodies.names.index("ball") < min(st.index)   # so the removal moves every ragdoll body
    ps.remove(app, app.world.names["ball"])
    worst, off = 0.0, 0.0
    for _ in range(180):
        app.step()
        worst = max(worst, _metric(app))
        off = max(off, float(np.abs(cons.violation(ps.joints, ps.bodies.x, ps.bodies.q)).max()))
    assert [ps.bodies.names[k] for k in st.index] == names     # the same bodies, found again
    assert len(ps.owners.joints) == len(ps.joints.kind) and len(ps.owners.cones) == len(ps.cone_limits)
    assert worst < 0.02, worst
    assert off < 1e-6, off
    assert np.linalg.norm(ps.bodies.v[st.index], axis=1).max() < 0.5   # settling, not thrown about


def test_the_ragdolls_joints_are_one_id():
    app, ps, st = limp_guy()
    assert st.joint in ps.owners.specs and len(ps.joints.kind) > 0 and len(ps.cone_limits) > 0
    ps.remove_joint(app, st.joint)
    assert len(ps.joints.kind) == 0 and len(ps.cone_limits) == 0 and len(ps.limits) == 0
    for _ in range(30):
        app.step()
    assert _metric(app) == 0.0   # no limits left to break


def test_a_cone_added_while_running_holds_and_goes_with_its_joint(tmp_path):
    """A capsule spun at 3 rad/s about +Z on a world ball joint added at frame 5 with a
    30-degree cone: its swing stops at 30 degrees; once that joint is removed and a plain
    one added, it swings on past."""
    from engine.physics.cone_twist import angles
    from engine.run.app import App

    (tmp_path / "s.yaml").write_text(
        "physics: {integrator: rattle, substeps: 4, floor: false, gravity: [0, 0, 0]}\n"
        "entities:\n  - name: rod\n    transform: {position: [0.0, 1.2, 0.0]}\n"
        "    shape: {kind: capsule, radius: 0.05, height: 0.5}\n"
        "    rigid_body: {mass: 1.0}\n")
    app = App.load(str(tmp_path / "s.yaml"))
    ps = app.resources.physics
    for _ in range(5):
        app.step()
    spec = {"type": "ball", "a": "rod", "anchor_a": [0, 0.3, 0], "b": "world", "anchor_b": [0, 1.5, 0],
            "axis_a": [0, 1, 0]}
    k = ps.add_joint(app, {**spec, "swing": 30})
    ps.bodies.w[0] = [0.0, 0.0, 3.0]
    swing = []
    for _ in range(60):
        app.step()
        swing.append(float(angles(ps.cone_limits, ps.bodies.q)[0][0]))
    assert max(swing) < np.radians(30) + 0.02 and max(swing) > np.radians(30) - 0.02, np.degrees(max(swing))
    ps.remove_joint(app, k)
    assert len(ps.cone_limits) == 0
    ps.add_joint(app, spec)
    ps.bodies.w[0] = [0.0, 0.0, 3.0]
    tip = []
    for _ in range(30):
        app.step()
        up = ps.bodies.x[0] - np.array([0.0, 1.5, 0.0])
        tip.append(np.degrees(np.arccos(-up[1] / np.linalg.norm(up))))
    assert max(tip) > 45.0, max(tip)   # free to swing past the old cone
