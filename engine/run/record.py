"""A run recorded frame by frame for export: every entity's transform, every character's
node transforms (local to its parent, so a viewer's hierarchy rebuilds the dumped world
matrices) and morph weights, the cameras, and what each entity looks like.

    rec = record(App.load("games/hw4.yaml"), frames=120)
    rec.times          # (F,) seconds: frame 0 (as loaded) then one a step, as the dump's `t`
    rec.tracks["bob", None]      # Track of entity bob: per frame translation, rotation, scale
    rec.skeletons["guy"]         # guy's model nodes, (N, dim) a frame, each relative to its parent

Frame 0 is the scene as loaded; frame n is the state `--dump-state` writes for frame n.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from engine.components import Camera, Material, Shape, Transform
from engine.core import camera as cam_math
from engine.math.quat import from_matrix


@dataclass
class Look:
    """What an entity node shows: a shape (kind, size, radius, height) with an RGBA
    colour, a character (its model and tint) or a camera; none for an empty node."""

    shape: tuple | None = None
    color: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 1.0)
    model: Any = None                    # the character's Model
    model_path: str = ""
    tint: tuple[float, float, float] | None = None
    camera: dict | None = None           # fov_deg, near, far, aspect


@dataclass
class Track:
    """One node's keys (or a model's nodes', (N, dim) each), a row per frame; `present` is
    False where the entity did not exist."""

    t: list = field(default_factory=list)
    r: list = field(default_factory=list)
    s: list = field(default_factory=list)
    present: list = field(default_factory=list)
    weights: dict[int, list] = field(default_factory=dict)   # primitive index -> per-frame morph weights


@dataclass
class Recording:
    times: list[float] = field(default_factory=list)
    looks: dict[str, Look] = field(default_factory=dict)      # entity name -> look, first seen first
    tracks: dict[tuple[str, None], Track] = field(default_factory=dict)   # (entity, None): its transform
    skeletons: dict[str, Track] = field(default_factory=dict)  # entity -> its model's nodes, rows (N, dim)


def decompose(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Translation, rotation [x, y, z, w] and scale of (..., 4, 4) affine matrices (a
    mirror goes into the x scale; shear, which glTF cannot hold, is dropped)."""
    a = m[..., :3, :3]
    s = np.linalg.norm(a, axis=-2)
    s[..., 0] *= np.where(np.linalg.det(a) < 0, -1.0, 1.0)
    r = from_matrix(a / np.where(s == 0, 1.0, s)[..., None, :])
    return m[..., :3, 3].copy(), r, s


def entity_name(world, entity: int) -> str:
    """The entity's name, or `entity<N>` for an unnamed one (as the ragdoll names them)."""
    return world.name_of(entity) or f"entity{entity}"


def morph_weights(ch, prim: int) -> np.ndarray | None:
    """The weights primitive `prim` of the character's model is drawn with now, where the
    model has morph targets (`Primitive.morph_weights`, its defaults): the pool's sampled
    weights of this member (`pool.resources.get(MorphState).weights[member][node]`) where the
    animation has sampled them, else the defaults; None for a primitive with no targets."""
    p = ch.asset.primitives[prim]
    default = getattr(p, "morph_weights", None)
    if default is None:
        return None
    from engine.animation.morph_pool import MorphState

    state = getattr(ch.pool, "resources", {}).get(MorphState)
    members = getattr(state, "weights", None)
    if members and 0 <= ch.index < len(members):
        return np.asarray(members[ch.index].get(p.node, default), dtype=np.float64)
    return np.asarray(default, dtype=np.float64)


def _look(app, entity: int) -> Look:
    from engine.animation.character import Character

    world = app.world
    ch = world.try_get(entity, Character)
    if ch is not None and ch.asset is not None:
        tint = None if ch.tint is None else tuple(float(x) for x in ch.tint)
        return Look(model=ch.asset, model_path=str(ch.asset.path), tint=tint)
    shape = world.try_get(entity, Shape)
    if shape is None:
        return Look()
    mat = world.try_get(entity, Material) or Material()
    return Look(shape=(shape.kind, tuple(float(x) for x in shape.size), float(shape.radius), float(shape.height)),
                color=(*(float(c) for c in mat.color), float(mat.opacity)))


def _key(track: Track, frame: int, t, r, s) -> None:
    while len(track.present) < frame:  # not there before: held at its first key, hidden
        track.t.append(None), track.r.append(None), track.s.append(None), track.present.append(False)
    track.t.append(np.array(t, dtype=np.float64))
    track.r.append(np.array(r, dtype=np.float64))
    track.s.append(np.array(s, dtype=np.float64))
    track.present.append(True)


def _model_nodes(rec: Recording, frame: int, characters: list[tuple[str, Any]]) -> None:
    """Every character's model nodes, relative to their parents (roots: to the entity),
    decomposed in one batch per model; and their morph weights."""
    by_model: dict[int, list[tuple[str, Any]]] = {}
    for name, ch in characters:
        by_model.setdefault(id(ch.asset), []).append((name, ch))
    for group in by_model.values():
        parents = group[0][1].asset.skeleton.parents
        w = np.stack([np.asarray(ch.world, dtype=np.float64) for _, ch in group])   # (C, N, 4, 4)
        local = np.linalg.solve(w[:, np.maximum(parents, 0)], w)  # parent^-1 @ node
        local[:, parents < 0] = w[:, parents < 0]
        t, r, s = decompose(local)
        for c, (name, ch) in enumerate(group):
            _key(rec.skeletons.setdefault(name, Track()), frame, t[c], r[c], s[c])
            for p in range(len(ch.asset.primitives)):
                mw = morph_weights(ch, p)
                if mw is not None:
                    rec.tracks[name, None].weights.setdefault(p, []).append(mw)


def snapshot(app, rec: Recording) -> None:
    """Add the current frame's keys to `rec`."""
    from engine.animation.character import Character

    frame = len(rec.times)
    rec.times.append(float(app.time))
    world = app.world
    characters = []
    for entity, tr in world.query(Transform):
        name = entity_name(world, entity)
        if name not in rec.looks:
            rec.looks[name] = _look(app, entity)
        _key(rec.tracks.setdefault((name, None), Track()), frame, tr.position, tr.rotation, tr.scale)
        ch = world.try_get(entity, Character)
        if ch is not None and ch.world is not None:
            characters.append((name, ch))
    _model_nodes(rec, frame, characters)
    for entity, cam in world.query(Camera):
        name = world.name_of(entity)
        if name is None or world.has(entity, Transform):
            continue
        if name not in rec.looks:
            w, h = (float(v) for v in app.settings.window)
            rec.looks[name] = Look(camera={"fov_deg": cam.fov_deg, "near": cam.near, "far": cam.far,
                                           "aspect": w / h})
        _key(rec.tracks.setdefault((name, None), Track()), frame, cam_math.eye(cam), cam_math.orientation(cam),
             (1.0, 1.0, 1.0))


def record(app, frames: int, feed=None, progress: str | None = None) -> Recording:
    """Run `frames` fixed steps (replaying `feed` if given), recording frame 0 and every
    step; the app is shut down afterwards, however the run ends."""
    from engine.run.dump import history

    rec = Recording()
    history(app, frames, feed, progress, take=lambda a: snapshot(a, rec))
    return rec
