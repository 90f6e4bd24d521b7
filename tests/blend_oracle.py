"""A numpy reference of three.js's AnimationMixer blending rules (engine/animation/mixer.py
states them), written apart from the engine's compiled job so tests can hold the one
against the other: normal inputs accumulate by weight share (lerp, short-path slerp),
a weight sum below 1 fills from rest, override layers mix over their mask, additive
deltas sum into an identity and apply last. Poses are (N, dim) or (N, B, dim)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.animation.mixer import MODES
from engine.math import quat


@dataclass
class BlendInput:
    """One sampled clip in a blend: its local pose, weight (a number or one per
    character), which (path, joint) its clip animates ((3, N) bool), its mode, and for
    an override layer the joints it drives ((N,) bool)."""

    pose: tuple[np.ndarray, np.ndarray, np.ndarray]
    weight: float | np.ndarray
    animated: np.ndarray
    mode: str = "normal"
    mask: np.ndarray | None = None


def mix(inputs: list[BlendInput], rest, out):
    """Blend `inputs` into `out` ((T, R, S) arrays the shape of the inputs' poses), from
    the rest pose `rest` ((N, dim) each); returns `out`."""
    for inp in inputs:
        if inp.mode not in MODES:
            raise ValueError(f"blend mode should be one of {', '.join(MODES)}, got {inp.mode!r}")
    for k in range(3):
        rot = k == 1
        acc = out[k]
        shape = acc.shape[:-1]
        r = np.broadcast_to(rest[k].reshape(rest[k].shape[:1] + (1,) * (acc.ndim - 2) + rest[k].shape[-1:]),
                            acc.shape)
        acc[...] = r
        cum = np.zeros(shape)
        for inp in (i for i in inputs if i.mode == "normal"):
            w = _weights(inp, k, shape)
            total = cum + w
            t = np.where(w > 0, w / np.where(total > 0, total, 1.0), 0.0)
            first = (w > 0) & (cum == 0)
            v = inp.pose[k]
            acc[...] = np.where(first[..., None], v, _mix(acc, v, np.where(first, 0.0, t), rot))
            cum = total
        acc[...] = np.where((cum == 0)[..., None], r, _mix(acc, r, np.where(cum < 1, 1.0 - cum, 0.0), rot))
        for inp in (i for i in inputs if i.mode == "override"):
            w = _weights(inp, k, shape, use_mask=True)
            acc[...] = _mix(acc, inp.pose[k], w, rot)
        adds = [i for i in inputs if i.mode == "additive"]
        if adds:
            delta = np.zeros(acc.shape)
            if rot:
                delta[..., 3] = 1.0
            for inp in adds:
                w = _weights(inp, k, shape)
                if rot:
                    delta = quat.slerp(delta, quat.mul(delta, inp.pose[k]), w)
                else:
                    delta += inp.pose[k] * w[..., None]
            acc[...] = quat.mul(acc, delta) if rot else acc + delta
    return out


def _weights(inp: BlendInput, k: int, shape: tuple, use_mask: bool = False) -> np.ndarray:
    """The input's weight per (joint[, character]) for path k: 0 where its clip has no
    keys (or, for an override layer, outside its mask)."""
    on = inp.mask if use_mask else inp.animated[k]
    if on is None:
        raise ValueError("an override layer needs a mask (the joints it drives)")
    on = np.asarray(on, dtype=np.float64).reshape((-1,) + (1,) * (len(shape) - 1))
    return np.broadcast_to(np.asarray(inp.weight, dtype=np.float64) * on, shape)


def _mix(a: np.ndarray, b: np.ndarray, t: np.ndarray, rotation: bool) -> np.ndarray:
    if rotation:
        return quat.slerp(a, b, t)
    return a + (b - a) * t[..., None]
