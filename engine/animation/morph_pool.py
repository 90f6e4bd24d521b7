"""A pool's morph weights, one set per member each step, as one (members, targets) array:
each member's clip's weights channels at its clip time (cross-faded with the clip it
fades out of, as its pose is), then its character's `morphs` field by target name (set in
the scene or by plugins). Sampled per clip for all the members playing it at once (one
call per channel, not one per member), target names resolved to columns once. Kept in the
pool's resources; the renderer reads `weights[member]` ({mesh node: (M,)}, views of the
array's row)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.animation.morph import compile_morphs, target_names, unknown_target
from engine.animation.pool_playback import local_times
from engine.animation.sampling import Track
from engine.animation.track_sample import sample_track
from engine.errors import EngineError


@dataclass
class MorphState:
    """Compiled weights channels per clip (with the columns each writes), the members'
    weights (`flat`, (B, targets)) and per member its {node: view} (`weights`), the
    defaults row, and each target name's columns."""

    tracks: list[list[tuple[Track, slice]]]
    flat: np.ndarray
    defaults: np.ndarray
    columns: dict[str, np.ndarray]
    weights: list[dict[int, np.ndarray]] = field(default_factory=list)

    def release(self) -> None:
        """Nothing on the GPU (pool resources are released together)."""


def has_morphs(asset) -> bool:
    return any(p.morph_weights is not None for p in asset.primitives)


def morph_state(pool) -> MorphState | None:
    """The pool's MorphState (made on first use), or None when its model has no targets
    (looked up once a step where it has some, twice where none)."""
    st = pool.resources.get(MorphState)
    if st is None and _NoMorphs not in pool.resources:
        pool.resources.insert(_build(pool) if has_morphs(pool.asset) else _NoMorphs())
        st = pool.resources.get(MorphState)
    return st


class _NoMorphs:
    """The pool's model has no morph targets (looked at once)."""

    def release(self) -> None:
        """Nothing to free."""


def _build(pool) -> MorphState:
    asset = pool.asset
    spans: dict[int, slice] = {}
    defaults: list[float] = []
    columns: dict[str, list[int]] = {}
    for p in asset.primitives:
        if p.morph_weights is None or p.node in spans:
            continue
        spans[p.node] = slice(len(defaults), len(defaults) + len(p.morph_weights))
        for k, name in enumerate(p.morph_names):
            columns.setdefault(name, []).append(len(defaults) + k)
        defaults.extend(float(w) for w in p.morph_weights)
    tracks = [[(tr, spans[int(tr.nodes[0])]) for tr in compile_morphs(c) if int(tr.nodes[0]) in spans]
              for c in asset.clips]
    flat = np.tile(np.array(defaults), (pool.count, 1))
    st = MorphState(tracks, flat, flat[0].copy(), {n: np.array(c, dtype=np.int64) for n, c in columns.items()})
    st.weights = [{node: flat[b, s] for node, s in spans.items()} for b in range(pool.count)]
    return st


def check_names(asset, morphs: dict[str, float]) -> None:
    """KeyError for a `morphs` entry naming no target of the model; ValueError for a
    weight that is not a finite number."""
    unknown_target(target_names(asset), morphs)
    for name, w in morphs.items():
        if isinstance(w, bool) or not isinstance(w, int | float) or not np.isfinite(w):
            raise ValueError(f"morph weight of '{name}' should be a finite number, got {w!r}")


def update(pool) -> None:
    """Every member's weights for this step, into the state's array."""
    st = morph_state(pool)
    if st is None:
        return
    pb, flat = pool.playback, st.flat
    flat[:] = st.defaults
    playing = ~pb.rest if st.tracks else np.zeros(pool.count, dtype=bool)
    for c in np.unique(pb.clip[playing]):
        members = np.flatnonzero(playing & (pb.clip == c))
        _sample(st, pool, int(c), pb.time[members], pb.loop[members], members, flat)
        fading = members[pb.fade_from[members] >= 0]
        for old in np.unique(pb.fade_from[fading]):
            m = fading[pb.fade_from[fading] == old]
            before = np.tile(st.defaults, (len(m), 1))
            _sample(st, pool, int(old), pb.fade_from_time[m], pb.loop[m], np.arange(len(m)), before)
            f = pb.fade_weight(m)[:, None]
            flat[m] = before + (flat[m] - before) * f
    for b, ch in enumerate(pool.characters):
        if ch.morphs:
            _override(st, pool, b, ch.morphs)


def _sample(st: MorphState, pool, clip: int, clocks: np.ndarray, loop: np.ndarray, rows: np.ndarray,
            out: np.ndarray) -> None:
    """Clip `clip`'s weights channels at the members' clocks (wrapped where they loop, else
    clamped) into `out`'s rows."""
    times = local_times(np.asarray(clocks, dtype=np.float64), pool.asset.clips[clip].duration, loop)
    for tr, span in st.tracks[clip]:
        vals = sample_track(tr, times)[0]                      # (members, M)
        n = span.stop - span.start
        out[rows, span] = vals.reshape(len(times), -1)[:, :n]


def _override(st: MorphState, pool, member: int, morphs: dict[str, float]) -> None:
    for name, w in morphs.items():
        cols = st.columns.get(name)
        if cols is None:   # a plugin set a name the model lacks
            try:
                unknown_target(list(st.columns), [name])
            except KeyError as exc:
                raise EngineError(f"character: morphs: {exc.args[0]}", pool.path) from None
        st.flat[member, cols] = float(w)
