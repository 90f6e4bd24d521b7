"""Blending job with three.js's AnimationMixer semantics (r187's PropertyMixer), in
ozz-animation's shape: a function over sampled local poses writing into a pose the
caller owns. Per joint and path (translation, rotation, scale), in the order given:

- normal inputs accumulate: the first that animates the path is copied, each next one
  mixed in by weight / (weights so far) (lerp; slerp on the short path for rotations);
- a weight sum below 1 is filled from the rest pose (mixed towards it by 1 - sum);
- override layers (`mask`: the joints of a subtree) then mix their pose in by their
  weight over the masked joints (weight 1 replaces them);
- additive inputs (poses relative to a reference, `additive.make_additive`) sum into an
  identity delta (vectors: + w v; rotations: slerp(delta, delta v, w)), added last
  (vectors +, rotations result * delta).

Paths a clip does not animate (`animated` False) take no part, as in three.js, where a
clip binds only its own tracks. Poses are (N, dim), or (N, B, dim) for B characters with
weights (B,).

Usage::

    inputs = [BlendInput(sample(walk, sk, t), 0.7, animated(walk, len(sk))),
              BlendInput(sample(run, sk, t), 0.3, animated(run, len(sk)))]
    mix(inputs, rest_pose(sk), out)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.animation.sampling import SLOT, CompiledClip
from engine.assets.model import Skeleton
from engine.math import quat

MODES = ("normal", "additive", "override")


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


def animated(clip: CompiledClip, n: int) -> np.ndarray:
    """(3, n) bool: the joints whose translation, rotation, scale the clip has keys for."""
    out = np.zeros((3, n), dtype=bool)
    for tr in clip.tracks:
        out[SLOT[tr.path], tr.nodes] = True
    return out


def subtree_mask(skeleton: Skeleton, roots: list[int]) -> np.ndarray:
    """(N,) bool: the roots and every joint below them (parents come before children)."""
    mask = np.zeros(len(skeleton), dtype=bool)
    mask[list(roots)] = True
    for j, p in enumerate(skeleton.parents):
        if p >= 0 and mask[p]:
            mask[j] = True
    return mask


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
