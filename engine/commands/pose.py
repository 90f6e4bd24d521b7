"""`engine pose MODEL --clip NAME|INDEX --times T1,T2,... [--json OUT] [--skinning
linear|dqs]`: world joint matrices and CPU-skinned world positions at clip-local times
(format in DESIGN.md), by linear blend or dual quaternions."""

from __future__ import annotations

import json

import numpy as np

from engine.animation.dqs import skin_positions
from engine.animation.local_to_world import overflowing_node, world_matrices
from engine.animation.palette import palette
from engine.animation.sampling import compile_clip, rest_pose, sample
from engine.assets.model import Model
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
                skinning: str = "linear") -> dict:
    """The pose JSON document (clip-local times, clamped, or wrapped with `loop`), skinned
    by `skinning` ('linear' or 'dqs')."""
    sk = model.skeleton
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
        if loop and duration > 0:
            local_times = [t % duration for t in times]
        else:
            local_times = [min(max(t, 0.0), duration) for t in times]
        T, R, S = sample(compiled, sk, np.array(local_times))
        clip_name = clip.name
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
    for b, t in enumerate(local_times):
        joints = {key: _gl(world[j, b]) for j, key in keys.items()}
        meshes = []
        for prim in model.primitives:
            if prim.skin is None:
                m = world[prim.node, b]
                pos = prim.positions @ m[:3, :3].T + m[:3, 3]
            else:
                pos = skin_positions(pals[prim.skin][:, b], prim.positions, prim.joints, prim.weights,
                                     skinning, f"{model.path}: skin {prim.skin}")
            if not np.isfinite(pos).all():
                raise EngineError(f"mesh '{prim.name}': its positions overflow in the pose at t={t:g} (values too "
                                  f"large to compose)", model.path)
            meshes.append({"name": prim.name, "positions": _round(pos).tolist()})
        frames.append({"t": t, "joints": joints, "meshes": meshes})
    return {"model": model.path, "clip": clip_name, "duration": duration, "times": local_times,
            "frames": frames}


def _round(pos: np.ndarray) -> np.ndarray:
    """Positions to 9 decimals; those too large to hold that many (|x| >= 1e15) as they are
    (rounding multiplies by 1e9, which would overflow 1e300 to infinity)."""
    small = np.abs(pos) < 1e15
    return np.where(small, np.round(np.where(small, pos, 0.0), 9), pos)


def _gl(m: np.ndarray) -> list[float]:
    return [float(x) for x in m.T.reshape(-1)]


def write(report: dict, out: str | None) -> None:
    text = json.dumps(report)
    if out is None:
        print(text)
        return
    from engine.core.output import write_atomic

    write_atomic(out, text.encode())
