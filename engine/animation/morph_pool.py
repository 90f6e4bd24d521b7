"""A pool's morph weights, one set per member each step: its clip's weights channels at
its clip time (cross-faded with the clip it fades out of, as its pose is), then its
character's `morphs` field by target name (set in the scene or by plugins). Kept in the
pool's resources; the renderer reads `weights[member]` ({mesh node: (M,)})."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.animation.morph import compile_morphs, default_weights, morph_weights, set_by_name, target_names
from engine.animation.playback import fade_weight, local_time
from engine.animation.sampling import Track
from engine.errors import EngineError


@dataclass
class MorphState:
    """Compiled weights channels per clip (shared by the members) and each member's weights now."""

    tracks: list[list[Track]]
    weights: list[dict[int, np.ndarray]] = field(default_factory=list)

    def release(self) -> None:
        """Nothing on the GPU (pool resources are released together)."""


def has_morphs(asset) -> bool:
    return any(p.morph_weights is not None for p in asset.primitives)


def morph_state(pool) -> MorphState | None:
    """The pool's MorphState (made on first use), or None when its model has no targets."""
    if not has_morphs(pool.asset):
        return None
    st = pool.resources.get("morphs")
    if st is None:
        st = pool.resources["morphs"] = MorphState([compile_morphs(c) for c in pool.asset.clips])
    return st


def check_names(asset, morphs: dict[str, float]) -> None:
    """KeyError for a `morphs` entry naming no target of the model; ValueError for a
    weight that is not a finite number."""
    names = target_names(asset)
    for name, w in morphs.items():
        if name not in names:
            raise KeyError(f"no morph target '{name}' (targets: {', '.join(names) or 'none'})")
        if isinstance(w, bool) or not isinstance(w, int | float) or not np.isfinite(w):
            raise ValueError(f"morph weight of '{name}' should be a finite number, got {w!r}")


def update(pool) -> None:
    """Every member's weights for this step."""
    st = morph_state(pool)
    if st is None:
        return
    try:
        st.weights = [member_weights(pool.asset, st.tracks, ch.playback, ch.morphs) for ch in pool.characters]
    except KeyError as exc:   # a plugin set a name the model lacks
        raise EngineError(f"character: morphs: {exc.args[0]}", pool.path) from None


def member_weights(asset, tracks: list[list[Track]], pb, morphs: dict[str, float]) -> dict[int, np.ndarray]:
    """One member's weights from its playback (clip, time, fade) and its overrides."""
    if pb.rest or not tracks:
        out = default_weights(asset)
    else:
        out = _at(asset, tracks, pb.clip, pb.time, pb.loop)
        if pb.fade_from is not None:
            before = _at(asset, tracks, pb.fade_from, pb.fade_from_time, pb.loop)
            f = fade_weight(pb)
            out = {k: before[k] + (v - before[k]) * f for k, v in out.items()}
    if morphs:
        set_by_name(asset, out, morphs)
    return out


def _at(asset, tracks, clip: int, time: float, loop: bool) -> dict[int, np.ndarray]:
    return morph_weights(asset, tracks[clip], local_time(time, asset.clips[clip].duration, loop))
