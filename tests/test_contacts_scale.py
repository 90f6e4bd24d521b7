"""Issue 14: contacts at scale. The broadphase against brute force, the compiled box-box
test against the geometry, a pile settling (at rest, no deep penetration, nothing through
the floor), waking a sleeping pile adds no energy, bodies added and removed while
running, and numba stays out of scenes without physics or characters."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
from helpers import ROOT

if str(ROOT) not in sys.path:   # benchmarks/ (the pile generator) lives beside the package
    sys.path.insert(0, str(ROOT))

from engine.math import quat
from engine.physics import box_box
from engine.physics.broadphase import SweepAndPrune, bounds
from engine.physics.shapes import BOX, CAPSULE, SPHERE


def _random_shapes(n: int, seed: int):
    rng = np.random.default_rng(seed)
    kind = rng.choice([SPHERE, BOX, CAPSULE], n)
    half = rng.uniform(0.05, 0.3, (n, 3))
    radius = rng.uniform(0.05, 0.2, n)
    height = rng.uniform(0.0, 0.4, n)
    x = rng.uniform(-1.5, 1.5, (n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return kind, half, radius, height, x, quat.to_matrix(q)


def test_broadphase_finds_exactly_the_overlapping_bounds():
    """Sweep and prune, kept between calls while the bodies move, returns the same pairs as
    testing every pair's bounds, minus the skipped, grouped and both-fixed ones."""
    n = 150
    kind, half, radius, height, x, rot = _random_shapes(n, 3)
    group = np.full(n, -1)
    group[:10] = 0
    moving = np.ones(n, dtype=bool)
    moving[10:20] = False
    skip = frozenset({(30, 31), (40, 77)})
    sap = SweepAndPrune(n, skip)
    rng = np.random.default_rng(4)
    for _ in range(5):
        lo, hi = bounds(kind, half, radius, height, x, rot, 1e-3)
        got = {tuple(p) for p in sap.pairs(lo, hi, kind, moving, group).tolist()}
        i, j = np.triu_indices(n, 1)
        over = np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)
        ok = over & (moving[i] | moving[j]) & ~((group[i] >= 0) & (group[i] == group[j]))
        want = {(a, b) for a, b in zip(i[ok].tolist(), j[ok].tolist(), strict=True)} - skip
        assert got == want and len(want) > 20
        x = x + rng.normal(scale=0.2, size=x.shape)   # bodies pass each other: the kept order re-sorts


def test_box_bounds_are_the_turned_box():
    """A unit cube turned 45 degrees about y: its bounds reach sqrt(2) / 2 in x and z."""
    rot = quat.to_matrix(quat.from_axis_angle([0.0, 1.0, 0.0], np.pi / 4))[None]
    lo, hi = bounds(np.array([BOX]), np.full((1, 3), 0.5), np.zeros(1), np.zeros(1), np.zeros((1, 3)), rot, 0.0)
    assert np.allclose(hi[0], [np.sqrt(0.5), 0.5, np.sqrt(0.5)]) and np.allclose(lo[0], -hi[0])


def test_box_on_box_contacts_are_the_overlap_rectangle():
    """A 0.2 m box sunk 1 mm into a 0.4 m box below it, shifted by (0.15, 0.05) in x, z:
    four contacts at the corners of the overlap of the two faces, depth 1 mm each, normal +y."""
    x = np.array([[0.0, 0.2, 0.0], [0.15, 0.2 + 0.2 + 0.1 - 1e-3, 0.05]])
    half = np.array([[0.2, 0.2, 0.2], [0.1, 0.1, 0.1]])
    axes = np.tile(np.eye(3), (2, 1, 1))
    a, b, p, n, d = box_box.find(np.array([[0, 1]]), x, axes, half)
    assert len(a) == 4 and set(a.tolist()) == {1} and set(b.tolist()) == {0}
    assert np.allclose(d, 1e-3) and np.allclose(n, [0.0, 1.0, 0.0])
    xs, zs = sorted(set(np.round(p[:, 0], 9))), sorted(set(np.round(p[:, 2], 9)))
    assert np.allclose(xs, [0.05, 0.2]) and np.allclose(zs, [-0.05, 0.15])
    assert np.allclose(p[:, 1], 0.4 - 1e-3 + 0.5e-3)   # half way into the overlap
    far = x.copy()
    far[1, 1] += 0.01
    assert len(box_box.find(np.array([[0, 1]]), far, axes, half)[0]) == 0


def test_a_pile_settles_without_sinking():
    """60 boxes dropped in the benchmark's loose grid, 6 s: at least 95% at rest (under
    0.05 m/s), no contact deeper than 5 mm, no box centre under 0.09 m (through the floor)."""
    from benchmarks import pile

    r = pile.run_engine(60, seconds=6.0)
    assert r["rest"] >= 0.95 and r["depth"] < 5e-3 and r["lowest"] > 0.09, r


def test_waking_a_sleeping_pile_adds_no_energy():
    """20 boxes settle and fall asleep island by island; waking them all at once, the pile
    neither jumps nor gains energy over the next second."""
    from benchmarks import pile
    from engine.builtins.physics import energies
    from engine.physics.sleep import wake

    app = pile.load_engine(pile.scene_text(20))
    ps = app.resources.physics
    for _ in range(300):
        app.step()
    assert ps.sleep.asleep.mean() >= 0.9
    before = sum(energies(ps))
    rest = ps.bodies.x.copy()
    wake(ps.sleep, ps.bodies, np.arange(len(ps.bodies)))
    assert not ps.sleep.asleep.any()
    highest = 0.0
    for _ in range(60):
        app.step()
        assert sum(energies(ps)) <= before + 1e-6
        highest = max(highest, float((ps.bodies.x[:, 1] - rest[:, 1]).max()))
    assert highest < 1e-4, highest


def test_bodies_added_and_removed_while_running():
    """games/stack.yaml: a box spawned above the stack lands on its top; removing the
    bottom box lets the other nine fall by its height onto the floor; the runs stay finite."""
    from engine.builtins.physics import RigidBody
    from engine.components import Shape, Transform
    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "stack.yaml"))
    ps = app.resources.physics
    for _ in range(30):
        app.step()
    extra = app.world.create("extra", Transform(position=np.array([0.0, 2.5, 0.0])),
                             Shape(kind="box", size=np.array([0.2, 0.2, 0.2])), RigidBody(mass=1.0))
    k = ps.add(app, extra)
    assert k == 10 and len(ps.bodies) == 11
    for _ in range(120):
        app.step()
    assert abs(ps.bodies.x[k, 1] - 2.1) < 2e-3
    assert abs(app.world.get(extra, Transform).position[1] - ps.bodies.x[k, 1]) < 1e-12
    box0 = app.world.by_name("box0")
    ps.remove(app, box0)
    assert len(ps.bodies) == 10 and app.world.get(extra, RigidBody).index == 9
    for _ in range(120):
        app.step()
    assert np.abs(ps.bodies.x[:, 1] - (0.1 + 0.2 * np.arange(10))).max() < 3e-3
    assert np.all(np.isfinite(ps.bodies.x))


def test_removing_a_jointed_body_drops_its_joints(tmp_path):
    """A door on a limited world hinge: removing the door leaves no joints or limits and
    the scene runs on."""
    from engine.run.app import App

    (tmp_path / "s.yaml").write_text(
        "physics: {floor: false}\njoints:\n  - {type: hinge, a: door, anchor_a: [-0.4, 0, 0], b: world,"
        " anchor_b: [0, 1, 0], limits: [-45, 10]}\nentities:\n  - name: door\n    transform: {position: [0.4, 1, 0]}\n"
        "    shape: {kind: box, size: [0.8, 0.1, 0.3]}\n    rigid_body: {mass: 2.0}\n  - name: ball\n"
        "    transform: {position: [3, 1, 0]}\n    shape: {kind: sphere, radius: 0.1}\n    rigid_body: {mass: 1}\n")
    app = App.load(str(tmp_path / "s.yaml"))
    ps = app.resources.physics
    app.step()
    ps.remove(app, app.world.by_name("door"))
    assert len(ps.joints.kind) == 0 and len(ps.limits) == 0 and len(ps.bodies) == 1
    for _ in range(30):
        app.step()
    assert ps.bodies.x[0, 1] < 1.0   # the ball falls (no floor)


def test_scenes_without_physics_or_characters_do_not_import_numba():
    code = ("import sys\nfrom engine.run.app import App\napp = App.load('games/empty.yaml')\n"
            "[app.step() for _ in range(3)]\nprint('numba' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "False"
