"""Root motion (engine/animation/root_motion.py): the guy playing the retargeted
synthetic walk with `root_motion: true` travels the clip's root path loop after loop at
an even pace, with his root over the entity; without it he stays put. A clip turning at
a known rate turns (and moves) the entity by the analytic angle (and arc), loop after
loop; the retargeted CMU walk walks its path, turns included."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import engine

from engine.animation.character import Character
from engine.assets import character_models as ch_mod

SCENE = "games/mocap.yaml"


def _run(tmp_path, on: bool, seconds: float = 5.0):
    out = tmp_path / f"rm{on}.jsonl"
    proc = engine("run", SCENE, "--no-render", "--seconds", str(seconds), "--set",
                  f"entities.guy.character.root_motion={str(on).lower()}", "--dump-state", str(out))
    assert proc.returncode == 0, proc.stderr
    return [json.loads(line)["entities"]["guy"] for line in out.read_text().splitlines()]


@pytest.fixture(scope="module")
def stride():
    """The clip's root travel per loop (last key minus first) and its length."""
    from pathlib import Path

    ch = Character(model="assets/lowpoly_guy.glb", clips={"mocap_walk": {"from": "assets/mocap/synthetic_walk.bvh"}})
    ch_mod.attach(ch, Path("assets/lowpoly_guy.glb"), SCENE, pose=False)
    clip = ch.asset.clip("mocap_walk")
    tr = next(c for c in clip.channels if c.path == "translation" and ch.asset.skeleton.parents[c.node] < 0)
    return tr.values[-1] - tr.values[0], clip.duration


def test_root_motion_travels_the_clip_path_loop_after_loop(tmp_path, stride):
    travel, duration = stride
    rows = _run(tmp_path, True)
    pos = np.array([r["position"] for r in rows])
    t = np.arange(1, len(rows) + 1) / 60
    want = pos[0] + np.outer(t - t[0], [travel[0], 0.0, travel[2]]) / duration
    assert np.abs(pos - want).max() < 0.02 * np.linalg.norm(travel)   # 2.5 loops, no drift back
    steps = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    assert steps.max() < 1.5 * np.median(steps)                       # no jump where a loop ends
    hips = np.array([np.array(r["joints"]["Dummy01"]).reshape(4, 4).T[:3, 3] for r in rows])
    assert np.abs(hips[:, [0, 2]] - pos[:, [0, 2]]).max() < 1e-9      # the skeleton over the entity
    assert pos[-1, 2] - pos[0, 2] > 2.0 * travel[2]


def test_without_root_motion_the_entity_stays(tmp_path):
    rows = _run(tmp_path, False, 3.0)
    pos = np.array([r["position"] for r in rows])
    assert np.abs(pos - pos[0]).max() == 0.0
    hips_z = np.array([np.array(r["joints"]["Dummy01"]).reshape(4, 4).T[2, 3] for r in rows])
    assert np.diff(hips_z).min() < -0.5   # the capture snaps back at each loop


def test_cmu_walk_retargeted_travels_loop_after_loop(conformance, tmp_path):
    """CMU 131_02 (start, walk, stop) retargeted onto the guy: over two and a half loops
    the entity follows the clip's root path, each loop starting where the last ended, the
    hips within 0.3 m of it."""
    from pathlib import Path

    bvh = conformance / "bvh" / "131_02.bvh"
    guy = Path(__file__).resolve().parents[1] / "assets" / "lowpoly_guy.glb"
    scene = tmp_path / "cmu.yaml"
    character = f"{{model: {guy}, clips: {{cmu: {{from: {bvh}}}}}, clip: cmu, root_motion: true}}"
    scene.write_text(f"name: cmu\nentities:\n  - name: guy\n    transform: {{position: [0, 0, 0]}}\n"
                     f"    character: {character}\n")
    out = tmp_path / "dump.jsonl"
    proc = engine("run", str(scene), "--no-render", "--seconds", "26", "--dump-state", str(out), timeout=600)
    assert proc.returncode == 0, proc.stderr
    rows = [json.loads(line)["entities"]["guy"] for line in out.read_text().splitlines()]
    ch = Character(model=str(guy), clips={"cmu": {"from": str(bvh)}})
    ch_mod.attach(ch, guy, str(scene), pose=False)
    clip = ch.asset.clip("cmu")
    hip = ch.asset.skeleton.index("Dummy01")
    assert ch.asset.skeleton.parents[hip] < 0   # its local pose is its model-space pose
    tr = next(c for c in clip.channels if c.path == "translation" and c.node == hip)
    rot = next(c for c in clip.channels if c.path == "rotation" and c.node == hip)
    heading = 2 * np.arctan2(rot.values[:, 1], rot.values[:, 3])     # the hips' twist about +y
    turn = heading[-1] - heading[0]                                    # per loop
    t = np.arange(1, len(rows) + 1) / 60
    loops, local = np.divmod(t, clip.duration)
    rel = np.stack([np.interp(local, tr.times, tr.values[:, k] - tr.values[0, k]) for k in (0, 2)], axis=1)
    end = tr.values[-1, [0, 2]] - tr.values[0, [0, 2]]
    starts, path = np.zeros((int(loops.max()) + 1, 2)), np.zeros_like(rel)

    def turned(v, a):   # (x, z) turned by a about +y
        return np.stack([np.cos(a) * v[..., 0] + np.sin(a) * v[..., 1], -np.sin(a) * v[..., 0] + np.cos(a) * v[..., 1]],
                        axis=-1)

    for k in range(1, len(starts)):   # each loop starts where, and facing the way, the last one ended
        starts[k] = starts[k - 1] + turned(end, (k - 1) * turn)
    for k in range(len(starts)):
        sel = loops == k
        path[sel] = starts[k] + turned(rel[sel], k * turn)
    path -= path[0] - np.array(rows[0]["position"])[[0, 2]]
    pos = np.array([r["position"] for r in rows])[:, [0, 2]]
    hips = np.array([np.array(r["joints"]["Dummy01"]).reshape(4, 4).T[[0, 2], 3] for r in rows])
    assert loops.max() >= 2 and abs(turn) > 0.2   # it turns by 17 degrees a loop
    assert np.linalg.norm(pos - path, axis=1).max() < 0.3
    assert np.linalg.norm(hips - path, axis=1).max() < 0.3
    assert np.linalg.norm(pos[-1]) > 3.0   # it went somewhere


def test_a_turning_clip_turns_the_entity_by_the_analytic_angle():
    """A root walking at 1.2 m/s along its heading while it turns at 0.5 rad/s, played with
    root motion for three loops of 2 s: the entity turns by 0.5 t and follows the circle
    of radius 2.4 m that motion draws, across the loops' ends; the root stays over it."""
    from pathlib import Path

    from engine.animation import root_motion as rm
    from engine.animation.clip import Channel, Clip
    from engine.animation.playback import Playback
    from engine.animation.sampling import compile_clip, sample
    from engine.components import Transform
    from engine.math import quat

    ch = Character(model="assets/lowpoly_guy.glb")
    ch_mod.attach(ch, Path("assets/lowpoly_guy.glb"), SCENE, pose=False)
    sk = ch.asset.skeleton
    hip = sk.index("Dummy01")
    w, v, duration = 0.5, 1.2, 2.0
    keys = np.linspace(0.0, duration, 241)
    a = w * keys
    y0 = float(sk.rest_t[hip, 1])
    radius = v / w
    trans = np.stack([radius * (1 - np.cos(a)), np.full_like(a, y0), radius * np.sin(a)], axis=1)
    rots = quat.mul(np.stack([np.zeros_like(a), np.sin(a / 2), np.zeros_like(a), np.cos(a / 2)], axis=1),
                    np.broadcast_to(sk.rest_r[hip], (len(a), 4)))
    clip = compile_clip(Clip("turn", [Channel(hip, "translation", "LINEAR", keys, trans),
                                      Channel(hip, "rotation", "LINEAR", keys, rots)]))
    track = rm.root_track(ch.asset, [clip])
    assert track.node == hip
    state, pb, tr = rm.RootState(), Playback(0, 0.0), Transform()
    dt = 1 / 60
    T, R, S = sample(clip, sk, 0.0)
    rm.step(track, state, pb, [duration], T[hip], R[hip], tr)   # at load: the state from the first pose
    for _ in range(int(3 * duration / dt)):
        pb.time += dt
        T, R, S = sample(clip, sk, pb.time % duration)
        rm.step(track, state, pb, [duration], T[hip], R[hip], tr)
        t = pb.time
        heading = 2 * np.arctan2(tr.rotation[1], tr.rotation[3])
        assert np.angle(np.exp(1j * (heading - w * t))) == pytest.approx(0.0, abs=1e-3)
        want = [radius * (1 - np.cos(w * t)), 0.0, radius * np.sin(w * t)]
        assert np.linalg.norm(tr.position - np.array(want)) < 2e-3 * radius
        assert np.abs(T[hip, [0, 2]]).max() < 1e-9                        # the root over the entity
        model_yaw = rm.yaw(track.parent_q, R[hip]) - rm.yaw(track.parent_q, sk.rest_r[hip])
        assert abs(np.angle(np.exp(1j * model_yaw))) < 1e-6                 # ... facing its way
    assert pb.time == pytest.approx(6.0) and w * pb.time == pytest.approx(3.0)
