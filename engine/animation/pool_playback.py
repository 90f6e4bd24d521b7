"""Playback clocks of a whole pool as arrays (one entry per member), advanced in one go,
and a per-member view with `Playback`'s attributes so single-character code (the character keys,
`switch`, `sync_walk`) edits the pool's arrays in place."""

from __future__ import annotations

import numpy as np


class PoolPlayback:
    """The `Playback` fields of B members, as (B,) arrays; `fade_from` -1 is no fade and
    `rest` holds the rest pose (a character with clip '')."""

    def __init__(self, count: int) -> None:
        self.clip = np.zeros(count, dtype=np.int64)
        self.time = np.zeros(count)
        self.speed = np.ones(count)
        self.loop = np.ones(count, dtype=bool)
        self.paused = np.zeros(count, dtype=bool)
        self.rest = np.zeros(count, dtype=bool)
        self.fade_from = np.full(count, -1, dtype=np.int64)
        self.fade_from_time = np.zeros(count)
        self.fade_elapsed = np.zeros(count)
        self.fade_duration = np.zeros(count)

    def advance(self, dt: float) -> None:
        """`playback.advance` for every member: the same float operations, vectorised
        (one member: as Python floats, cheaper than array calls on one element)."""
        if len(self.time) == 1:
            self._advance_one(dt)
            return
        run = ~self.paused
        step = dt * self.speed
        self.time = np.where(run, self.time + step, self.time)
        fading = run & (self.fade_from >= 0)
        if fading.any():
            self.fade_from_time = np.where(fading, self.fade_from_time + step, self.fade_from_time)
            self.fade_elapsed = np.where(fading, self.fade_elapsed + dt, self.fade_elapsed)
            self.fade_from[fading & (self.fade_elapsed >= self.fade_duration)] = -1

    def _advance_one(self, dt: float) -> None:
        if self.paused[0]:
            return
        step = dt * float(self.speed[0])
        self.time[0] = float(self.time[0]) + step
        if self.fade_from[0] >= 0:
            self.fade_from_time[0] = float(self.fade_from_time[0]) + step
            elapsed = self.fade_elapsed[0] = float(self.fade_elapsed[0]) + dt
            if elapsed >= self.fade_duration[0]:
                self.fade_from[0] = -1

    def fade_weight(self, members: np.ndarray) -> np.ndarray:
        """`playback.fade_weight` of the given fading members (smoothstep)."""
        dur = self.fade_duration[members]
        x = np.minimum(1.0, self.fade_elapsed[members] / np.where(dur > 0, dur, 1.0))
        return np.where(dur > 0, x * x * (3 - 2 * x), 1.0)


def local_times(time: np.ndarray, duration: float, loop: np.ndarray) -> np.ndarray:
    """`playback.local_time` over arrays: wrapped where looping, else clamped (blend slots
    read their clips' local times from the members' clocks)."""
    if duration <= 0:
        return np.zeros_like(time)
    return np.where(loop, np.mod(time, duration), np.minimum(np.maximum(time, 0.0), duration))


def _field(name: str, cast):
    def get(self):
        return cast(getattr(self._pb, name)[self._i])

    def put(self, value) -> None:
        getattr(self._pb, name)[self._i] = value

    return property(get, put)


class PlaybackView:
    """Member i's clock in a PoolPlayback, read and written like a `Playback`."""

    __slots__ = ("_pb", "_i")

    def __init__(self, pb: PoolPlayback, i: int) -> None:
        self._pb, self._i = pb, i

    clip = _field("clip", int)
    time = _field("time", float)
    speed = _field("speed", float)
    loop = _field("loop", bool)
    paused = _field("paused", bool)
    rest = _field("rest", bool)
    fade_from_time = _field("fade_from_time", float)
    fade_elapsed = _field("fade_elapsed", float)
    fade_duration = _field("fade_duration", float)

    @property
    def fade_from(self) -> int | None:
        k = int(self._pb.fade_from[self._i])
        return None if k < 0 else k

    @fade_from.setter
    def fade_from(self, value: int | None) -> None:
        self._pb.fade_from[self._i] = -1 if value is None else value


def switch_members(pb: PoolPlayback, members: np.ndarray, clip: int, fade: float, restart: bool) -> None:
    """`playback.switch` for the given members at once."""
    pb.rest[members] = False
    m = members[pb.clip[members] != clip]
    if len(m) == 0:
        return
    if fade > 0:
        pb.fade_from[m], pb.fade_from_time[m] = pb.clip[m], pb.time[m]
        pb.fade_elapsed[m], pb.fade_duration[m] = 0.0, fade
    pb.clip[m] = clip
    if restart:
        pb.time[m] = 0.0


def sync_walk_members(pb: PoolPlayback, members: np.ndarray, speed: np.ndarray, walk: int, idle: int,
                      unit_speed: float | np.ndarray, stop_speed: float, fade: float = 0.3) -> None:
    """`locomotion.sync_walk` for many members: the walk clock runs at speed / stride
    speed (`unit_speed`, one for all or one per member: a run blend's, RunBlend.unit_speeds),
    and a member that has stopped fades to idle (and back when it starts)."""
    clip = pb.clip[members]
    walking = speed >= stop_speed
    switch_members(pb, members[walking & (clip != walk)], walk, fade, restart=False)
    on_walk = ~walking & (clip == walk)
    rate = speed / unit_speed
    follow = walking | (on_walk & (speed > 0))
    pb.speed[members[follow]] = rate[follow]
    stop = members[on_walk & (speed <= 0)]
    switch_members(pb, stop, idle, fade, restart=True)
    pb.speed[stop] = 1.0
