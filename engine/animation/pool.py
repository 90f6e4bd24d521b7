"""Character pools: every character of one model in one set of arrays, posed together.

A pool holds one model, its clips compiled once, and its members' poses joint-major,
(joints, members, 3 / 4 / 3), as `sampling` lays out batches. Each fixed step it
advances every clock, samples each clip once for all the members playing it (and the
clips they fade out of, blended), and after the `edit_pose` hooks builds the world
transforms and palettes of all members at once, component-major
(`world_affine_soa`, `palette_soa`). A member's `Character` reads and writes its column
through views, so code written for one character still works on a pooled one. A pool
of one member runs the single-character reference path (`character.update_pose`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from engine.animation.character import Character, pose_matrices, update_pose
from engine.animation.local_to_world import affine_to_matrices
from engine.animation.palette import palette_soa
from engine.animation.pool_playback import PlaybackView, PoolPlayback, local_times
from engine.animation.sampling import _SLOT, CompiledClip, rest_pose, sample_track


class Pool:
    """The characters sharing model `path`: members in entity order, their clocks
    (`playback`, arrays) and pose (`T`, `R`, `S`); `world` (N, B, 4, 4) and `palettes`
    (one (J, B, 4, 4) per skin) are built when first read after a step. `resources`
    holds what a renderer made for the pool (released with it)."""

    def __init__(self, path: str, members: list[tuple[int, Character]]) -> None:
        first = members[0][1]
        self.path, self.asset, self.clips = path, first.asset, first.compiled
        self.skeleton = first.asset.skeleton
        self.levels = self.skeleton.levels()
        self.entities = np.array([e for e, _ in members], dtype=np.int64)
        self.characters = [ch for _, ch in members]
        n = len(members)
        pb = self.playback = PoolPlayback(n)
        for i, ch in enumerate(self.characters):
            own = ch.playback
            pb.clip[i], pb.time[i], pb.speed[i], pb.loop[i] = own.clip, own.time, own.speed, own.loop
            pb.paused[i], pb.rest[i] = own.paused, own.rest
            ch.pool, ch.index, ch.playback = self, i, PlaybackView(pb, i)
        self.dtype = np.dtype(first.precision)
        self.T, self.R, self.S = rest_pose(self.skeleton, n, self.dtype.type)
        sk = self.skeleton
        self._rest = (sk.rest_t, sk.rest_r, sk.rest_s)
        cover = _coverage(self.clips, len(sk.parents))
        some = cover.any(axis=0)
        self._never = [(k, np.flatnonzero(~some[k])) for k in range(3) if not some[k].all()]
        # per clip: the nodes other clips animate and it does not (reset for its members)
        self._others = [[(k, np.flatnonzero(some[k] & ~c[k])) for k in range(3) if (some[k] & ~c[k]).any()]
                        for c in cover]
        self._columns = np.arange(n, dtype=np.int64)
        self._nodes = np.arange(len(self.skeleton.parents), dtype=np.int64)
        self._before = None   # scratch pose of the clips faded out of (more than one member)
        self._order = np.concatenate(self.levels).astype(np.int64)   # parents before children
        self.resources: dict[str, Any] = {}
        self.foot_locks: list[tuple[int, int, Any]] = []   # (member, entity, FootLock)
        self.blend: Any = None   # a pool_blend.PoolBlend: its members blend clips instead
        self._rot = self._tra = self._world = self._palettes = None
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
        if self.count == 1:  # the single-character reference path, into column 0
            update_pose(self.characters[0])
            return
        from engine.animation import pool_kernels as kern

        pb, clips = self.playback, self.clips
        active = ~pb.rest if clips else np.zeros(self.count, dtype=bool)
        dest = (self.T, self.R, self.S)
        ids, counts = np.unique(pb.clip[active], return_counts=True)
        for rank, c in enumerate(ids[np.argsort(-counts, kind="stable")]):
            idx = np.flatnonzero(active & (pb.clip == c))
            clip = clips[c]
            if rank == 0 and 4 * len(idx) > 3 * self.count:
                # the clip most members play: sampled for all (no gather of their times); the
                # members playing other clips are overwritten next
                self._sample_into(c, local_times(pb.time, clip.duration, pb.loop), self._columns, dest)
            else:
                self._sample_into(c, local_times(pb.time[idx], clip.duration, pb.loop[idx]), idx, dest)
            fading = pb.fade_from[idx]
            for old in np.unique(fading[fading >= 0]):
                members = idx[fading == old]
                self._fade_from(int(old), members)
        for slot, nodes in self._never:  # nodes no clip animates: rest (an edit may have moved them)
            kern.fill_rest(nodes, self._rest[slot], self._columns, dest[slot])
        still = np.flatnonzero(~active)
        if len(still):
            for d, r in zip(dest, self._rest, strict=True):
                kern.fill_rest(self._nodes, r, still, d)

    def _fade_from(self, old: int, members: np.ndarray) -> None:
        """Blend `members` (posed by their clip) from clip `old` at their fade-out times,
        by their fade weights, as `playback.evaluate` does for one character."""
        from engine.animation import pool_kernels as kern

        pb = self.playback
        if self._before is None:
            self._before = rest_pose(self.skeleton, self.count, self.dtype.type)
        for d, r in zip(self._before, self._rest, strict=True):
            kern.fill_rest(self._nodes, r, members, d)
        times = local_times(pb.fade_from_time[members], self.clips[old].duration, pb.loop[members])
        self._sample_into(old, times, members, self._before)
        weights = pb.fade_weight(members)
        for k, (before, after) in enumerate(zip(self._before, (self.T, self.R, self.S), strict=True)):
            kern.blend_into(before, after, members, weights, k == 1)

    def _sample_into(self, c: int, times: np.ndarray, cols: np.ndarray, dest: tuple) -> None:
        """Sample clip `c` at `times` straight into the columns `cols` of pose `dest` (the
        pool's, or a scratch pose): each track's values, and the rest pose where it has
        none but other clips do. LINEAR tracks are written by the compiled loop (no
        temporaries), the others by numpy."""
        from engine.animation import pool_kernels as kern

        for tr in self.clips[c].tracks:
            out = dest[_SLOT[tr.path]]
            if tr.interpolation == "LINEAR" and len(tr.times) > 1:
                rotation = tr.path == "rotation"
                kern.sample_linear(tr.times, tr.values, tr.theta if rotation else tr.values,
                                   tr.inv_sin if rotation else tr.values, tr.nodes, rotation, times, cols, out)
            else:
                out[tr.nodes[:, None], cols] = sample_track(tr, times)
        for slot, nodes in self._others[c]:
            kern.fill_rest(nodes, self._rest[slot], cols, dest[slot])

    def finish(self) -> None:
        """Local pose -> world transforms -> palettes, for every member (after edits)."""
        self._world = self._palettes = None
        if self.count == 1:  # as finish_pose
            world, palettes = pose_matrices(self.asset, *self.pose_of(0), self.levels)
            self._world, self._palettes = world[:, None], [p[:, None] for p in palettes]
            return
        from engine.animation import pool_kernels

        if self._rot is None:  # written in place each step (joint_positions is valid until the next)
            nodes = len(self.skeleton.parents)
            self._rot = np.empty((3, 3, nodes, self.count), dtype=self.dtype)
            self._tra = np.empty((3, nodes, self.count), dtype=self.dtype)
        pool_kernels.world_affine(self._order, self.skeleton.parents, self.T, self.R, self.S, self._rot, self._tra)

    @property
    def world(self) -> np.ndarray:
        """(N, B, 4, 4) model-space matrices of every node of every member."""
        if self._world is None:
            self._world = affine_to_matrices(self._rot, self._tra)
        return self._world

    @property
    def palettes(self) -> list[np.ndarray]:
        """One (J, B, 4, 4) skin-matrix palette per skin, every member."""
        if self._palettes is None:
            self._palettes = [affine_to_matrices(*palette_soa(self._rot, self._tra, skin))
                              for skin in self.asset.skins]
        return self._palettes

    def joint_positions(self) -> np.ndarray:
        """(B, N, 3) model-space positions of every node of every member."""
        if self._world is not None:
            return self._world[..., :3, 3].transpose(1, 0, 2)
        return self._tra.transpose(2, 1, 0)

    def palette_rows(self, skin: int) -> np.ndarray:
        """Skin `skin`'s matrices of every member as (B, J, 3, 4) float32: the top three
        rows of each affine, the layout the instanced vertex shader reads."""
        if self._palettes is not None or self._rot is None:
            return np.ascontiguousarray(self.palettes[skin][..., :3, :].transpose(1, 0, 2, 3), dtype=np.float32)
        rot, tra = palette_soa(self._rot, self._tra, self.asset.skins[skin])
        out = np.empty((rot.shape[3], rot.shape[2], 3, 4), dtype=np.float32)
        out[..., :3] = rot.transpose(3, 2, 0, 1)
        out[..., 3] = tra.transpose(2, 1, 0)
        return out

    def release(self) -> None:
        """Free what renderers made for this pool (GPU buffers, textures)."""
        for res in self.resources.values():
            res.release()
        self.resources.clear()




def _coverage(clips: list[CompiledClip], n: int) -> np.ndarray:
    """(clips, 3, n) bool: which nodes each clip animates, per path (T, R, S)."""
    out = np.zeros((len(clips), 3, n), dtype=bool)
    for c, clip in enumerate(clips):
        for tr in clip.tracks:
            out[c, _SLOT[tr.path], tr.nodes] = True
    return out
