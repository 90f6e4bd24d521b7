"""Joints and shapes added and removed while running (the physics resource's add_joint,
remove_joint, set_shape): a pendulum caught at frame N keeps the exact period and falls
freely once let go; a chain built link by link, and a limited door, equal the same ones
loaded from a scene; removing a body takes its joints; bad specs give one-line errors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import ellipk

from engine.builtins.physics import RigidBody
from engine.components import Shape, Transform
from engine.run.app import App

G = 9.81
PIVOT = np.array([0.0, 2.0, 0.0])
BOB = np.array([0.5, 2.0 - np.sqrt(0.75), 0.0])   # 30 degrees out from PIVOT, 1 m away
EXACT = 4 * np.sqrt(1.0 / G) * ellipk(np.sin(np.radians(30) / 2) ** 2)


def load(tmp_path, text: str, name: str = "s.yaml") -> App:
    (tmp_path / name).write_text(text)
    return App.load(str(tmp_path / name))


def pendulum_app(tmp_path) -> App:
    """The bob hangs at rest from joint 0, a 1 m rod straight up to (BOB + 1 m up)."""
    top = BOB + [0.0, 1.0, 0.0]
    return load(tmp_path, (
        "physics: {integrator: rattle, substeps: 4, floor: false}\n"
        f"joints:\n  - {{type: distance, a: bob, b: world, anchor_b: {top.tolist()}}}\n"
        f"entities:\n  - name: bob\n    transform: {{position: {BOB.tolist()}}}\n"
        "    shape: {kind: sphere, radius: 0.08}\n    rigid_body: {mass: 1.0}\n"))


def test_pendulum_caught_then_let_go(tmp_path):
    """Hanging still for 30 frames; then joint 0 goes and a rod to PIVOT comes, 30 degrees
    out: the exact large-angle period (2e-5, as hw4's pendulum); let go at the top of a
    swing it falls as x(t) = x0 + v0 t + g t^2 / 2 (to 1e-9 m)."""
    app = pendulum_app(tmp_path)
    ps = app.resources.physics
    for _ in range(30):
        app.step()
    assert np.abs(ps.bodies.x[0] - BOB).max() < 1e-12   # hung still
    ps.remove_joint(app, 0)
    k = ps.add_joint(app, {"type": "distance", "a": "bob", "b": "world", "anchor_b": PIVOT.tolist()})
    assert k == 1 and len(ps.joints.kind) == 1 and ps.joints.length[0] == pytest.approx(1.0, abs=1e-15)
    t, x = [0.0], [ps.bodies.x[0, 0]]
    for f in range(1, 20 * 60 + 1):
        app.step()
        t.append(f / 60)
        x.append(ps.bodies.x[0, 0])
    t, x = np.array(t), np.array(x)
    i = np.flatnonzero((x[:-1] > 0) & (x[1:] <= 0))
    crossings = t[i] + (t[i + 1] - t[i]) * x[i] / (x[i] - x[i + 1])
    assert len(crossings) >= 9
    assert abs(np.diff(crossings).mean() - EXACT) / EXACT < 2e-5
    assert abs(np.linalg.norm(ps.bodies.x[0] - PIVOT) - 1.0) < 1e-9
    ps.remove_joint(app, k)
    assert len(ps.joints.kind) == 0 and ps.owners.specs == {}
    x0, v0 = ps.bodies.x[0].copy(), ps.bodies.v[0].copy()
    g = np.array([0.0, -G, 0.0])
    worst = 0.0
    for f in range(1, 61):
        app.step()
        s = f / 60
        worst = max(worst, float(np.abs(ps.bodies.x[0] - (x0 + v0 * s + 0.5 * g * s * s)).max()))
    assert worst < 1e-9, worst


LINKS = 6


def chain_entity(k: int) -> str:
    return (f"  - name: link{k}\n    transform: {{position: [{0.15 + 0.3 * k!r}, 2.0, 0.0]}}\n"
            "    shape: {kind: box, size: [0.28, 0.05, 0.05]}\n"
            "    rigid_body: {mass: 1.0, collision_group: chain}\n")


def chain_joint(k: int) -> dict:
    if k == 0:
        return {"type": "ball", "a": "link0", "b": "world", "anchor_a": [-0.15, 0.0, 0.0], "anchor_b": [0.0, 2.0, 0.0]}
    return {"type": "ball", "a": f"link{k}", "b": f"link{k - 1}", "anchor_a": [-0.15, 0.0, 0.0],
            "anchor_b": [0.15, 0.0, 0.0]}


def flow(d: dict) -> str:
    return "{" + ", ".join(f"{k}: {v}" for k, v in d.items()) + "}"


def chain_scene() -> str:
    return ("physics: {integrator: rattle, substeps: 4, floor: false}\njoints:\n"
            + "".join(f"  - {flow(chain_joint(k))}\n" for k in range(LINKS))
            + "entities:\n" + "".join(chain_entity(k) for k in range(LINKS)))


def state(ps) -> np.ndarray:
    b = ps.bodies
    return np.concatenate([b.x, b.q, b.v, b.w], axis=1)


def apart(one: App, other: App, frames: int) -> float:
    """Both run `frames` frames: the largest difference of their bodies' states."""
    worst = 0.0
    for _ in range(frames):
        one.step()
        other.step()
        worst = max(worst, float(np.abs(state(one.resources.physics) - state(other.resources.physics)).max()))
    return worst


def test_chain_built_link_by_link_equals_the_loaded_chain(tmp_path):
    """Six box links, horizontal, swinging from a world ball joint for 2 s: built link by
    link (add the body, then its joint) after 10 frames of an empty running scene, they
    follow the chain loaded from a scene to 1e-9."""
    loaded = load(tmp_path, chain_scene(), "a.yaml")
    built = load(tmp_path, "physics: {integrator: rattle, substeps: 4, floor: false}\n", "b.yaml")
    ps = built.resources.physics
    for _ in range(10):
        built.step()
    for k in range(LINKS):
        e = built.world.create(f"link{k}", Transform(position=np.array([0.15 + 0.3 * k, 2.0, 0.0])),
                               Shape(kind="box", size=np.array([0.28, 0.05, 0.05])),
                               RigidBody(mass=1.0, collision_group="chain"))
        assert ps.add(built, e) == k
        assert ps.add_joint(built, chain_joint(k)) == k
    assert state(ps).shape == state(loaded.resources.physics).shape
    assert apart(loaded, built, 120) < 1e-9
    assert float(np.ptp(ps.bodies.x[:, 1])) > 0.5   # it really swung


def test_removing_a_body_removes_its_joints(tmp_path):
    """Removing link 2 of the six takes its two joints (ids 2 and 3); the top two links
    keep their joints, the three below fall with their centre of mass at g (1e-9 m)."""
    app = load(tmp_path, chain_scene())
    ps = app.resources.physics
    for _ in range(20):
        app.step()
    ps.remove(app, app.world.by_name("link2"))
    assert sorted(ps.owners.specs) == [0, 1, 4, 5] and len(ps.joints.kind) == 4
    low = [ps.bodies.names.index(f"link{k}") for k in (3, 4, 5)]
    c0, v0 = ps.bodies.x[low].mean(axis=0), ps.bodies.v[low].mean(axis=0)
    g = np.array([0.0, -G, 0.0])
    for f in range(1, 31):
        app.step()
        s = f / 60
        assert np.abs(ps.bodies.x[low].mean(axis=0) - (c0 + v0 * s + 0.5 * g * s * s)).max() < 1e-9
    assert app.resources.physics.params is ps.params
    from engine.physics.constraints import joint_gaps

    assert joint_gaps(ps.joints, ps.bodies.x, ps.bodies.q).max() < 1e-9
    with pytest.raises(ValueError, match="no joint 2"):
        ps.remove_joint(app, 2)


DOOR = ("physics: {integrator: rattle, substeps: 4, floor: false}\n{joints}"
        "entities:\n  - name: door\n    transform: {position: [0.4, 1.0, 0.0]}\n"
        "    shape: {kind: box, size: [0.8, 0.1, 0.3]}\n    rigid_body: {mass: 2.0}\n")
HINGE = {"type": "hinge", "a": "door", "anchor_a": [-0.4, 0, 0], "b": "world", "anchor_b": [0, 1, 0],
         "axis_a": [0, 0, 1], "axis_b": [0, 0, 1], "limits": [-45, 10]}


def test_door_hinge_added_at_the_start_equals_the_loaded_door(tmp_path):
    """A limited hinge added before the first step: the door falls to its -45 degree stop
    exactly as the door whose hinge the scene gives (1e-9 over 3 s)."""
    loaded = load(tmp_path, DOOR.replace("{joints}", f"joints:\n  - {flow(HINGE)}\n"), "a.yaml")
    added = load(tmp_path, DOOR.replace("{joints}", ""), "b.yaml")
    ps = added.resources.physics
    assert ps.add_joint(added, HINGE) == 0 and len(ps.limits) == 1
    assert apart(loaded, added, 180) < 1e-9
    q = ps.bodies.q[0]
    assert abs(np.degrees(2 * np.arctan2(q[2], q[3])) + 45) < 0.05


@pytest.mark.parametrize(("spec", "message"), [
    ({"type": "ball", "a": "nobody"}, "add_joint: no simulated rigid body named 'nobody'"),
    ({"type": "ball", "a": "world"}, "add_joint: a joint needs two different bodies"),
    ({"type": "ball", "a": "bob", "anchor_b": [0, 3, 0], "colour": 1}, "add_joint: joint: unknown key 'colour'"),
    ({"type": "weld", "a": "bob"}, "add_joint: joint.type:"),
    ({"type": "distance", "a": "bob", "b": "world", "anchor_b": [0.5, 1 + 2.0 - np.sqrt(0.75), 0.0]},
     "add_joint: a distance joint between 'bob' and 'world' at these anchors exists already (joint 0)"),
])
def test_bad_specs_give_one_line(tmp_path, spec, message):
    app = pendulum_app(tmp_path)
    ps = app.resources.physics
    with pytest.raises(ValueError) as got:
        ps.add_joint(app, spec)
    assert str(got.value).startswith(message) and "\n" not in str(got.value), str(got.value)
    assert len(ps.joints.kind) == 1 and sorted(ps.owners.specs) == [0]   # nothing half-added


def test_a_shape_given_and_changed_while_running(tmp_path):
    """A shapeless body given a 0.1 m sphere lands on the floor at y = 0.1; turned into a
    0.4 m box it settles at 0.2 with the box's inertia (m s^2 / 6)."""
    app = load(tmp_path, "physics: {integrator: rattle, substeps: 4}\nentities:\n  - name: ball\n"
                         "    transform: {position: [0, 0.5, 0]}\n    rigid_body: {mass: 3.0}\n")
    ps = app.resources.physics
    e = app.world.by_name("ball")
    ps.set_shape(app, e, Shape(kind="sphere", radius=0.1))
    for _ in range(90):
        app.step()
    assert abs(ps.bodies.x[0, 1] - 0.1) < 1e-3
    assert np.allclose(ps.bodies.inertia[0], 0.4 * 3.0 * 0.01)
    ps.set_shape(app, e, Shape(kind="box", size=np.array([0.4, 0.4, 0.4])))
    for _ in range(120):
        app.step()
    assert abs(ps.bodies.x[0, 1] - 0.2) < 1e-3 and app.world.get(e, Shape).kind == "box"
    assert np.allclose(ps.bodies.inertia[0], 3.0 * 0.16 / 6)
    with pytest.raises(ValueError, match="^physics.set_shape: entity 'ghost' is not a simulated body$"):
        ps.set_shape(app, app.world.create("ghost"), None)
