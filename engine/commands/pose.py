"""`engine pose MODEL --clip NAME|INDEX --times T1,T2,... [--json OUT] [--skinning
linear|dqs]`: world joint matrices and CPU-skinned world positions at clip-local times
(format in DESIGN.md), by linear blend or dual quaternions."""

from __future__ import annotations

import json

import numpy as np

from engine.animation import dqs
from engine.animation.local_to_world import overflowing_node, world_matrices
from engine.animation.morph import compile_morphs, morph_weights, morphed_positions, position_offsets
from engine.animation.palette import palette
from engine.animation.playback import local_time
from engine.animation.sampling import compile_clip, rest_pose, sample
from engine.animation.skinning import output, prepare
from engine.assets.model import Model
from engine.commands.pose_mix import PoseMix, mixed_pose, parse_layer
from engine.errors import EngineError


def joint_keys(model: Model) -> dict[int, str]:
    """Skeleton index -> key for every skin joint: the node name where it is unique among
    that skin's joints, else node_<file index>."""
    sk = model.skeleton
    out: dict[int, str] = {}
    for skin in model.skins:
        names = [sk.names[j] for j in skin.joints]
        for j, name in zip(skin.joints, names, strict=True):
            unique = bool(name) and names.count(name) == 1
            out.setdefault(int(j), name if unique else f"node_{int(sk.file_index[j])}")
    return out


def parse_times(text: str) -> list[float]:
    try:
        times = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise EngineError(f"--times: expected numbers separated by commas, got {text!r}") from None
    if not times or not all(np.isfinite(times)):
        raise EngineError("--times: give at least one finite time")
    return times


def pose_report(model: Model, clip_ref: str | None, times: list[float], loop: bool = False,
                skinning: str = "linear", morphs: dict[str, float] | None = None,
                blend: PoseMix | None = None) -> dict:
    """The pose JSON document (clip-local times, clamped, or wrapped with `loop`), skinned
    by `skinning` ('linear' or 'dqs'), `morphs` overriding target weights by name, the
    main clip blended with others as `blend` says (engine/commands/pose_mix.py)."""
    sk = model.skeleton
    morph_tracks = []
    if clip_ref is None:
        clip_name, duration = None, 0.0
        T, R, S = rest_pose(sk, len(times))
        local_times = [0.0] * len(times)
    else:
        try:
            clip = model.clip(clip_ref)
        except KeyError as exc:
            raise EngineError(str(exc.args[0]), model.path) from None
        compiled = compile_clip(clip)
        duration = clip.duration
        local_times = [local_time(t, duration, loop) for t in times]
        if blend is None or blend.plain:
            T, R, S = sample(compiled, sk, np.array(local_times))
        else:
            T, R, S = mixed_pose(model, compiled, blend, times, loop)
        clip_name = clip.name
        morph_tracks = compile_morphs(clip)
    with np.errstate(all="ignore"):  # an overflow is reported below, by the node it reaches
        world = world_matrices(sk, T, R, S)
    bad = overflowing_node(world)
    if bad is not None:
        b = int(np.flatnonzero(~np.isfinite(world[bad].reshape(len(local_times), -1)).all(axis=1))[0])
        raise EngineError(f"clip '{clip_name}': node '{sk.names[bad]}' overflows in the pose at t={local_times[b]:g} "
                          f"(values too large to compose)", model.path)
    keys = joint_keys(model)
    pals = [palette(world, skin) for skin in model.skins]
    frames = []
    # each skinned mesh prepared once, morphed or not (its offsets go into the job), and one
    # output buffer per mesh, reused each frame
    meshes_in = {i: prepare(p.positions, p.joints, p.weights) for i, p in enumerate(model.primitives)
                 if p.skin is not None}
    outs = {i: output(mesh) for i, mesh in meshes_in.items()}
    for b, t in enumerate(local_times):
        joints = {key: _gl(world[j, b]) for j, key in keys.items()}
        weights = _morph_weights(model, morph_tracks, t, morphs)
        meshes = []
        for i, prim in enumerate(model.primitives):
            if prim.skin is None:
                m = world[prim.node, b]
                pos = morphed_positions(prim, weights) @ m[:3, :3].T + m[:3, 3]
            else:
                pos = dqs.skin(skinning, pals[prim.skin][:, b], meshes_in[i], outs[i],
                               f"{model.path}: skin {prim.skin}", position_offsets(prim, weights))
            if not np.isfinite(pos).all():
                raise EngineError(f"mesh '{prim.name}': its positions overflow in the pose at t={t:g} (values too "
                                  f"large to compose)", model.path)
            entry = {"name": prim.name, "node": int(sk.file_index[prim.node]), "positions": _round(pos).tolist()}
            if prim.node in weights:
                entry["morph_weights"] = weights[prim.node].tolist()
            meshes.append(entry)
        frames.append({"t": t, "joints": joints, "meshes": meshes})
    return {"model": model.path, "clip": clip_name, "duration": duration, "times": local_times,
            "frames": frames}


def _round(pos: np.ndarray) -> np.ndarray:
    """Positions to 9 decimals; those too large to hold that many (|x| >= 1e15) as they are
    (rounding multiplies by 1e9, which would overflow 1e300 to infinity)."""
    small = np.abs(pos) < 1e15
    return np.where(small, np.round(np.where(small, pos, 0.0), 9), pos)


def _morph_weights(model: Model, tracks: list, t: float, morphs: dict[str, float] | None) -> dict:
    try:
        return morph_weights(model, tracks, t, morphs)
    except KeyError as exc:
        raise EngineError(f"--morph: {exc.args[0]}", model.path) from None


def parse_weights(flag: str, text: str | None) -> dict[str, float]:
    """`NAME=W,NAME=W` as {name: weight}; a clear error for anything else."""
    out: dict[str, float] = {}
    for item in (text or "").split(","):
        if not item.strip():
            continue
        name, eq, w = item.rpartition("=")
        try:
            value = float(w)
        except ValueError:
            value = float("nan")
        if not eq or not name.strip() or not np.isfinite(value):
            raise EngineError(f"{flag}: expected NAME=WEIGHT separated by commas, got {item.strip()!r}")
        out[name.strip()] = value
    return out


def parse_blend(args) -> PoseMix:
    """The blending flags of `engine pose` (--weight, --with, --additive, --layer)."""
    if not np.isfinite(args.weight):
        raise EngineError("--weight: give a finite number")
    blend = PoseMix(args.weight, parse_weights("--with", args.with_), parse_weights("--additive", args.additive),
                    [parse_layer(x) for x in args.layer])
    if args.clip is None and not blend.plain:
        raise EngineError("--weight, --with, --additive and --layer blend with the main clip: give --clip")
    return blend


def _gl(m: np.ndarray) -> list[float]:
    return [float(x) for x in m.T.reshape(-1)]


def write(report: dict, out: str | None) -> None:
    text = json.dumps(report)
    if out is None:
        print(text)
        return
    from engine.core.output import write_atomic

    write_atomic(out, text.encode())
