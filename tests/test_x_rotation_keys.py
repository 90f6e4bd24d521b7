""".x rotation keys (AnimationKey type 0): stored conjugated, as the files' own data show.

Checked three ways: a committed file whose key turns 90 degrees about +Y ends where the
analytic rotation says; every sample clip that starts at the bind pose reproduces the rest
pose at its first key; and each sample clip rewritten as matrix keys (type 4) by a converter
written out here poses as the quaternion-key original does."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from engine.animation.local_to_world import local_matrices, world_matrices
from engine.animation.sampling import compile_clip, rest_pose, sample
from engine.assets import load_model

DATA = Path(__file__).resolve().parent / "data"
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def world_pose(model, clip_name: str | None, times) -> np.ndarray:
    """(N, B, 4, 4) world matrices of every node at clip-local times (rest pose for None)."""
    sk = model.skeleton
    if clip_name is None:
        T, R, S = rest_pose(sk, len(times))
    else:
        T, R, S = sample(compile_clip(model.clip(clip_name)), sk, np.asarray(times, dtype=float))
    return world_matrices(sk, T, R, S)


def test_known_rotation_key_ends_where_the_analytic_turn_says():
    """Root turns by D3DXMatrixRotationY(pi/2) in the file's left-handed frame: +X goes to
    the file's -Z, which is our +Z once Z is mirrored; halfway it has turned 45 degrees."""
    model = load_model(DATA / "turn_y.x")
    arm = model.skeleton.index("Arm")
    for clip in ("TurnKeys", "TurnMatrix"):
        world = world_pose(model, clip, [0.0, 0.5, 1.0])
        h = np.sqrt(0.5)
        assert np.allclose(world[arm, 0, :3, 3], [1.0, 0.0, 0.0], atol=1e-12)
        assert np.allclose(world[arm, 1, :3, 3], [h, 0.0, h], atol=1e-9), clip
        assert np.allclose(world[arm, 2, :3, 3], [0.0, 0.0, 1.0], atol=1e-9), clip
        # the clip ends in the rest pose of the frame that holds the same turn as a matrix
        turned = world_pose(model, None, [0.0])[model.skeleton.index("TurnedArm"), 0]
        assert np.allclose(world[arm, 2], turned, atol=1e-9), clip


# Sample clips whose first key is the bind pose (the Wuson files' other clips are not).
BIND_CLIPS = [("Testwuson.X", "Wuson_Bind"), ("BCN_Epileptic.X", "Epileptisch"), ("anim_test.x", "cylinder_test")]


def _scale(world: np.ndarray) -> float:
    """The model's size: the spread of its node origins (for a translation tolerance)."""
    return float(np.ptp(world[..., :3, 3].reshape(-1, 3), axis=0).max())


@pytest.mark.parametrize(("name", "clip"), BIND_CLIPS)
def test_clip_starting_at_bind_reproduces_the_rest_pose(conformance, name, clip):
    """The files print keys and matrices with six decimals (rounding 5e-7 a number), so each
    joint's local matrix agrees to about 1.3e-6 and the errors add up along a chain: the
    world matrices to 5e-6 at the Epileptic's depth. Read with the wrong sign, they miss by
    more than 0.5."""
    model = load_model(conformance / "x" / name)
    start = min(float(ch.times[0]) for ch in model.clip(clip).channels)
    sk = model.skeleton
    T, R, S = sample(compile_clip(model.clip(clip)), sk, np.array([start]))
    local = local_matrices(T, R, S)[:, 0]
    local_rest = local_matrices(*rest_pose(sk, 1))[:, 0]
    assert np.abs(local - local_rest)[:, :3, :3].max() < 2e-6
    posed = world_matrices(sk, T, R, S)[:, 0]
    rest = world_pose(model, None, [0.0])[:, 0]
    size = _scale(rest)
    assert np.abs(posed[:, :3, :3] - rest[:, :3, :3]).max() < 1e-5
    assert np.abs(posed[:, :3, 3] - rest[:, :3, 3]).max() < 2e-6 * size


# ---------------------------------------------------------------------------------------
# An independent converter: every Animation's rotation / scale / position keys become one
# matrix key (type 4) per key time, the row-vector matrix S * R * T of that time, where R is
# the transpose of D3DXMatrixRotationQuaternion of the key's (w, x, y, z).


def d3dx_matrix_rotation_quaternion(w: float, x: float, y: float, z: float) -> np.ndarray:
    """D3DXMatrixRotationQuaternion as documented (row vectors), 3x3."""
    return np.array([
        [1 - 2 * y * y - 2 * z * z, 2 * x * y + 2 * z * w, 2 * x * z - 2 * y * w],
        [2 * x * y - 2 * z * w, 1 - 2 * x * x - 2 * z * z, 2 * y * z + 2 * x * w],
        [2 * x * z + 2 * y * w, 2 * y * z - 2 * x * w, 1 - 2 * x * x - 2 * y * y],
    ])


def _slerp(a: np.ndarray, b: np.ndarray, u: float) -> np.ndarray:
    if np.dot(a, b) < 0:
        b = -b
    theta = np.arccos(np.clip(np.dot(a, b), -1.0, 1.0))
    if theta < 1e-9:
        return a + (b - a) * u
    return (np.sin((1 - u) * theta) * a + np.sin(u * theta) * b) / np.sin(theta)


def _at(times: list[float], values: list[np.ndarray], t: float, rotation: bool) -> np.ndarray:
    """A key track at time t: clamped at the ends, lerp (slerp for rotations) between."""
    if t <= times[0]:
        return values[0]
    if t >= times[-1]:
        return values[-1]
    i = int(np.searchsorted(times, t, side="right")) - 1
    u = (t - times[i]) / (times[i + 1] - times[i])
    if rotation:
        q = _slerp(values[i], values[i + 1], u)
        return q / np.linalg.norm(q)
    return values[i] + (values[i + 1] - values[i]) * u


def _parse_key(body: str) -> tuple[int, list[float], list[np.ndarray]]:
    nums = [float(v) for v in NUMBER.findall(body)]
    ktype, count, k = int(nums[0]), int(nums[1]), 2
    times, values = [], []
    for _ in range(count):
        t, n = nums[k], int(nums[k + 1])
        times.append(t)
        values.append(np.array(nums[k + 2:k + 2 + n]))
        k += 2 + n
    return ktype, times, values


def _block_end(text: str, open_brace: int) -> int:
    depth = 0
    for i in range(open_brace, len(text)):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        if depth == 0:
            return i
    raise AssertionError("unbalanced braces")


def _frame_rest(text: str, frame: str) -> tuple[np.ndarray, np.ndarray]:
    """(translation, scale) of a frame's FrameTransformMatrix, row-vector layout."""
    m = re.search(r"Frame\s+" + re.escape(frame) + r"\s*\{\s*FrameTransformMatrix\s*\w*\s*\{([^}]*)\}", text)
    rows = np.array([float(v) for v in NUMBER.findall(m.group(1))]).reshape(4, 4)
    return rows[3, :3], np.linalg.norm(rows[:3, :3], axis=1)


def to_matrix_keys(text: str) -> str:
    """The same .x text with every Animation's keys replaced by matrix keys."""
    out, pos = [], 0
    for m in re.finditer(r"\bAnimation\b(?!Set|Key|Options)[^{]*\{", text):
        if m.start() < pos:
            continue
        end = _block_end(text, m.end() - 1)
        block = text[m.start():end + 1]
        ref = re.search(r"\{\s*([^{}\s<>]+)\s*\}", block)
        if ref is None:
            continue  # the template declaration
        target = ref.group(1)
        keys = {}
        for km in re.finditer(r"AnimationKey\s*\w*\s*\{([^{}]*)\}", block):
            ktype, times, values = _parse_key(km.group(1))
            if ktype == 0:  # six printed decimals leave keys off unit length by ~1e-6
                values = [q / np.linalg.norm(q) for q in values]
            keys[ktype] = (times, values)
        if 0 not in keys:
            continue  # already matrix keys
        rest_t, rest_s = _frame_rest(text, target) if len(keys) < 3 else (None, None)
        all_times = sorted({t for times, _ in keys.values() for t in times})
        lines = []
        for t in all_times:
            w, x, y, z = _at(*keys[0], t, rotation=True)
            s = _at(*keys[1], t, rotation=False) if 1 in keys else rest_s
            tr = _at(*keys[2], t, rotation=False) if 2 in keys else rest_t
            rot = d3dx_matrix_rotation_quaternion(w, x, y, z).T
            mat = np.diag([*s, 1.0]) @ np.block([[rot, np.zeros((3, 1))], [np.zeros((1, 3)), 1.0]])
            mat = mat @ np.block([[np.eye(3), np.zeros((3, 1))], [tr[None, :], 1.0]])
            lines.append(f"{t:.6f};16;" + ",".join(f"{v:.12g}" for v in mat.ravel()) + ";;")
        key = "AnimationKey { 4; " + f"{len(lines)}; " + ",\n".join(lines) + "; }"
        first = re.search(r"AnimationKey\s*\w*\s*\{", block)
        stripped = re.sub(r"AnimationKey\s*\w*\s*\{[^{}]*\}", "", block)
        stripped = stripped[:first.start()] + key + stripped[first.start():]
        out.append(text[pos:m.start()] + stripped)
        pos = end + 1
    out.append(text[pos:])
    return "".join(out)


@pytest.mark.parametrize("name", ["Testwuson.X", "BCN_Epileptic.X", "anim_test.x"])
def test_matrix_key_rewrite_poses_the_same(conformance, tmp_path, name):
    src = conformance / "x" / name
    raw = src.read_bytes()
    text = raw[16:].decode("latin-1")
    converted = tmp_path / name
    converted.write_bytes(raw[:16] + to_matrix_keys(text).encode("latin-1"))
    bodies = re.findall(r"AnimationKey\s*\w*\s*\{([^{}<]*)\}", to_matrix_keys(text))  # no template
    types = [int(NUMBER.findall(b)[0]) for b in bodies]
    assert types and set(types) == {4}
    a, b = load_model(src), load_model(converted)
    for clip in a.clips:
        times = np.linspace(0.0, clip.duration, 20)
        wa, wb = world_pose(a, clip.name, times), world_pose(b, clip.name, times)
        size = _scale(wa)
        assert np.abs(wa[..., :3, :3] - wb[..., :3, :3]).max() < 1e-6, clip.name
        assert np.abs(wa[..., :3, 3] - wb[..., :3, 3]).max() < 1e-6 * size, clip.name
