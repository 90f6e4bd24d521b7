"""Root motion (engine/animation/root_motion.py): the guy playing the retargeted
synthetic walk with `root_motion: true` travels the clip's root path loop after loop at
an even pace, with his root over the entity; without it he stays put."""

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
    tr = next(c for c in clip.channels if c.path == "translation" and c.node == ch.asset.skeleton.index("Dummy01"))
    t = np.arange(1, len(rows) + 1) / 60
    loops, local = np.divmod(t, clip.duration)
    path = np.stack([np.interp(local, tr.times, tr.values[:, k]) for k in (0, 2)], axis=1)
    path += loops[:, None] * (tr.values[-1, [0, 2]] - tr.values[0, [0, 2]])
    path -= path[0] - np.array(rows[0]["position"])[[0, 2]]
    pos = np.array([r["position"] for r in rows])[:, [0, 2]]
    hips = np.array([np.array(r["joints"]["Dummy01"]).reshape(4, 4).T[[0, 2], 3] for r in rows])
    assert loops.max() >= 2
    assert np.linalg.norm(pos - path, axis=1).max() < 0.3
    assert np.linalg.norm(hips - path, axis=1).max() < 0.3
    assert np.linalg.norm(pos[-1]) > 3.0   # it went somewhere
