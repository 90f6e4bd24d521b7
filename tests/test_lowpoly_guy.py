"""The generated Low Poly Guy: DESIGN's skeleton, a deterministic file, sane weights, an
identity rest palette, and a walk whose planted foot moves at exactly the walk speed."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import ROOT

from content.lowpoly_guy import build
from engine.animation.local_to_world import world_matrices
from engine.animation.palette import palette
from engine.animation.sampling import compile_clip, rest_pose, sample
from engine.assets import load_model
from engine.assets.gltf_write import to_glb

GLB = ROOT / "assets" / "lowpoly_guy.glb"
HIERARCHY = {
    "Dummy01": None, "Bone01": "Dummy01", "Bone02": "Bone01", "Bone03": "Bone02", "Bone04": "Bone03",
    "Bone05": "Bone04", "Bone06": "Bone03", "Bone07": "Bone06", "Bone08": "Bone07", "Bone09": "Bone08",
    "Bone10": "Bone03", "Bone11": "Bone10", "Bone12": "Bone11", "Bone13": "Bone12", "Bone14": "Dummy01",
    "Bone15": "Bone14", "Bone16": "Bone15", "Bone17": "Bone16", "Bone18": "Dummy01", "Bone19": "Bone18",
    "Bone20": "Bone19", "Bone21": "Bone20",
}


@pytest.fixture(scope="module")
def guy():
    return load_model(GLB)


def test_committed_file_is_what_the_generator_writes():
    assert to_glb(build(), generator="content.lowpoly_guy") == GLB.read_bytes()


def test_skeleton_matches_design(guy):
    sk = guy.skeleton
    joints = [sk.names[j] for j in guy.skins[0].joints]
    assert sorted(joints) == sorted(HIERARCHY)
    for name, parent in HIERARCHY.items():
        p = sk.parents[sk.index(name)]
        assert (sk.names[p] if p >= 0 else None) == parent, name
    world = world_matrices(sk, *rest_pose(sk))
    hand = world[sk.index("Bone09"), :3, 3]
    assert np.allclose(hand, [-0.31, 0.93, 0.03])  # the right side is at -X
    assert np.allclose(world[sk.index("Bone13"), :3, 3], [0.31, 0.93, 0.03])


def test_rest_palette_is_identity(guy):
    sk = guy.skeleton
    pal = palette(world_matrices(sk, *rest_pose(sk)), guy.skins[0])
    assert pal.shape == (22, 4, 4)
    assert np.abs(pal - np.eye(4)).max() < 1e-6


def test_mesh_weights_and_size(guy):
    allpos = np.concatenate([p.positions for p in guy.primitives])
    assert allpos[:, 1].min() == pytest.approx(0.0, abs=0.005)   # soles on the floor
    assert allpos[:, 1].max() == pytest.approx(1.80, abs=0.01)   # 1.8 m tall
    for p in guy.primitives:
        assert p.joints.shape[1] == 4 and np.allclose(p.weights.sum(1), 1)
        assert np.count_nonzero(p.weights, axis=1).max() <= 4
    blended = np.concatenate([np.count_nonzero(p.weights, axis=1) for p in guy.primitives])
    assert np.mean(blended > 1) > 0.1  # smooth weights across the joints


def test_clips_and_stride(guy):
    names = [c.name for c in guy.clips]
    assert names == ["idle", "walk", "wave", "run"]
    walk = guy.clip("walk")
    assert walk.extras["stride_length"] == pytest.approx(1.0) and walk.duration == pytest.approx(1.0)


def test_walk_planted_foot_moves_back_at_walk_speed(guy):
    sk = guy.skeleton
    walk = guy.clip("walk")
    speed = walk.extras["stride_length"] / walk.duration
    t = np.linspace(0, walk.duration, 601)
    world = world_matrices(sk, *sample(compile_clip(walk), sk, t))
    for foot in ("Bone16", "Bone20"):
        p = world[sk.index(foot), :, :3, 3]
        low = p[:, 1] < p[:, 1].min() + 0.005
        v = np.gradient(p[:, 2], t)
        planted = low & np.roll(low, 1) & np.roll(low, -1)
        assert planted.mean() > 0.4
        # while planted, the ankle moves backwards at the walk speed (so a root moving
        # forwards at that speed leaves it still)
        assert np.abs(v[planted] + speed).mean() < 0.02 * speed
