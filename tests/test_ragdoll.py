"""The ragdoll of the guy (plugins/ragdoll.py, games/ragdoll.yaml): hit by the ball, he
goes limp from his walking pose and settles, measured: limits held, bone lengths kept,
no joint below the floor, at rest within 5 s, no energy gained; the skinned pose
follows the bodies; bad input is one error line."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine

SECONDS = 6.0


@pytest.fixture(scope="module")
def fall():
    """games/ragdoll.yaml run in process for SECONDS: per frame the guy's joints (world),
    the metrics, the bodies' speeds (the ball apart) and the total energy."""
    from engine.animation.character import Character
    from engine.builtins.physics import energies
    from engine.components import Transform
    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "ragdoll.yaml"))
    ps = app.resources.physics
    st = app.resources.ragdolls[0]
    guy = app.world.names["guy"]
    out = {"joints": [], "limit": [], "speed": [], "spin": [], "energy": [], "t": []}
    for _ in range(round(SECONDS * 60)):
        app.step()
        ch = app.world.get(guy, Character)
        out["joints"].append((app.world.get(guy, Transform).matrix() @ ch.world)[:, :3, 3].copy())
        metrics = {}
        for d in app.plugins.call("dump_metrics", app=app):
            metrics.update(d or {})
        out["limit"].append(metrics["ragdoll_limit_error"])
        out["speed"].append(np.linalg.norm(ps.bodies.v[st.index], axis=1).max())
        out["spin"].append(np.linalg.norm(ps.bodies.w[st.index], axis=1).max())
        out["energy"].append(sum(energies(ps)))
        out["t"].append(app.frame / 60)
    res = {k: np.array(v) for k, v in out.items()}
    res["limp_at"] = st.limp_at
    res["skeleton"] = ch.asset.skeleton
    res["joint_nodes"] = ch.asset.skins[0].joints
    return res


def test_the_ball_makes_him_limp_within_two_seconds(fall):
    assert fall["limp_at"] is not None and 0 < fall["limp_at"] < 120, fall["limp_at"]
    head = fall["skeleton"].keys.index("Bone05")
    assert fall["joints"][fall["limp_at"] - 1, head, 1] > 1.5      # walking upright until then
    assert fall["joints"][-1, head, 1] < 0.4                        # lying down at the end


def test_limits_hold(fall):
    """ragdoll_limit_error (the largest limit violation, radians) stays under 0.02 rad."""
    worst = fall["limit"].max()
    print(f"\n  ragdoll: largest limit violation {worst:.5f} rad, at rest {fall['limit'][-60:].max():.2e}")
    assert worst < 0.02 and fall["limit"][: fall["limp_at"]].max() == 0.0


def test_bone_lengths_kept_and_no_joint_below_the_floor(fall):
    """Every joint-to-parent distance of the 22 within 1% of the bind pose's at every
    frame; every joint above y = 0 at every frame from the hit on (before it, the walk
    clip's own toes are where it puts them)."""
    from engine.animation.local_to_world import world_matrices

    sk = fall["skeleton"]
    nodes = fall["joint_nodes"]
    kids = np.array([n for n in nodes if sk.parents[n] >= 0])
    bind = world_matrices(sk, sk.rest_t, sk.rest_r, sk.rest_s)[:, :3, 3]
    rest = np.linalg.norm(bind[kids] - bind[sk.parents[kids]], axis=1)
    now = np.linalg.norm(fall["joints"][:, kids] - fall["joints"][:, sk.parents[kids]], axis=2)
    change = np.abs(now / rest - 1.0).max()
    low = fall["joints"][fall["limp_at"]:, nodes, 1].min()
    print(f"\n  ragdoll: bone length change {change:.2e}, lowest joint {low * 100:.2f} cm after the hit "
          f"({fall['joints'][:fall['limp_at'], nodes, 1].min() * 100:.2f} cm while the walk clip played)")
    assert change < 0.01 and low > 0.0


def test_at_rest_within_five_seconds_and_no_energy_gained(fall):
    """From the hit on, the total energy (guy and ball) never rises above its value at the
    hit; 5 s after it, every body of the guy is slower than 5 cm/s and 0.2 rad/s."""
    k = fall["limp_at"]
    e = fall["energy"][k:]
    rise = (e - e[0]).max()
    rest = k + 5 * 60
    print(f"\n  ragdoll: energy {e[0]:.1f} J at the hit, largest rise {rise:.3g} J, "
          f"5 s later {fall['speed'][rest:].max():.4f} m/s {fall['spin'][rest:].max():.4f} rad/s")
    assert rise < 1e-6 * e[0] + 1e-6
    assert fall["speed"][rest:].max() < 0.05 and fall["spin"][rest:].max() < 0.2


def test_default_limits_hold_the_clips():
    """The idle and walk clips lie inside the default limits at every sampled time (he
    goes limp from them without a snap)."""
    from engine.animation.local_to_world import world_matrices
    from engine.animation.sampling import sample
    from engine.assets.character_models import compiled_clips, load_cached
    from engine.physics.ragdoll_fit import fit
    from engine.physics.ragdoll_pose import bodies_from_world, constraints, limit_error
    from plugins.ragdoll_guy import GUY_BODIES

    path = str(ROOT / "assets" / "lowpoly_guy.glb")
    model = load_cached(path)
    sk = model.skeleton
    bind = world_matrices(sk, sk.rest_t, sk.rest_r, sk.rest_s)
    f = fit(sk, model.skins, model.primitives, bind, 70.0, table=GUY_BODIES)
    _, hinges, cones = constraints(f, bind, np.arange(len(f.bones)))
    assert len(f.bones) == 17 and len(hinges) == 4 and len(cones) == 12
    for clip in compiled_clips(path)[:2]:      # idle, walk
        t, r, s = sample(clip, sk, np.linspace(0.0, clip.duration, 61))
        for i in range(61):
            _, q = bodies_from_world(f, world_matrices(sk, t[:, i], r[:, i], s[:, i]), np.eye(4))
            assert limit_error(hinges, cones, q) == 0.0


def test_pose_from_bodies_inverts_bodies_from_pose():
    """Bodies placed from a walk pose (moved and turned by a model matrix) give that pose
    back: each body bone's local translation and rotation to 1e-9, every other joint at
    its frozen local pose (here a later frame's), and the pose rebuilt puts every body
    back where it was."""
    from engine.animation.local_to_world import world_matrices
    from engine.animation.sampling import sample
    from engine.assets.character_models import compiled_clips, load_cached
    from engine.math import quat
    from engine.physics.ragdoll_fit import fit
    from engine.physics.ragdoll_pose import bodies_from_world, local_pose_from_bodies
    from plugins.ragdoll_guy import GUY_BODIES

    path = str(ROOT / "assets" / "lowpoly_guy.glb")
    model = load_cached(path)
    sk = model.skeleton
    f = fit(sk, model.skins, model.primitives, world_matrices(sk, sk.rest_t, sk.rest_r, sk.rest_s), 70.0,
            table=GUY_BODIES)
    walk = compiled_clips(path)[1]
    t, r, s = sample(walk, sk, np.array([0.3, 0.7]))
    m = np.eye(4)
    m[:3, :3] = quat.to_matrix(quat.from_axis_angle(np.array([0.0, 1.0, 0.0]), 0.8))
    m[:3, 3] = [1.5, 0.1, -2.0]
    x, q = bodies_from_world(f, world_matrices(sk, t[:, 0], r[:, 0], s[:, 0]), m)
    lt, lr = local_pose_from_bodies(f, sk, x, q, m, t[:, 1], r[:, 1], s[:, 0])
    body = np.zeros(len(sk.parents), dtype=bool)
    body[f.joint] = True
    assert body.sum() == 17 and (~body).sum() > 0
    assert np.array_equal(lt[~body], t[~body, 1]) and np.array_equal(lr[~body], r[~body, 1])
    x2, q2 = bodies_from_world(f, world_matrices(sk, lt, lr, s[:, 0]), m)   # forward again: the same bodies
    assert np.abs(x2 - x).max() < 1e-9 and np.abs(np.abs(np.einsum("nk,nk->n", q2, q)) - 1.0).max() < 1e-9
    # a body under a body (or the root) has the pose's own local back
    direct = body & np.isin(np.asarray(sk.parents), np.r_[-1, f.joint])
    assert direct.sum() >= 15
    assert np.abs(lt[direct] - t[direct, 0]).max() < 1e-9
    assert np.abs(np.abs(np.einsum("nk,nk->n", lr[direct], r[direct, 0])) - 1.0).max() < 1e-9


def test_capsules_fit_the_bones():
    """Lengths from the skeleton (a shin's cap centres at knee and ankle: 0.42 m), radii
    from the mesh (a thigh thicker than a shin thicker than a forearm), 70 kg in all."""
    from engine.animation.local_to_world import world_matrices
    from engine.assets.character_models import load_cached
    from engine.physics.ragdoll_fit import fit
    from plugins.ragdoll_guy import GUY_BODIES

    model = load_cached(str(ROOT / "assets" / "lowpoly_guy.glb"))
    sk = model.skeleton
    f = fit(sk, model.skins, model.primitives, world_matrices(sk, sk.rest_t, sk.rest_r, sk.rest_s), 70.0,
            table=GUY_BODIES)
    r = dict(zip(f.bones, f.radius, strict=True))
    h = dict(zip(f.bones, f.height, strict=True))
    assert abs(h["Bone15"] - 0.42) < 1e-3 and abs(h["Bone07"] - np.hypot(0.07, 0.27)) < 1e-3
    assert r["Bone14"] > r["Bone15"] > r["Bone08"] > 0.02 and r["Bone03"] > 0.08
    assert abs(f.mass.sum() - 70.0) < 1e-9


def test_r_makes_him_limp_and_the_dump_follows_the_bodies(tmp_path):
    """No ball (on_hit off): R at frame 20 makes him limp; the dump's joints are the
    bodies' (the pelvis joint sits at its capsule's centre less its offset) and carry
    ragdoll_limit_error."""
    (tmp_path / "r.yaml").write_text(
        "plugins: [ragdoll]\nphysics: {substeps: 4}\nentities:\n  - name: guy\n"
        "    character: {model: assets/lowpoly_guy.glb, clip: idle}\n    ragdoll: {on_hit: false}\n")
    (tmp_path / "r.replay.yaml").write_text(
        f"scene: {tmp_path / 'r.yaml'}\ndt: 0.016666666666666666\nwindow: [1280, 720]\n"
        "events:\n  - {frame: 20, type: key_press, key: R}\n")
    out = tmp_path / "d.jsonl"
    proc = engine("run", str(tmp_path / "r.yaml"), "--no-render", "--seconds", "1.5", "--replay",
                  str(tmp_path / "r.replay.yaml"), "--dump-state", str(out))
    assert proc.returncode == 0, proc.stderr
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    head = [r["entities"]["guy"]["joints"]["Bone05"][13] for r in rows]
    assert abs(head[15] - head[0]) < 0.02 and head[-1] < head[15] - 0.5   # idle, then falls
    last = rows[-1]
    pelvis = np.array(last["entities"]["guy.Dummy01"]["position"])
    joint = np.array(last["entities"]["guy"]["joints"]["Dummy01"][12:15])
    assert abs(np.linalg.norm(pelvis - joint) - 0.03) < 1e-6    # the fitted centre is 3 cm below the pelvis joint
    assert all(r["metrics"]["ragdoll_limit_error"] < 0.02 for r in rows)


@pytest.mark.parametrize("ragdoll, needle", [
    ("{joints: {Bone15: {limits: [10, 20]}}}", "hinge limits must satisfy"),
    ("{joints: {Bone07: {swing: 200}}}", "swing must lie in (0, 180)"),
    ("{joints: {Bone99: {swing: 20}}}", "'Bone99' is not a ragdoll joint"),
    ("{joints: {Bone15: {swing: 20}}}", "Bone15 is a hinge"),
    ("{joints: {Bone07: {limits: [-10, 10]}}}", "Bone07 is a ball joint"),
    ("{mass: -3}", "mass must lie in [1e-06, 1e+09] kg"),
    ("{mass: 1.0e-320}", "mass must lie in [1e-06, 1e+09] kg"),  # found by fuzzing: a singular inertia
    ("{key: r}", "key names are upper case"),
])
def test_bad_ragdolls_are_one_line_errors(tmp_path, ragdoll, needle):
    (tmp_path / "s.yaml").write_text(
        "plugins: [ragdoll]\nentities:\n  - name: guy\n    character: {model: assets/lowpoly_guy.glb}\n"
        f"    ragdoll: {ragdoll}\n")
    assert_one_line_error(engine("validate", str(tmp_path / "s.yaml")), "s.yaml:5:", needle)


def test_any_character_is_fitted_from_its_skeleton(tmp_path):
    """The twist arm (two skin joints, not the guy's skeleton) gets a ragdoll fitted from
    its own skeleton: a root capsule on the arm, a ball-jointed one on the forearm, as long
    as the bones; it goes limp and falls to the floor. An entity with no character is an
    error at its ragdoll line."""
    from engine.run.app import App

    (tmp_path / "s.yaml").write_text(
        "plugins: [ragdoll]\nentities:\n  - name: arm\n    transform: {position: [0, 1, 0]}\n"
        "    character: {model: assets/twist_arm.glb}\n    ragdoll: {limp: true}\n")
    app = App.load(str(tmp_path / "s.yaml"))
    st = app.resources.ragdolls[0]
    assert st.fit.bones == ["Arm", "Forearm"] and [k[0] for k in st.fit.kinds] == ["root", "ball"]
    sk = st.fit.joint
    assert np.all(st.fit.height > 0) and abs(st.fit.mass.sum() - 70.0) < 1e-9
    for _ in range(120):
        app.step()
    ps = app.resources.physics
    assert len(sk) == 2 and np.all(np.isfinite(ps.bodies.x)) and ps.bodies.x[:, 1].min() < 0.5
    (tmp_path / "t.yaml").write_text("plugins: [ragdoll]\nentities:\n  - name: box\n    ragdoll: {}\n")
    assert_one_line_error(engine("validate", str(tmp_path / "t.yaml")), "t.yaml:4:", "no character")
