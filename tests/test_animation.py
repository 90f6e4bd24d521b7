"""Sampling, blending, local-to-world, palette and skinning against independent maths."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import skin_once
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.animation.blend import blend
from engine.animation.local_to_world import local_matrices, world_matrices, world_transforms
from engine.animation.playback import Playback, advance, evaluate, fade_weight, switch
from engine.animation.sampling import compile_clip, sample
from engine.assets.model import Channel, Clip, Skeleton
from engine.math import quat


def rand_quat(rng, n=None):
    q = rng.normal(size=(4,) if n is None else (n, 4))
    return quat.normalize(q)


def chain(n=3):
    return Skeleton(names=[f"j{i}" for i in range(n)], keys=[f"j{i}" for i in range(n)],
                    parents=np.arange(n) - 1, rest_t=np.tile([0.0, 1.0, 0.0], (n, 1)),
                    rest_r=np.tile([0.0, 0, 0, 1], (n, 1)), rest_s=np.ones((n, 3)),
                    file_index=np.arange(n))


def test_slerp_exact_at_ends_short_path_and_unit():
    rng = np.random.default_rng(0)
    a, b = rand_quat(rng, 50), rand_quat(rng, 50)
    assert np.array_equal(quat.slerp(a, b, 0.0), a)
    assert np.array_equal(quat.slerp(a, b, 1.0), b)
    mid = quat.slerp(a, b, 0.5)
    assert np.allclose(np.linalg.norm(mid, axis=1), 1)
    # short path: the midpoint is at most 90 degrees (half of 180) from each end
    assert np.all(np.abs(np.sum(mid * a, axis=1)) >= np.cos(np.pi / 4) - 1e-12)
    # equal angular steps: angle(a, mid) == angle(mid, b)
    d1 = np.abs(np.sum(a * mid, axis=1))
    d2 = np.abs(np.sum(mid * np.where(np.sum(a * b, axis=1, keepdims=True) < 0, -b, b), axis=1))
    assert np.allclose(d1, d2)


def test_slerp_matches_axis_angle():
    axis = np.array([0.3, -0.5, 0.8])
    a = quat.from_axis_angle(axis, 0.2)
    b = quat.from_axis_angle(axis, 1.4)
    for t in (0.1, 0.37, 0.9):
        assert np.allclose(quat.slerp(a, b, t), quat.from_axis_angle(axis, 0.2 + 1.2 * t))


def test_quat_matrix_round_trip_and_rotate():
    rng = np.random.default_rng(2)
    q = rand_quat(rng, 200)
    q = np.where(q[:, 3:] < 0, -q, q)
    back = quat.from_matrix(quat.to_matrix(q))
    back = np.where(back[:, 3:] < 0, -back, back)
    assert np.allclose(back, q, atol=1e-12)
    v = rng.normal(size=(200, 3))
    assert np.allclose(quat.rotate(q, v), np.einsum("nij,nj->ni", quat.to_matrix(q), v))


def one_channel_clip(path, interp, times, values):
    return compile_clip(Clip("c", [Channel(1, path, interp, np.asarray(times, float), np.asarray(values, float))]))


def test_linear_step_and_clamping():
    sk = chain()
    clip = one_channel_clip("translation", "LINEAR", [1.0, 2.0], [[0, 0, 0], [2, 4, 6]])
    T, _, _ = sample(clip, sk, [0.0, 1.25, 2.0, 5.0])
    assert np.allclose(T[1], [[0, 0, 0], [0.5, 1, 1.5], [2, 4, 6], [2, 4, 6]])
    assert np.allclose(T[0], [0, 1, 0])  # other joints keep the rest pose
    step = one_channel_clip("scale", "STEP", [0.0, 1.0, 2.0], [[1, 1, 1], [2, 2, 2], [3, 3, 3]])
    _, _, S = sample(step, sk, [0.0, 0.99, 1.0, 1.5, 2.0, 3.0])
    assert np.allclose(S[1, :, 0], [1, 1, 2, 2, 3, 3])
    T1, _, _ = sample(clip, sk, 1.25)  # a scalar time: no batch axis
    assert T1.shape == (3, 3) and np.allclose(T1[1], [0.5, 1, 1.5])


def test_cubicspline_hermite():
    sk = chain()
    # keys (in-tangent, value, out-tangent); dt = 2
    vals = [[[0, 0, 0], [0, 0, 0], [1, 0, 0]], [[3, 0, 0], [1, 0, 0], [0, 0, 0]]]
    clip = one_channel_clip("translation", "CUBICSPLINE", [0.0, 2.0], vals)
    for t in (0.0, 0.5, 1.0, 2.0):
        u, dt = t / 2, 2.0
        h = (2 * u**3 - 3 * u**2 + 1) * 0 + (u**3 - 2 * u**2 + u) * dt * 1 + (-2 * u**3 + 3 * u**2) * 1 \
            + (u**3 - u**2) * dt * 3
        T, _, _ = sample(clip, sk, t)
        assert T[1, 0] == pytest.approx(h)
    qa, qb = quat.from_axis_angle([0, 1, 0], 0.0), quat.from_axis_angle([0, 1, 0], 1.0)
    z = np.zeros(4)
    rot = one_channel_clip("rotation", "CUBICSPLINE", [0.0, 1.0], [[z, qa, z], [z, qb, z]])
    _, R, _ = sample(rot, sk, [0.0, 0.3, 1.0])
    assert np.allclose(np.linalg.norm(R[1], axis=1), 1)
    assert np.allclose(R[1, 0], qa) and np.allclose(R[1, 2], qb)


def test_rotation_keys_are_exact_at_key_times():
    sk = chain()
    rng = np.random.default_rng(3)
    keys = rand_quat(rng, 5)
    clip = one_channel_clip("rotation", "LINEAR", [0, 1, 2, 3, 4], keys)
    _, R, _ = sample(clip, sk, [0, 1, 2, 3, 4])
    # each key exactly, up to the sign that puts it on its neighbour's hemisphere (same rotation)
    sign = np.sign(np.sum(R[1] * keys, axis=1, keepdims=True))
    assert np.abs(R[1] - sign * keys).max() < 1e-15
    # and between keys, the slerp of the stored keys
    _, Rm, _ = sample(clip, sk, 1.3)
    assert np.allclose(Rm[1], quat.slerp(keys[1], keys[2], 0.3)) or np.allclose(
        Rm[1], -quat.slerp(keys[1], keys[2], 0.3))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(0.3, 3.0))
def test_qv_world_equals_matrix_product(seed, scale):
    rng = np.random.default_rng(seed)
    n = 6
    sk = Skeleton(names=[""] * n, keys=[str(i) for i in range(n)], parents=np.array([-1, 0, 1, 1, 3, 0]),
                  rest_t=rng.normal(size=(n, 3)), rest_r=rand_quat(rng, n), rest_s=np.full((n, 3), scale),
                  file_index=np.arange(n))
    T, R, S = sk.rest_t, sk.rest_r, sk.rest_s
    got = world_matrices(sk, T, R, S)
    local = local_matrices(T, R, S)
    for i in range(n):
        m, j = np.eye(4), i
        while j >= 0:
            m = local[j] @ m
            j = sk.parents[j]
        assert np.allclose(got[i], m)
    # non-uniform scale takes the matrix path and is still the plain product
    S2 = S.copy()
    S2[1] = [1.0, 2.0, 0.5]
    got2 = world_matrices(sk, T, R, S2)
    local2 = local_matrices(T, R, S2)
    assert np.allclose(got2[4], local2[0] @ local2[1] @ local2[3] @ local2[4])
    wt, wq = world_transforms(sk, T, R, S)  # against the QV composition, parent by parent
    for i in range(n):
        q, v, j = np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(3), i
        while j >= 0:  # (q1, v1, s1) o (q2, v2, s2) = (q1 q2, v1 + s1 q1 v2, s1 s2), from the leaf up
            q, v, j = quat.mul(R[j], q), T[j] + scale * quat.rotate(R[j], v), sk.parents[j]
        assert np.allclose(wt[i], v) and abs(abs(np.dot(wq[i], q)) - 1.0) < 1e-9
    # a batch of 40 equals 40 single evaluations
    Tb = T[:, None] + rng.normal(size=(n, 40, 3))
    Rb = quat.normalize(R[:, None] + 0.3 * rng.normal(size=(n, 40, 4)))
    Sb = np.repeat(S[:, None], 40, axis=1)
    batch = world_matrices(sk, Tb, Rb, Sb)
    for b in (0, 17, 39):
        assert np.allclose(batch[:, b], world_matrices(sk, Tb[:, b], Rb[:, b], Sb[:, b]))
    # over frames, each node's world quaternions keep to one hemisphere, the same rotations
    _, wqb = world_transforms(sk, Tb, Rb, Sb)
    assert (np.sum(wqb[:, 1:] * wqb[:, :-1], axis=-1) >= 0).all()
    basis = batch[..., :3, :3]
    assert np.allclose(quat.to_matrix(wqb), basis / np.linalg.norm(basis, axis=-2, keepdims=True))


def test_skinning_job_writes_into_the_callers_buffer_and_checks_once():
    from engine.animation import dqs
    from engine.animation.skinning import output, prepare, skin

    rng = np.random.default_rng(5)
    pal = np.tile(np.eye(4), (3, 1, 1))
    pal[:, :3, 3] = rng.normal(size=(3, 3))
    pos, joints = rng.normal(size=(20, 3)), rng.integers(0, 3, size=(20, 2))
    w = np.full((20, 2), 0.5)
    mesh = prepare(pos, joints, w)
    out = output(mesh)
    for method in ("linear", "dqs"):   # translations only: both give pos + the mean offset
        out[:] = np.nan
        assert dqs.skin(method, pal, mesh, out) is out
        assert np.allclose(out, pos + 0.5 * (pal[joints[:, 0], :3, 3] + pal[joints[:, 1], :3, 3]))
    with pytest.raises(ValueError, match="palette"):
        skin(pal[:2], mesh, out)                              # a joint the palette lacks
    with pytest.raises(ValueError, match="output"):
        skin(pal, mesh, np.empty((20, 3), np.float32))        # the wrong precision
    with pytest.raises(ValueError, match="output"):
        dqs.skin("dqs", pal, mesh, np.empty((19, 3)))
    with pytest.raises(ValueError, match="must be"):
        prepare(pos, joints[:19], w[:19])


def test_skinning_matches_a_per_vertex_loop():
    rng = np.random.default_rng(4)
    J, V = 7, 50
    pal = np.tile(np.eye(4), (J, 1, 1))
    pal[:, :3, :3] = quat.to_matrix(rand_quat(rng, J)) * rng.uniform(0.5, 2, size=(J, 1, 1))
    pal[:, :3, 3] = rng.normal(size=(J, 3))
    pos = rng.normal(size=(V, 3))
    joints = rng.integers(0, J, size=(V, 4))
    w = rng.uniform(size=(V, 4))
    w /= w.sum(1, keepdims=True)
    got = skin_once(pal, pos, joints, w)
    for v in range(V):
        m = sum(w[v, k] * pal[joints[v, k]] for k in range(4))
        assert np.allclose(got[v], (m @ np.append(pos[v], 1))[:3])


def test_blend_and_crossfade():
    sk = chain()
    a = one_channel_clip("rotation", "LINEAR", [0, 1], [quat.from_axis_angle([0, 0, 1], 0.0)] * 2)
    b = one_channel_clip("rotation", "LINEAR", [0, 1], [quat.from_axis_angle([0, 0, 1], 1.0)] * 2)
    pa, pb = sample(a, sk, 0.5), sample(b, sk, 0.5)
    mid = blend(pa, pb, 0.5)
    assert np.allclose(mid[1][1], quat.from_axis_angle([0, 0, 1], 0.5))
    play = Playback(clip=0)
    switch(play, 1, fade=0.5)
    clips = [a, b]
    assert np.allclose(evaluate(play, clips, sk)[1], pa[1])
    for _ in range(15):
        advance(play, 1 / 60, clips)
    w = fade_weight(play)
    assert 0 < w < 1
    angle = 2 * np.arctan2(evaluate(play, clips, sk)[1][1, 2], evaluate(play, clips, sk)[1][1, 3])
    assert angle == pytest.approx(w, abs=1e-9)
    for _ in range(30):
        advance(play, 1 / 60, clips)
    assert play.fade_from is None
    assert np.allclose(evaluate(play, clips, sk)[1], pb[1])


def test_float32_crowd_matches_float64():
    from helpers import ROOT

    from engine.animation.palette import palette
    from engine.assets import load_model

    model = load_model(ROOT / "assets" / "lowpoly_guy.glb")
    sk, skin = model.skeleton, model.skins[0]
    times = np.linspace(0, 1, 64)
    p64 = palette(world_matrices(sk, *sample(compile_clip(model.clip("walk")), sk, times)), skin)
    pose32 = sample(compile_clip(model.clip("walk"), np.float32), sk, times)
    p32 = palette(world_matrices(sk, *pose32, out=np.empty((len(sk.parents), 64, 4, 4), np.float32)), skin)
    assert pose32[1].dtype == p32.dtype == np.float32
    assert np.abs(p32 - p64).max() < 1e-5
