"""Morph-target jobs (glTF `weights`): sample a clip's weights channels, override them
by target name, and add the weighted deltas to a mesh's bind positions and normals
before skinning (the order three.js and the glTF spec use: morph, then skin).

Usage::

    tracks = compile_morphs(clip)                 # once per clip
    w = morph_weights(model, tracks, 0.5, {"Surprised": 1.0})   # {node: (M,)}
    pos = apply_morph(prim.positions, prim.morph_positions, w[prim.node])   # a rigid mesh
    skin(palette, mesh, out, position_offsets(prim, w))   # a skinned one, prepared once
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from engine.animation.clip import Clip
from engine.animation.sampling import Track
from engine.animation.track_sample import sample_track

if TYPE_CHECKING:   # a loaded model (engine/assets): its primitives and morph targets
    from engine.assets.model import Model, Primitive


def compile_morphs(clip: Clip, dtype=np.float64) -> list[Track]:
    """One track per weights channel (targets differ in count from mesh to mesh), values
    (1, K, M) or (1, K, 3, M) for CUBICSPLINE, sampled by `track_sample.sample_track`."""
    return [Track("weights", ch.interpolation, ch.times, np.array([ch.node]),
                  ch.values[None].astype(dtype)) for ch in clip.morphs]


def default_weights(model: Model) -> dict[int, np.ndarray]:
    """Each morphed mesh node's default weights (the glTF mesh's `weights`), (M,)."""
    return {p.node: p.morph_weights.copy() for p in model.primitives if p.morph_weights is not None}


def morph_weights(model: Model, tracks: list[Track], time: float,
                  overrides: dict[str, float] | None = None) -> dict[int, np.ndarray]:
    """Weights per mesh node at clip-local `time`: the defaults, then the clip's channels,
    then `overrides` by target name (on every mesh that has that target)."""
    out = default_weights(model)
    t = np.asarray(float(time))
    for tr in tracks:
        node = int(tr.nodes[0])
        if node in out:
            out[node] = sample_track(tr, t)[0].reshape(-1)[: len(out[node])]
    if overrides:
        set_by_name(model, out, overrides)
    return out


def set_by_name(model: Model, weights: dict[int, np.ndarray], values: dict[str, float]) -> None:
    """Set targets by name on every mesh that has them, in place; KeyError names an
    unknown target and lists those there are."""
    unknown_target(target_names(model), values)
    for p in model.primitives:
        if p.morph_weights is None:
            continue
        for name, w in values.items():
            if name in p.morph_names:
                weights[p.node][p.morph_names.index(name)] = float(w)


def unknown_target(names: list[str], wanted) -> None:
    """KeyError naming the first of `wanted` that is not among the model's target `names`
    (and listing them): the one check behind --morph, `morphs` fields and graphs."""
    for name in wanted:
        if name not in names:
            raise KeyError(f"no morph target '{name}' (targets: {', '.join(names) or 'none'})")


def target_names(model: Model) -> list[str]:
    """Every morph target name of the model, in first-seen order."""
    out: list[str] = []
    for p in model.primitives:
        out.extend(n for n in p.morph_names if n not in out)
    return out


def offsets(deltas: np.ndarray | None, weights: np.ndarray | None, dtype=np.float64) -> np.ndarray | None:
    """(V, 3) sum_m w_m delta_m, in `dtype`; None when unmorphed (no targets or all weights 0)."""
    if deltas is None or weights is None or not np.any(weights):
        return None
    return np.tensordot(np.asarray(weights, dtype=dtype), deltas, axes=1)


def apply_morph(base: np.ndarray, deltas: np.ndarray | None, weights: np.ndarray | None) -> np.ndarray:
    """(V, 3) base + sum_m w_m delta_m (positions or normals); base itself when unmorphed."""
    d = offsets(deltas, weights, base.dtype)
    return base if d is None else base + d


def position_offsets(prim: Primitive, weights: dict[int, np.ndarray]) -> np.ndarray | None:
    """The primitive's morph offsets to its bind positions at these weights (None: unmorphed),
    what the skinning job adds before skinning (`skinning.skin(..., morph=)`)."""
    return offsets(prim.morph_positions, weights.get(prim.node), prim.positions.dtype)


def morphed_positions(prim: Primitive, weights: dict[int, np.ndarray]) -> np.ndarray:
    """The primitive's bind positions with its morph weights applied (no normals made)."""
    return apply_morph(prim.positions, prim.morph_positions, weights.get(prim.node))


def morphed(prim: Primitive, weights: dict[int, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The primitive's bind positions and normals with its morph weights applied (normals
    renormalised)."""
    w = weights.get(prim.node)
    pos = morphed_positions(prim, weights)
    nrm = apply_morph(prim.normals, prim.morph_normals, w)
    if nrm is not prim.normals:
        length = np.linalg.norm(nrm, axis=1, keepdims=True)
        nrm = nrm / np.where(length > 0, length, 1)
    return pos, nrm
