"""`engine pose`'s blending flags: `--weight W` (the main clip's), `--with CLIP=W,...`,
`--additive CLIP=W,...` (three.js's makeClipAdditive(clip, 0)), `--layer CLIP@JOINT[=W]`
(CLIP drives JOINT and everything below it), each clip sampled at the same clip-local
times (clamped to its own length, or wrapped with --loop), blended as three.js r187's
AnimationMixer does by the pools' blending job (engine/animation/pool_blend.py), the times
as the members of a batch."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.animation.playback import local_time
from engine.animation.pool_blend import BlendSlot, blend_batch
from engine.animation.sampling import CompiledClip, compile_clip
from engine.assets.model import Model
from engine.errors import EngineError


@dataclass
class PoseMix:
    """The blend asked for: the main clip's weight, then clips by name with weights."""

    weight: float = 1.0
    others: dict[str, float] = field(default_factory=dict)
    additive: dict[str, float] = field(default_factory=dict)
    layers: list[tuple[str, str, float]] = field(default_factory=list)   # (clip, root joint, weight)

    @property
    def plain(self) -> bool:
        return self.weight == 1.0 and not (self.others or self.additive or self.layers)


def parse_layer(text: str) -> tuple[str, str, float]:
    """`CLIP@JOINT` or `CLIP@JOINT=W` as (clip, joint, weight)."""
    spec, eq, w = text.rpartition("=") if "=" in text.rpartition("@")[2] else (text, "", "1")
    clip, at, joint = spec.rpartition("@")
    try:
        weight = float(w)
    except ValueError:
        weight = float("nan")
    if not at or not clip.strip() or not joint.strip() or not np.isfinite(weight):
        raise EngineError(f"--layer: expected CLIP@JOINT or CLIP@JOINT=WEIGHT, got {text!r}")
    return clip.strip(), joint.strip(), weight


def mixed_pose(model: Model, main: CompiledClip, blend: PoseMix, times: list[float], loop: bool):
    """(T, R, S), (N, len(times), dim) each: the blend at each clip-local time (`main`: the
    main clip, compiled)."""
    sk = model.skeleton
    clips: list[CompiledClip] = [main]
    slots = [_slot(clips, main, 0, blend.weight, times, loop)]
    for c, w in blend.others.items():
        slots.append(_slot(clips, _compiled(model, c, "--with"), len(clips), w, times, loop))
    for c, joint, w in blend.layers:
        try:
            root = sk.index(joint)
        except ValueError:
            raise EngineError(f"--layer: no joint '{joint}'", model.path) from None
        slots.append(_slot(clips, _compiled(model, c, "--layer"), len(clips), w, times, loop, "override", [root]))
    for c, w in blend.additive.items():
        slots.append(_slot(clips, _compiled(model, c, "--additive"), len(clips), w, times, loop, "additive"))
    return blend_batch(sk, clips, slots, len(times))


def _compiled(model: Model, ref: str, flag: str) -> CompiledClip:
    try:
        return compile_clip(model.clip(ref))
    except KeyError as exc:
        raise EngineError(f"{flag}: {exc.args[0]}", model.path) from None


def _slot(clips: list[CompiledClip], clip: CompiledClip, index: int, weight: float, times: list[float], loop: bool,
          mode: str = "normal", roots: list[int] | None = None) -> BlendSlot:
    """A slot of the batch: `clip` (appended to `clips` unless it is there) at the times."""
    if index == len(clips):
        clips.append(clip)
    local = np.array([local_time(t, clip.duration, loop) for t in times])
    return BlendSlot(index, np.full(len(times), float(weight)), mode, roots or [], local)
