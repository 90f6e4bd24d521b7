"""Phase sync of a blend space, measured from a clip's feet (or given in its extras).

A clip's gait is where its left foot touches down, how many gait cycles it holds, how far
the ground moves under its planted feet per cycle (its stride; speed = stride / cycle
time), and how its time maps to *distance phase*: the share of the stride the planted
feet have travelled. An in-place clip moves a planted foot back at an uneven speed
(RobotExpressive's walk: 0.7 to 7 m/s within one stance); played at a constant body speed
that foot would slide. Played by distance phase (the clip's time warped so its planted
foot goes back at a steady rate, as distance matching does), a body moving at
stride / cycle leaves the planted foot still, and two clips on one distance phase, aligned
at their touchdowns, plant and lift their feet together.

Measured at 60 frames a second: each foot's lowest joint (the foot joint or one below
it) counts as down within 15% of its height range above its lowest point and moving
back; the ground speed at a frame is the backward speed of the feet down (where none is,
a flight phase, it is the neighbours' interpolated). Clip extras override: `foot_down`
(a share of the clip's length), `cycles` (default 1), `stride_length` (metres per
cycle; such a clip is taken as authored at a steady ground speed: no warp) and `cycle`
(seconds per cycle: the cycles are the length over it, where `cycles` is not given). A
clip with no steps (idle) has stride 0, 1 cycle and aligns at 0."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from engine.animation.foot_contact import foot_joints, runs
from engine.animation.local_to_world import world_matrices
from engine.animation.sampling import compile_clip, sample

if TYPE_CHECKING:
    from engine.animation.clip import Clip
    from engine.assets.model import Model

FPS = 60.0
CONTACT = 0.15   # share of the foot's height range above its lowest point that counts as down
SLOWEST = 0.1    # the ground speed is held at least this share of its mean (the warp stays invertible)
_LEFT = re.compile(r"(foot|ankle).?l$|^l.?(foot|ankle)|left.?(foot|ankle)", re.IGNORECASE)
_RIGHT = re.compile(r"(foot|ankle).?r$|^r.?(foot|ankle)|right.?(foot|ankle)", re.IGNORECASE)


@dataclass
class Gait:
    """A clip's gait: the distance phase of its left touchdown, its cycles, its stride
    (model-space metres per cycle; 0: no steps) and its warp (distance phases and the
    clip shares at them, both rising 0..1; None: time is distance)."""

    down: float = 0.0
    cycles: int = 1
    stride: float = 0.0
    warp: tuple[np.ndarray, np.ndarray] | None = None
    contact: float | None = None   # model-space height a foot's lowest joint is down below (measured)

    def share(self, phase: float | np.ndarray) -> float | np.ndarray:
        """The share of the clip's length at distance phase `phase` (0..1): a float for a
        float, an array for an array (many members at once)."""
        return phase if self.warp is None else _interp(phase, *self.warp)

    def share_inverse(self, share: float | np.ndarray) -> float | np.ndarray:
        """The distance phase at clip share `share` (a float or an array, as `share`)."""
        return share if self.warp is None else _interp(share, self.warp[1], self.warp[0])


def _interp(x: float | np.ndarray, xp: np.ndarray, fp: np.ndarray) -> float | np.ndarray:
    y = np.interp(x, xp, fp)
    return float(y) if np.ndim(x) == 0 else y


def clip_cycles(clip: Clip) -> int:
    """Gait cycles the clip holds: its extras.cycles, else its length over extras.cycle
    (seconds per cycle) rounded, else 1. A looping clip holds whole cycles, so the
    rounding takes the clip's own length as the truth: a 1.0 s clip marked cycle 0.6 is
    two cycles of 0.5 s (its walk clock runs 20% faster than stride / 0.6 would say)."""
    cycles, cycle = _number(clip.extras, "cycles"), _number(clip.extras, "cycle")
    if cycles is None and cycle is not None and cycle > 0:
        cycles = round(clip.duration / cycle)
    return max(1, int(cycles)) if cycles is not None else 1


def cycle_time(clip: Clip, gait: Gait) -> float:
    """Seconds one gait cycle of the clip takes (its length over the gait's cycles)."""
    return clip.duration / gait.cycles


def stride_speed(clip: Clip, gait: Gait | None = None) -> float:
    """Metres a second the ground goes back under the clip's planted feet at playback speed
    1 (the body speed that keeps them still): the stride (the gait's; without one, the
    clip's extras.stride_length) per cycle of length / cycles; 0 for a clip that does not
    step. The one rule behind sync_walk, the graph's ground speed and the run blend."""
    stride = gait.stride if gait is not None else _number(clip.extras, "stride_length") or 0.0
    cycles = gait.cycles if gait is not None else clip_cycles(clip)
    return stride * cycles / clip.duration if stride > 0 and clip.duration > 0 else 0.0


def feet(model: Model, named: list[int] | None = None) -> list[list[int]]:
    """Each foot's joints (the left, then the right foot joint, and every joint below it);
    the foot joints `named` (skeleton indices, left first), or found by their names."""
    found = named if named is not None else [f for f in (_find(model, _LEFT), _find(model, _RIGHT)) if f is not None]
    return [foot_joints(model.skeleton, f) for f in found]


def _find(model: Model, pattern: re.Pattern) -> int | None:
    return next((i for i, name in enumerate(model.skeleton.names) if pattern.search(name)), None)


def _number(extras: dict, key: str):
    v = extras.get(key)
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) and np.isfinite(v) else None


def measure_gait(model: Model, clip_index: int, named: list[int] | None = None) -> Gait:
    """The gait of clip `clip_index`: its extras where given, the rest measured from the
    feet (`named`: the foot joints, left first; else found by name, see `feet`)."""
    clip = model.clips[clip_index]
    cycles = clip_cycles(clip)
    given, stride = _number(clip.extras, "foot_down"), _number(clip.extras, "stride_length")
    if given is not None and stride is not None:
        return Gait(given % 1.0, cycles, max(stride, 0.0))
    joints = feet(model, named)
    times = np.arange(0.0, clip.duration, 1.0 / FPS) if clip.duration > 0 else np.zeros(0)
    if not joints or len(times) < 4:
        return Gait(0.0 if given is None else given % 1.0, cycles, max(stride or 0.0, 0.0))
    sk = model.skeleton
    world = world_matrices(sk, *sample(compile_clip(clip), sk, times))[..., :3, 3]
    down, speed, contact = zip(*(_foot(world[j], len(times)) for j in joints), strict=True)
    down, speed = np.array(down), np.array(speed)           # (feet, F) each
    gait = Gait(0.0, cycles, 0.0)
    if down.any():
        ground = np.where(down, speed, 0.0).sum(axis=0) / np.maximum(down.sum(axis=0), 1)
        gait = _warped(ground, down.any(axis=0), cycles, len(times))
        gait.contact = min(contact)
    if stride is not None:
        gait.stride, gait.warp = max(stride, 0.0), None
    if given is not None:
        gait.down = given % 1.0
    elif down[0].any() and not down[0].all():
        shift = int(np.argmin(down[0]))                      # start the scan where the foot is up
        a, _ = max(runs(np.roll(down[0], -shift)), key=lambda r: r[1] - r[0])
        gait.down = gait.share_inverse((a + shift) % len(times) / len(times))
    return gait


def _foot(pos: np.ndarray, frames: int) -> tuple[np.ndarray, np.ndarray, float]:
    """(down, back speed) per frame of one foot from its joints' positions (J, F, 3), and
    the height its lowest joint counts as down below."""
    low = np.argmin(pos[:, :, 1], axis=0)
    lowest = pos[low, np.arange(frames)]                    # (F, 3)
    # each frame's velocity from the same (lowest) joint a frame either side, the clip looping
    ahead, behind = pos[low, (np.arange(frames) + 1) % frames], pos[low, (np.arange(frames) - 1) % frames]
    vel = (ahead - behind)[:, [0, 2]] * (FPS / 2.0)
    height = lowest[:, 1]
    span = float(np.ptp(height))
    contact = float(height.min()) + CONTACT * span
    near = height < contact if span > 1e-6 else np.zeros(frames, dtype=bool)
    back = vel[near].sum(axis=0)
    if np.linalg.norm(back) < 1e-9:
        return np.zeros(frames, dtype=bool), np.zeros(frames), contact
    speed = vel @ (back / np.linalg.norm(back))
    return near & (speed > 0), speed, contact


def _warped(ground: np.ndarray, any_down: np.ndarray, cycles: int, frames: int) -> Gait:
    """The stride and warp of a clip from its ground speed at the frames a foot is down
    (a flight phase filled from its neighbours, periodically)."""
    k = np.arange(frames)
    known = np.flatnonzero(any_down)
    filled = np.interp(k, known, ground[known], period=frames)
    filled = np.maximum(filled, SLOWEST * filled.mean())
    travel = np.concatenate([[0.0], np.cumsum(filled)]) / FPS    # at the frames' starts, and the end
    total = float(travel[-1])
    phases = travel / total
    shares = np.arange(frames + 1) / frames
    return Gait(0.0, cycles, total / cycles, (phases, shares))
