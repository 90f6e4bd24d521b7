"""The blending rules, three.js's AnimationMixer semantics (r187's PropertyMixer), that
the one blending job (engine/animation/pool_blend.py on engine/animation/blend_kernels.py)
follows for pools, single characters (pools of one) and `engine pose`. Per joint and path
(translation, rotation, scale), in the order given:

- normal inputs accumulate: the first that animates the path is copied, each next one
  mixed in by weight / (weights so far) (lerp; slerp on the short path for rotations);
- a weight sum below 1 is filled from the rest pose (mixed towards it by 1 - sum);
- override layers (`mask`: the joints of a subtree) then mix their pose in by their
  weight over the masked joints (weight 1 replaces them);
- additive inputs (poses relative to a reference, `additive.make_additive`) sum into an
  identity delta (vectors: + w v; rotations: slerp(delta, delta v, w)), added last
  (vectors +, rotations result * delta).

Paths a clip does not animate (`animated` False) take no part, as in three.js, where a
clip binds only its own tracks. This module holds the modes and the two masks the job
reads: which joints a clip animates, and the subtree an override layer drives."""

from __future__ import annotations

import numpy as np

from engine.animation.sampling import SLOT, CompiledClip
from engine.animation.skeleton import Skeleton

MODES = ("normal", "additive", "override")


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
