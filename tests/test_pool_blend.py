"""Blending in pools (engine/animation/pool_blend.py on the compiled kernels) against a
numpy reference of three.js's mixing rules (tests/blend_oracle.py) member by member: normal clips with
per-member weights (sums above and below 1), an override layer on an arm, additive
clips, each member at its own clip times."""

from __future__ import annotations

import numpy as np
import pytest
from blend_oracle import BlendInput, mix

from engine.animation.additive import make_additive
from engine.animation.character import Character
from engine.animation.mixer import animated, subtree_mask
from engine.animation.pool import Pool
from engine.animation.pool_blend import BlendSlot, PoolBlend
from engine.animation.sampling import rest_pose, sample
from engine.assets import character_models as ch_mod

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
GUY = ROOT / "assets/lowpoly_guy.glb"
B = 6
RNG = np.random.default_rng(7)


def _pool(precision: str = "float64") -> Pool:
    members = []
    for i in range(B):
        ch = Character(model=str(GUY), clip="walk", precision=precision)
        ch_mod.attach(ch, GUY)
        members.append((i, ch))
    return Pool(str(GUY), members)


def _slots(pool, arm_root: int) -> list[BlendSlot]:
    idle, walk, wave = (pool.characters[0].clip_index(n) for n in ("idle", "walk", "wave"))
    w = RNG.uniform(0, 1, (4, B))
    w[0, 0] = w[1, 0] = 0.0    # member 0: nothing normal (rest, then the layer and additive)
    w[1, 1] = 0.0              # member 1: walk alone, below 1
    w[:2, 2] = [0.9, 0.8]      # member 2: above 1
    t = RNG.uniform(0, 3, (4, B))
    return [BlendSlot(walk, w[0], times=t[0] % 1.0), BlendSlot(idle, w[1], times=t[1]),
            BlendSlot(wave, w[2], "override", [arm_root], times=t[2] % 2.5),
            BlendSlot(wave, w[3], "additive", times=t[3] % 2.5)]


def _reference(pool, slots, member: int):
    sk = pool.skeleton
    inputs = []
    for s in slots:
        c = pool.clips[s.clip]
        c = make_additive(c) if s.mode == "additive" else c
        mask = subtree_mask(sk, s.roots) if s.mode == "override" else None
        inputs.append(BlendInput(sample(c, sk, float(s.times[member])), float(s.weights[member]),
                                 animated(c, len(sk)), s.mode, mask))
    return mix(inputs, rest_pose(sk), rest_pose(sk))


@pytest.mark.parametrize("precision,tol", [("float64", 1e-9), ("float32", 2e-6)])
def test_pool_blend_matches_the_mixing_job(precision, tol):
    pool = _pool(precision)
    arm = pool.skeleton.index("Bone06")
    slots = _slots(pool, arm)
    pool.blend = PoolBlend(pool, slots)
    for _ in range(2):   # twice: the scratch sums are reset between blends
        pool.sample()
    for m in range(B):
        want = _reference(pool, slots, m)
        for got, exp in zip(pool.pose_of(m), want, strict=True):
            if exp.shape[-1] == 4:   # q and -q are one rotation
                got = got * np.where(np.sum(got * exp, axis=-1, keepdims=True) < 0, -1.0, 1.0)
            assert np.abs(got - exp).max() < tol, m


def test_pool_blend_follows_the_members_clocks():
    pool = _pool()
    walk = pool.characters[0].clip_index("walk")
    pool.blend = PoolBlend(pool, [BlendSlot(walk, np.ones(B))])
    pool.playback.time[:] = np.linspace(0.0, 1.9, B)
    pool.animate(0.05)
    for m in range(B):
        want = sample(pool.clips[walk], pool.skeleton, (pool.playback.time[m]) % 1.0)
        assert np.allclose(pool.pose_of(m)[1], want[1])


def test_bad_blend_mode_is_refused():
    pool = _pool()
    with pytest.raises(ValueError, match="blend mode"):
        PoolBlend(pool, [BlendSlot(0, np.ones(B), "multiply")])
