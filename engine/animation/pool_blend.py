"""The blending job (three.js's AnimationMixer rules, engine/animation/mixer.py): every
member of a pool posed by the same blend of clips, each member with its own weights (and
times), on the compiled kernels (engine/animation/blend_kernels.py) straight into the
pool's arrays. It is the one implementation: a single character is a pool of one, and
`engine pose` blends its times as the members of a batch (`blend_batch`).

Usage (a crowd walking and running by speed)::

    pool.blend = PoolBlend(pool, [BlendSlot(walk, w_walk), BlendSlot(run, 1 - w_walk)])
    ...                       # each step: set slot.weights (and slot.times), then
    pool.animate(dt)          # the members' clocks advance; the blend is sampled

Slots are blended in order: normal ones accumulate (a weight sum below 1 filled from the
rest pose), override ones replace the subtree below their `roots` by their weight,
additive ones (the clip's difference from its first frame) are added last. A slot's
`times` are clip-local seconds per member, or None: the members' own clocks wrapped (or
clamped) to the clip's length."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from engine.animation.additive import make_additive
from engine.animation.mixer import MODES, animated, subtree_mask
from engine.animation.pool_playback import local_times
from engine.animation.sampling import SLOT, CompiledClip, rest_pose
from engine.animation.skeleton import Skeleton
from engine.animation.track_sample import sample_track


@dataclass
class BlendSlot:
    """One clip of a pool's blend: its index, per-member weights (B,), mode, the subtree
    roots of an override layer, per-member clip-local times (None: the members' clocks)."""

    clip: int
    weights: np.ndarray
    mode: str = "normal"
    roots: list[int] = field(default_factory=list)
    times: np.ndarray | None = None


class PoolBlend:
    """A pool's blend: its slots, their compiled clips (additive ones made relative),
    which nodes each drives per path, and scratch arrays sized for the pool."""

    def __init__(self, pool, slots: list[BlendSlot]) -> None:
        n, b = len(pool.skeleton), pool.count
        self.slots = slots
        self.clips: list[CompiledClip] = []
        self.nodes: list[list[np.ndarray]] = []
        for s in slots:
            if s.mode not in MODES:
                raise ValueError(f"blend mode should be one of {', '.join(MODES)}, got {s.mode!r}")
            clip = pool.clips[s.clip]
            clip = make_additive(clip) if s.mode == "additive" else clip
            self.clips.append(clip)
            if s.mode == "override":
                mask = np.flatnonzero(subtree_mask(pool.skeleton, s.roots)).astype(np.int64)
                self.nodes.append([mask, mask, mask])
            else:
                self.nodes.append([np.flatnonzero(a).astype(np.int64) for a in animated(clip, n)])
        dt = pool.dtype
        self.scratch = (np.zeros((n, b, 3), dt), np.zeros((n, b, 4), dt), np.zeros((n, b, 3), dt))
        self.cum = np.zeros((3, n, b))
        self.delta = (np.zeros((n, b, 3)), np.zeros((n, b, 4)), np.zeros((n, b, 3)))
        self.delta[1][..., 3] = 1.0
        self.cols = np.arange(b, dtype=np.int64)

    def sample(self, pool) -> None:
        """The blend of every member into the pool's pose (called by `Pool.sample`)."""
        from engine.animation import blend_kernels as bk
        from engine.animation import pool_kernels as pk

        pb, cols, dest = pool.playback, self.cols, (pool.T, pool.R, pool.S)
        rest = (pool.skeleton.rest_t, pool.skeleton.rest_r, pool.skeleton.rest_s)
        order = [m for mode in MODES for m in range(len(self.slots)) if self.slots[m].mode == mode]
        filled = adds = False
        for i in order + [-1]:
            mode = self.slots[i].mode if i >= 0 else "end"
            if mode != "normal" and not filled:   # after the last normal slot
                for k in range(3):
                    bk.fill_from_rest(dest[k], self.cum[k], rest[k], cols, k == 1)
                filled = True
            if i < 0:
                break
            slot, clip = self.slots[i], self.clips[i]
            w = np.ascontiguousarray(np.broadcast_to(slot.weights, (pool.count,)), dtype=np.float64)
            times = slot.times if slot.times is not None else local_times(pb.time, clip.duration, pb.loop)
            times = np.asarray(times, dtype=np.float64)
            if mode == "normal":   # sampled and accumulated in one pass where it can
                self._accumulate(clip, times, w, dest)
                continue
            if mode == "override":
                for k in range(3):
                    pk.fill_rest(self.nodes[i][k], rest[k], cols, self.scratch[k])
            _sample_tracks(clip, times, cols, self.scratch)
            for k in range(3):
                nodes, rot = self.nodes[i][k], k == 1
                if mode == "override":
                    bk.override(self.scratch[k], nodes, cols, w, dest[k], rot)
                else:
                    bk.add_delta(self.scratch[k], nodes, cols, w, self.delta[k], rot)
                    adds = True
        if adds:
            for k in range(3):
                bk.apply_delta(dest[k], self.delta[k], cols, k == 1)


    def _accumulate(self, clip: CompiledClip, times: np.ndarray, w: np.ndarray, dest: tuple) -> None:
        """A normal slot's tracks, each sampled and accumulated into dest by weight."""
        from engine.animation import blend_kernels as bk

        cols = self.cols
        for tr in clip.tracks:
            k = SLOT[tr.path]
            rot = k == 1
            if tr.interpolation == "LINEAR" and len(tr.times) > 1:
                bk.accumulate_linear(tr.times, tr.values, tr.theta if rot else tr.values,
                                     tr.inv_sin if rot else tr.values, tr.nodes, rot, times, cols, w, dest[k],
                                     self.cum[k])
            else:
                self.scratch[k][tr.nodes[:, None], cols] = sample_track(tr, times)
                bk.accumulate(self.scratch[k], tr.nodes, cols, w, dest[k], self.cum[k], rot)


def _sample_tracks(clip: CompiledClip, times: np.ndarray, cols: np.ndarray, dest: tuple) -> None:
    """Every track of `clip` at the members' clip-local times into dest's columns, by the
    compiled sampler of packed clips (no wrapping: the times are local already)."""
    from engine.animation import pool_kernels as pk

    p = clip.packed
    local = np.zeros(int(cols.max()) + 1 if cols.size else 0)
    local[cols] = times
    pk.sample_clip(p.meta, p.nodes, p.data, clip.duration, local, np.zeros(local.shape, dtype=np.bool_), cols,
                   *dest)


@dataclass
class PoseBatch:
    """B local poses of one skeleton, (N, B, dim) each, with the compiled clips the slots
    index: what PoolBlend needs of a pool, for blends outside one (`engine pose`)."""

    skeleton: Skeleton
    clips: list[CompiledClip]
    T: np.ndarray
    R: np.ndarray
    S: np.ndarray
    playback: Any = None

    @property
    def count(self) -> int:
        return self.T.shape[1]

    @property
    def dtype(self) -> np.dtype:
        return self.T.dtype


def blend_batch(skeleton: Skeleton, clips: list[CompiledClip], slots: list[BlendSlot], count: int,
                dtype=np.float64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T, R, S), (N, count, dim) each: the blend of `slots` (every slot with `times`), one
    column per batch entry, on the pools' kernels."""
    batch = PoseBatch(skeleton, clips, *rest_pose(skeleton, count, dtype))
    PoolBlend(batch, slots).sample(batch)
    return batch.T, batch.R, batch.S
