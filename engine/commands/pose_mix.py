"""`engine pose`'s blending flags: `--weight W` (the main clip's), `--with CLIP=W,...`,
`--additive CLIP=W,...` (three.js's makeClipAdditive(clip, 0)), `--layer CLIP@JOINT[=W]`
(CLIP drives JOINT and everything below it), each clip sampled at the same clip-local
times (clamped to its own length, or wrapped with --loop), blended by engine.animation.mixer
as three.js r187's AnimationMixer does."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.animation.additive import make_additive
from engine.animation.mixer import BlendInput, animated, mix, subtree_mask
from engine.animation.playback import local_time
from engine.animation.sampling import compile_clip, rest_pose, sample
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


def mixed_pose(model: Model, main: str, blend: PoseMix, times: list[float], loop: bool):
    """(T, R, S), (N, len(times), dim) each: the blend at each clip-local time."""
    sk = model.skeleton
    n = len(sk)
    inputs = [_input(model, main, blend.weight, times, loop, "normal", "--clip")]
    inputs += [_input(model, c, w, times, loop, "normal", "--with") for c, w in blend.others.items()]
    for c, joint, w in blend.layers:
        try:
            root = sk.index(joint)
        except ValueError:
            raise EngineError(f"--layer: no joint '{joint}'", model.path) from None
        inputs.append(_input(model, c, w, times, loop, "override", "--layer", subtree_mask(sk, [root])))
    inputs += [_input(model, c, w, times, loop, "additive", "--additive") for c, w in blend.additive.items()]
    out = rest_pose(sk, len(times))
    return mix(inputs, rest_pose(sk), out) if n else out


def _input(model: Model, ref: str, weight: float, times: list[float], loop: bool, mode: str, flag: str,
           mask: np.ndarray | None = None) -> BlendInput:
    try:
        clip = model.clip(ref)
    except KeyError as exc:
        raise EngineError(f"{flag}: {exc.args[0]}", model.path) from None
    compiled = compile_clip(clip)
    if mode == "additive":
        compiled = make_additive(compiled)
    local = np.array([local_time(t, clip.duration, loop) for t in times])
    pose = sample(compiled, model.skeleton, local)
    return BlendInput(pose, weight, animated(compiled, len(model.skeleton)), mode, mask)
