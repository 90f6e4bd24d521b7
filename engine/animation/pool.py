"""Character pools: every character of one model in one set of arrays, posed together.

A pool holds one model, its clips compiled once, and its members' poses joint-major,
(joints, members, 3 / 4 / 3), as `sampling` lays out batches. Each fixed step it
advances every clock, samples each clip once for all the members playing it (and the
clips they fade out of, blended), and after the `edit_pose` hooks builds the world
matrices and palettes of all members at once, every job a compiled loop writing into the
pool's own arrays (pool_kernels.py). A member's `Character` reads and writes its column
through views, so code written for one character still works on a pooled one. A single
character is a pool of one on the same loops (only its bookkeeping is scalar)."""

from __future__ import annotations

from typing import Any

import numpy as np

from engine.animation.character import Character
from engine.animation.mixer import animated
from engine.animation.pool_playback import PlaybackView, PoolPlayback
from engine.animation.sampling import pack, rest_pose
from engine.core.resources import Resources


class Pool:
    """The characters sharing model `path`: members in entity order, their clocks
    (`playback`, arrays) and pose (`T`, `R`, `S`); `world` (N, B, 4, 4) and `palettes`
    (one (J, B, 4, 4) per skin) are built when first read after a step. `resources`
    holds what a renderer made for the pool (released with it)."""

    def __init__(self, path: str, members: list[tuple[int, Character]]) -> None:
        first = members[0][1]
        self.path, self.asset, self.clips = path, first.asset, first.compiled
        self.skeleton = first.asset.skeleton
        self.entities = np.array([e for e, _ in members], dtype=np.int64)
        self.characters = [ch for _, ch in members]
        n = len(members)
        self._one = n == 1
        pb = self.playback = PoolPlayback(n)
        for i, ch in enumerate(self.characters):
            own = ch.playback
            pb.clip[i], pb.time[i], pb.speed[i], pb.loop[i] = own.clip, own.time, own.speed, own.loop
            pb.paused[i], pb.rest[i] = own.paused, own.rest
            ch.pool, ch.index, ch.playback = self, i, PlaybackView(pb, i)
        from engine.animation import pool_kernels  # numba: only where there are characters

        self._kern = pool_kernels
        self.dtype = np.dtype(first.precision)
        self.T, self.R, self.S = rest_pose(self.skeleton, n, self.dtype.type)
        sk = self.skeleton
        self._rest = (sk.rest_t, sk.rest_r, sk.rest_s)
        cover = np.array([animated(c, len(sk.parents)) for c in self.clips], dtype=bool).reshape(-1, 3,
                                                                                               len(sk.parents))
        some = cover.any(axis=0)
        never = [(k, np.flatnonzero(~some[k])) for k in range(3) if not some[k].all()]
        # per clip: its tracks, and the rest pose for the nodes it does not animate (those
        # other clips animate, and those no clip does: an edit may have moved them)
        self._packed = [pack(clip.tracks, self._rest, never + [(k, np.flatnonzero(some[k] & ~c[k]))
                                                               for k in range(3) if (some[k] & ~c[k]).any()])
                        for clip, c in zip(self.clips, cover, strict=True)]
        self._columns = np.arange(n, dtype=np.int64)
        self._nodes = np.arange(len(self.skeleton.parents), dtype=np.int64)
        self._before = None   # scratch pose of the clips faded out of
        self._order = self.skeleton.order()
        self._parents = self.skeleton.parents
        self.resources = Resources()   # what renderers and jobs made for this pool, one per type
        self.foot_locks: list[tuple[int, int, Any]] = []   # (member, entity, FootLock)
        self.blend: Any = None   # a pool_blend.PoolBlend: its members blend clips instead
        self._world = np.empty((len(sk.parents), n, 4, 4), dtype=self.dtype)
        self._palettes = [np.empty((len(s.joints), n, 4, 4), dtype=self.dtype) for s in self.asset.skins]
        self._palettes_current = False
        # each skin's joints and inverse binds as the palette loop reads them (checked once)
        self._skins = [(np.ascontiguousarray(s.joints, dtype=np.int64), np.ascontiguousarray(s.inverse_bind,
                                                                                            dtype=np.float64), out)
                       for s, out in zip(self.asset.skins, self._palettes, strict=True)]
        self.sample()
        self.finish()

    @property
    def count(self) -> int:
        return len(self.characters)

    def pose_of(self, i: int):
        """Member i's local pose (T, R, S) as views of the pool's arrays (edit in place)."""
        return self.T[:, i], self.R[:, i], self.S[:, i]

    def animate(self, dt: float) -> None:
        """Advance every clock by dt and sample the new pose (the `animate` stage)."""
        self.playback.advance(dt)
        self.sample()

    def sample(self) -> None:
        """Every member's local pose from its clip (and the clip it fades out of)."""
        if self.blend is not None:  # engine/animation/pool_blend.py
            self.blend.sample(self)
            return
        pb, clips, dest = self.playback, self.clips, (self.T, self.R, self.S)
        if self._one and pb.fade_from[0] < 0:   # one member: scalar bookkeeping
            if pb.rest[0] or not clips:
                for d, r in zip(dest, self._rest, strict=True):
                    self._kern.fill_rest(self._nodes, r, self._columns, d)
            else:
                self._sample_into(pb.clip[0], pb.time, self._columns, dest)
            return
        active = ~pb.rest if clips else np.zeros(self.count, dtype=bool)
        ids, counts = np.unique(pb.clip[active], return_counts=True)
        for rank, c in enumerate(ids[np.argsort(-counts, kind="stable")]):
            idx = np.flatnonzero(active & (pb.clip == c))
            if rank == 0 and 4 * len(idx) > 3 * self.count:
                # the clip most members play: sampled for all (no gather of their times); the
                # members playing other clips are overwritten next
                self._sample_into(c, pb.time, self._columns, dest)
            else:
                self._sample_into(c, pb.time, idx, dest)
            fading = pb.fade_from[idx]
            for old in np.unique(fading[fading >= 0]):
                self._fade_from(int(old), idx[fading == old])
        still = np.flatnonzero(~active)
        if len(still):
            for d, r in zip(dest, self._rest, strict=True):
                self._kern.fill_rest(self._nodes, r, still, d)

    def _fade_from(self, old: int, members: np.ndarray) -> None:
        """Blend `members` (posed by their clip) from clip `old` at their fade-out times,
        by their fade weights, as `playback.evaluate` does for one character."""
        pb = self.playback
        if self._before is None:
            self._before = rest_pose(self.skeleton, self.count, self.dtype.type)
        self._sample_into(old, pb.fade_from_time, members, self._before)   # every node: the clip's or rest
        weights = pb.fade_weight(members)
        for k, (before, after) in enumerate(zip(self._before, (self.T, self.R, self.S), strict=True)):
            self._kern.blend_into(before, after, members, weights, k == 1)

    def _sample_into(self, c: int, clocks: np.ndarray, cols: np.ndarray, dest: tuple) -> None:
        """Sample clip `c` straight into the columns `cols` of pose `dest` (the pool's, or a
        scratch pose) at the members' `clocks` (wrapped where they loop), with the rest pose
        where it has no track."""
        packed = self._packed[c]
        self._kern.sample_clip(packed.meta, packed.nodes, packed.data, self.clips[c].duration, clocks,
                         self.playback.loop, cols, *dest)

    def finish(self) -> None:
        """Local pose -> world matrices, for every member (after edits); the palettes
        follow when first read."""
        self._palettes_current = False
        self._kern.world_matrices(self._order, self._parents, self.T, self.R, self.S, self._world)

    @property
    def world(self) -> np.ndarray:
        """(N, B, 4, 4) model-space matrices of every node of every member (the pool's
        array: valid until the next step)."""
        return self._world

    @property
    def palettes(self) -> list[np.ndarray]:
        """One (J, B, 4, 4) skin-matrix palette per skin, every member (the pool's arrays)."""
        if not self._palettes_current:
            for joints, inverse_bind, out in self._skins:
                self._kern.palette(self._world, joints, inverse_bind, out)
            self._palettes_current = True
        return self._palettes

    def joint_positions(self) -> np.ndarray:
        """(B, N, 3) model-space positions of every node of every member."""
        return self._world[..., :3, 3].transpose(1, 0, 2)

    def palette_rows(self, skin: int) -> np.ndarray:
        """Skin `skin`'s matrices of every member as (B, J, 3, 4) float32: the top three
        rows of each affine, the layout the instanced vertex shader reads."""
        joints, inverse_bind, palette = self._skins[skin]
        if self._palettes_current:   # drawn one by one too this frame: made already
            return palette[..., :3, :].transpose(1, 0, 2, 3).astype(np.float32)
        out = np.empty((self.count, len(joints), 3, 4), dtype=np.float32)
        self._kern.palette(self._world, joints, inverse_bind, out.transpose(1, 0, 2, 3))
        return out

    def release(self) -> None:
        """Free what renderers made for this pool (GPU buffers, textures)."""
        for res in self.resources.values():
            res.release()
        self.resources.clear()


class Pools(list):
    """The app's character pools, one per model as played: a resource
    (`app.resources[Pools]`, `.pools`)."""

    resource_name = "pools"

