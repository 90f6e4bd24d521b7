"""`engine pose` against three.js on the Khronos samples in ../shared/conformance/:
every joint matrix and skinned position within 1e-5 of the model's size (1e-3 for
SimpleSkin, whose keyframe quaternions are not unit length), at every listed time."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import engine

MODELS = {"SimpleSkin": ("SimpleSkin.gltf", 1e-3), "RiggedSimple": ("RiggedSimple.glb", 1e-5),
          "RiggedFigure": ("RiggedFigure.glb", 1e-5), "CesiumMan": ("CesiumMan.glb", 1e-5)}


@pytest.mark.parametrize("loop", [False, True], ids=["clamp", "repeat"])
@pytest.mark.parametrize("name", list(MODELS))
def test_pose_matches_threejs(conformance, tmp_path, name, loop):
    file, tol = MODELS[name]
    expected = json.loads((conformance / "expected" / f"{name}{'.repeat' if loop else ''}.json").read_text())
    out = tmp_path / "pose.json"
    args = ["pose", str(conformance / "gltf" / file), "--clip", expected["clip"],
            "--times", ",".join(repr(t) for t in expected["times"]), "--json", str(out)]
    proc = engine(*args, *(["--loop"] if loop else []))
    assert proc.returncode == 0, proc.stderr
    got = json.loads(out.read_text())
    assert got["clip"] == expected["clip"]
    assert got["duration"] == pytest.approx(expected["clip_duration"])
    allpos = np.concatenate([np.array(m["positions"]) for f in expected["frames"] for m in f["meshes"]])
    size = float(np.ptp(allpos, axis=0).max())
    assert len(got["frames"]) == len(expected["frames"])
    for fe, fg in zip(expected["frames"], got["frames"], strict=True):
        assert set(fe["joints"]) <= set(fg["joints"])
        for key, m in fe["joints"].items():
            err = np.abs(np.array(m) - np.array(fg["joints"][key])).max()
            assert err <= tol * size, (fe["t"], key, err)
        assert [m["name"] for m in fe["meshes"]] == [m["name"] for m in fg["meshes"]]
        for me, mg in zip(fe["meshes"], fg["meshes"], strict=True):
            err = np.abs(np.array(me["positions"]) - np.array(mg["positions"])).max()
            assert err <= tol * size, (fe["t"], me["name"], err)


def test_rest_pose_without_clip(conformance, tmp_path):
    expected = json.loads((conformance / "expected" / "CesiumMan.json").read_text())
    out = tmp_path / "rest.json"
    assert engine("pose", str(conformance / "gltf" / "CesiumMan.glb"), "--json", str(out)).returncode == 0
    got = json.loads(out.read_text())
    assert got["clip"] is None
    for key, m in expected["rest"]["joints"].items():
        assert np.abs(np.array(m) - got["frames"][0]["joints"][key]).max() < 1e-5


def test_fox_loads_and_inspects(conformance):
    proc = engine("inspect", str(conformance / "gltf" / "Fox.glb"))
    assert proc.returncode == 0, proc.stderr
    assert "2: Run: 1.1583 s, 21 channels" in proc.stdout
    assert "fox1: 1728 vertices, 576 triangles, skin 0" in proc.stdout
