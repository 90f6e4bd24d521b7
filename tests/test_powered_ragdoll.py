"""The powered ragdoll (games/stumble.yaml): he walks driven toward the walk clip, a shove
at 2 s staggers him, a blow at 6 s floors him, he gets up and walks on. Measured from
the dump's `ragdoll: {state, tracking_error}`, his joints and `ragdoll_limit_error`,
frame by frame; bad hits are one error line."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine

SECONDS = 14.0
SHOVE, BLOW = 2.0, 6.0
GUY = f"plugins: [ragdoll]\nentities:\n  - name: guy\n    character: {{model: {ROOT}/assets/lowpoly_guy.glb}}"


@pytest.fixture(scope="module")
def run():
    """games/stumble.yaml in process for SECONDS: per frame the dumped ragdoll state and
    tracking error, the hips' height (the Dummy01 joint), the lowest joint, the clip, the
    limit error."""
    from engine.animation.character import Character
    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "stumble.yaml"))
    guy = app.world.names["guy"]
    ch = app.world.get(guy, Character)
    skin = [ch.asset.skeleton.keys[i] for i in ch.asset.skins[0].joints]   # the 22 joints, not the scene's nodes
    out = {k: [] for k in ("state", "tracking", "hips", "low", "limit", "clip", "t")}
    for _ in range(round(SECONDS * 60)):
        app.step()
        entity, metrics = {}, {}
        for d in app.plugins.call("dump_entity", app=app, entity=guy, name="guy"):
            entity.update(d or {})
        for d in app.plugins.call("dump_metrics", app=app):
            metrics.update(d or {})
        joints = {k: np.array(v).reshape(4, 4).T[:3, 3] for k, v in entity["joints"].items()}
        out["state"].append(entity["ragdoll"]["state"])
        out["tracking"].append(entity["ragdoll"]["tracking_error"])
        out["hips"].append(joints["Dummy01"][1])
        out["low"].append(min(joints[k][1] for k in skin))
        out["limit"].append(metrics["ragdoll_limit_error"])
        out["clip"].append(int(ch.playback.clip))
        out["t"].append(app.frame / 60)
    res = {k: np.array(v) for k, v in out.items()}
    res["walk"] = [c.name for c in ch.asset.clips].index("walk")
    return res


def _window(run, t0: float, t1: float) -> np.ndarray:
    return (run["t"] > t0) & (run["t"] <= t1)


def test_tracks_the_walk_within_3_cm_until_the_shove(run):
    before = _window(run, 0.0, SHOVE - 0.5 / 60)   # the frames before the one the shove lands in
    worst = run["tracking"][before].max()
    print(f"\n  stumble: tracking error before the shove {worst * 100:.2f} cm (target 3)")
    assert set(run["state"][before]) == {"powered"} and worst <= 0.03


def test_the_shove_staggers_him_and_he_recovers(run):
    """After the shove: never limp, hips above 0.75 m, the tracking error above 4 cm and
    back under 3 cm within 2.5 s (and staying there until the blow). (The peak was 6.5 cm
    while the motors were solved in a stage of their own; in one system with the feet's
    contacts the stance holds tighter: 4.5 cm.)"""
    after = _window(run, SHOVE, BLOW - 0.5 / 60)
    peak = run["tracking"][after].max()
    back = _window(run, SHOVE + 2.5, BLOW - 0.5 / 60)
    print(f"\n  stumble: after the shove peak {peak * 100:.1f} cm, lowest hips {run['hips'][after].min():.3f} m, "
          f"from 2.5 s on at most {run['tracking'][back].max() * 100:.2f} cm")
    assert set(run["state"][after]) == {"powered"}
    assert run["hips"][after].min() > 0.75
    assert peak > 0.04 and run["tracking"][back].max() < 0.03


def test_the_blow_floors_him(run):
    soon = _window(run, BLOW, BLOW + 0.5)
    limp = np.flatnonzero(soon & (run["state"] == "limp"))
    assert len(limp), "not limp within 0.5 s of the blow"
    down = _window(run, BLOW, BLOW + 3.0)
    print(f"\n  stumble: limp {run['t'][limp[0]] - BLOW:.3f} s after the blow, hips down to "
          f"{run['hips'][down].min():.3f} m")
    assert run["hips"][down].min() < 0.5


def test_he_gets_up_and_walks_on(run):
    """Limp, getting_up, animated, powered again in that order; up (hips above 0.85 m) and
    walking within 3 cm 7 s after the blow; the get-up done within 4 s of lying still."""
    after = _window(run, BLOW, SECONDS)
    seq = [s for k, s in enumerate(run["state"][after]) if k == 0 or s != run["state"][after][k - 1]]
    assert seq == ["limp", "getting_up", "animated", "powered"], seq
    end = _window(run, BLOW + 7.0, SECONDS)
    t = run["t"]
    up = t[np.flatnonzero(after & (run["state"] == "getting_up"))[0]]
    walking = t[np.flatnonzero(after & (run["state"] == "powered"))[0]]
    print(f"\n  stumble: get-up at {up:.2f} s, walking powered at {walking:.2f} s ({walking - up:.2f} s), "
          f"from {BLOW + 7:.0f} s hips {run['hips'][end].min():.3f} m, "
          f"tracking {run['tracking'][end].max() * 100:.2f} cm")
    assert walking - up <= 4.0
    assert run["hips"][end].min() > 0.85 and run["tracking"][end].max() <= 0.03
    assert set(run["clip"][end]) == {run["walk"]}


def test_limits_held_and_no_joint_below_the_floor(run):
    print(f"\n  stumble: largest limit violation {run['limit'].max():.4f} rad, lowest joint "
          f"{run['low'].min() * 100:.2f} cm")
    assert run["limit"].max() <= 0.02 and run["low"].min() > 0.0


def test_a_hit_on_a_bone_the_model_lacks_is_one_line_naming_the_near_ones(tmp_path):
    scene = (ROOT / "games" / "stumble.yaml").read_text().replace("Bone03, impulse: [50", "Bone3, impulse: [50")
    path = tmp_path / "bad.yaml"
    path.write_text(scene.replace("assets/", str(ROOT / "assets") + "/"))
    line = assert_one_line_error(engine("run", str(path), "--no-render", "--frames", "1"), "Bone3", "nearest")
    assert "Bone03" in line


@pytest.mark.parametrize("hit, needle", [("{t: -1, bone: Bone03, impulse: [1, 0, 0]}", "t must be"),
                                         ("{t: 1, bone: Bone03}", "hits[0]"),
                                         ("{t: 1, bone: Bone03, impulse: [1, 0]}", "impulse")])
def test_malformed_hits_are_one_line(tmp_path, hit, needle):
    path = tmp_path / "bad.yaml"
    path.write_text(f"{GUY}\n    ragdoll: {{mode: powered, hits: [{hit}]}}\n")
    assert_one_line_error(engine("run", str(path), "--no-render", "--frames", "1"), needle)


def test_an_unknown_mode_is_one_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(f"{GUY}\n    ragdoll: {{mode: floppy}}\n")
    assert_one_line_error(engine("run", str(path), "--no-render", "--frames", "1"), "mode must be one of")


def test_a_middle_click_on_the_chest_pushes_it_along_the_view_ray():
    """The window pixel where the chest capsule's centre projects, clicked with the middle
    button: that body (and no other first) gets `push` N s along the ray through it; a
    left click without CTRL pushes nothing."""
    from engine.core import camera as cam_math
    from engine.run.app import App
    from engine.run.input import Event

    app = App.load(str(ROOT / "games" / "stumble.yaml"))
    app.step()
    st = app.resources.ragdolls[0]
    ps = app.resources.physics
    chest = st.fit.bones.index("Bone03")
    k = int(st.index[chest])
    w, h = app.input.width, app.input.height
    p = cam_math.projection_matrix(app.camera, w, h) @ cam_math.view_matrix(app.camera) @ np.append(ps.bodies.x[k], 1)
    x, y = (p[0] / p[3] + 1) * w / 2, (p[1] / p[3] + 1) * h / 2
    app.deliver(Event(frame=app.frame, type="mouse_press", x=x, y=y, button="left"))
    assert st.pending == []
    app.deliver(Event(frame=app.frame, type="mouse_press", x=x, y=y, button="middle"))
    (body, impulse), = st.pending
    _, ray = cam_math.screen_to_ray(app.camera, x, y, w, h)
    assert body == chest and np.allclose(impulse, st.spec.push * ray)
    before = ps.bodies.v[k].copy()
    from plugins.ragdoll_modes import push

    push(ps, st, st.pending)
    assert np.allclose(ps.bodies.v[k] - before, impulse / st.fit.mass[chest])


def _fall_and_get_up(tmp_path, push: float) -> dict:
    """stumble.yaml with only a blow of `push` N s along Z at 0.5 s, run until he walks
    powered again: the get-up's face, its time to powered, the lowest skin joint and the
    hips during and after it."""
    from engine.animation.character import Character
    from engine.components import Transform
    from engine.run.app import App

    scene = (ROOT / "games" / "stumble.yaml").read_text()
    scene = scene.replace("[50.0, 0.0, 0.0]", "[0.0, 0.0, 0.0]").replace("t: 6.0", "t: 0.5")
    path = tmp_path / f"fall{push:g}.yaml"
    path.write_text(scene.replace("-95.0]", f"{push}]").replace("assets/", str(ROOT / "assets") + "/"))
    app = App.load(str(path))
    st = app.resources.ragdolls[0]
    guy = app.world.names["guy"]
    ch = app.world.get(guy, Character)
    skin = ch.asset.skins[0].joints
    seen, low, start = [], np.inf, None
    while app.frame < 9 * 60 and not (seen and seen[-1] == "powered" and "getting_up" in seen):
        app.step()
        if not seen or seen[-1] != st.state:
            seen.append(st.state)
        if st.state == "getting_up":
            start = app.frame if start is None else start
            low = min(low, float((app.world.get(guy, Transform).matrix() @ ch.world)[skin, 1, 3].min()))
    hips = (app.world.get(guy, Transform).matrix() @ ch.world)[ch.asset.skeleton.keys.index("Dummy01"), 1, 3]
    return {"seen": seen, "face": st.getup.face, "seconds": (app.frame - start) / 60, "low": low, "hips": hips}


def test_he_gets_up_from_lying_face_up_and_from_lying_face_down(tmp_path):
    """Blows from the front and from behind leave him lying one face up and one face
    down; from each he gets up through that side's key poses, no joint below the floor
    on the way, standing (hips above 0.85 m) and powered again within 4 s."""
    runs = [_fall_and_get_up(tmp_path, push) for push in (-95.0, 95.0)]
    for r in runs:
        print(f"\n  get-up face {r['face']}: {r['seconds']:.2f} s to powered, lowest joint {r['low'] * 100:.2f} cm, "
              f"hips {r['hips']:.3f} m")
        assert r["seen"][-3:] == ["getting_up", "animated", "powered"]
        assert r["seconds"] <= 4.0 and r["low"] > 0.0 and r["hips"] > 0.85
    assert {r["face"] for r in runs} == {"up", "down"}
