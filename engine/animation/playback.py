"""Clip playback: a clock per character that loops or clamps, runs at a speed, pauses,
and cross-fades from one clip to the next over a short time (blend of local poses)."""

from __future__ import annotations

from dataclasses import dataclass

from engine.animation.blend import blend
from engine.animation.sampling import CompiledClip, sample
from engine.animation.skeleton import Skeleton


@dataclass
class Playback:
    """Which clip plays, where in it, how fast; plus the clip it fades out of."""

    clip: int = 0
    time: float = 0.0
    speed: float = 1.0
    loop: bool = True
    paused: bool = False
    rest: bool = False              # hold the rest pose (a character with clip '')
    fade_from: int | None = None
    fade_from_time: float = 0.0
    fade_elapsed: float = 0.0
    fade_duration: float = 0.0


def local_time(time: float, duration: float, loop: bool) -> float:
    """Clip-local time: wrapped when looping, else clamped to [0, duration]."""
    if duration <= 0:
        return 0.0
    if loop:
        return time % duration
    return min(max(time, 0.0), duration)


def advance(pb: Playback, dt: float, clips: list[CompiledClip]) -> None:
    """Move the clocks on by dt seconds of scene time (times the speed)."""
    if pb.paused:
        return
    step = dt * pb.speed
    pb.time += step
    if pb.fade_from is not None:
        pb.fade_from_time += step
        pb.fade_elapsed += dt
        if pb.fade_elapsed >= pb.fade_duration:
            pb.fade_from = None


def switch(pb: Playback, clip: int, fade: float = 0.25, restart: bool = True) -> None:
    """Start `clip`, fading out of the current one over `fade` seconds."""
    pb.rest = False  # (a fade out of the rest pose fades out of the clip it would play)
    if clip == pb.clip:
        return
    if fade > 0:
        pb.fade_from, pb.fade_from_time = pb.clip, pb.time
        pb.fade_elapsed, pb.fade_duration = 0.0, fade
    pb.clip = clip
    if restart:
        pb.time = 0.0


def fade_weight(pb: Playback) -> float:
    """Weight of the current clip during a fade (smoothstep), 1 when not fading."""
    if pb.fade_from is None or pb.fade_duration <= 0:
        return 1.0
    x = min(1.0, pb.fade_elapsed / pb.fade_duration)
    return x * x * (3 - 2 * x)


def evaluate(pb: Playback, clips: list[CompiledClip], skeleton: Skeleton):
    """The local pose (T, R, S), each (1, N, ...), of the playback now."""
    cur = clips[pb.clip]
    pose = sample(cur, skeleton, local_time(pb.time, cur.duration, pb.loop))
    if pb.fade_from is None:
        return pose
    old = clips[pb.fade_from]
    before = sample(old, skeleton, local_time(pb.fade_from_time, old.duration, pb.loop))
    return blend(before, pose, fade_weight(pb))
