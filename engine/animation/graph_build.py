"""Building a GraphSpec (engine/animation/graph_spec.py) from the `graph`
component's plain values and the character's model; ValueError names the bad entry."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from engine.animation.graph_spec import GraphSpec, LayerSpec, StateSpec, TransitionSpec, parse_conditions, parse_weight
from engine.animation.morph import target_names, unknown_target
from engine.keys import check_key

if TYPE_CHECKING:
    from engine.assets.model import Model


def build_graph(g, model: Model) -> GraphSpec:
    """The spec of AnimGraph component `g` over `model`."""
    params = {str(k): _number(v, f"parameters.{k}") for k, v in g.parameters.items()}
    if not g.states:
        raise ValueError("states: give at least one state")
    states = {name: _state(name, spec, model, params) for name, spec in g.states.items()}
    start = g.start or next(iter(states))
    if start not in states:
        raise ValueError(f"start: no state '{start}' (states: {', '.join(states)})")
    transitions = [_transition(i, t, states, params) for i, t in enumerate(g.transitions)]
    layers = [_layer(name, spec, model, params) for name, spec in g.layers.items()]
    try:
        unknown_target(target_names(model), g.morphs)
    except KeyError as exc:
        raise ValueError(f"morphs: {exc.args[0]}") from None
    morphs = {target: parse_weight(w, params, f"morphs.{target}") for target, w in g.morphs.items()}
    curves = {}
    for p, keys in g.curves.items():
        if p not in params:
            raise ValueError(f"curves: no parameter '{p}' (parameters: {', '.join(params)})")
        arr = np.asarray(keys, dtype=np.float64) if isinstance(keys, list) else np.zeros((0, 2))
        if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) == 0 or np.any(np.diff(arr[:, 0]) < 0) \
                or not np.all(np.isfinite(arr)):
            raise ValueError(f"curves.{p}: expected [[time, value], ...] with times increasing")
        curves[p] = arr
    keys = {}
    for key, deltas in g.keys.items():
        check_key(str(key))
        if not isinstance(deltas, dict) or any(p not in params for p in deltas):
            raise ValueError(f"keys.{key}: expected {{PARAMETER: CHANGE}} (parameters: {', '.join(params)})")
        keys[str(key)] = {p: _number(v, f"keys.{key}.{p}") for p, v in deltas.items()}
    feet = None
    if g.feet:
        if not isinstance(g.feet, list) or len(g.feet) > 2:
            raise ValueError("feet: expected [LEFT_FOOT_JOINT, RIGHT_FOOT_JOINT]")
        feet = []
        for j in g.feet:
            try:
                feet.append(model.skeleton.index(str(j)))
            except ValueError:
                raise ValueError(f"feet: no joint '{j}'") from None
    return GraphSpec(params, states, start, transitions, layers, morphs, curves, keys, feet)


def _number(v, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v):
        raise ValueError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def _clip(model: Model, ref, where: str) -> int:
    try:
        return model.clip_index(str(ref))
    except KeyError as exc:
        raise ValueError(f"{where}: {exc.args[0]}") from None


def _state(name: str, spec, model: Model, params: dict) -> StateSpec:
    where = f"states.{name}"
    if not isinstance(spec, dict):
        raise ValueError(f"{where}: expected {{clip: NAME}} or {{blend: PARAM(S), clips: {{CLIP: POSITION}}}}")
    unknown = set(spec) - {"clip", "blend", "clips", "loop", "sync", "speed"}
    if unknown:
        raise ValueError(f"{where}: unknown key '{sorted(unknown)[0]}'")
    loop, sync = bool(spec.get("loop", True)), bool(spec.get("sync", True))
    speed = _number(spec.get("speed", 1.0), f"{where}.speed")
    if "clip" in spec:
        return StateSpec(name, [_clip(model, spec["clip"], where + ".clip")], np.zeros((1, 0)), [], loop,
                         False, speed)
    blend = spec.get("blend")
    axes = [blend] if isinstance(blend, str) else blend
    if not isinstance(axes, list) or not 1 <= len(axes) <= 2 or any(a not in params for a in axes):
        raise ValueError(f"{where}.blend: one or two parameter names (parameters: {', '.join(params)})")
    clips = spec.get("clips")
    if not isinstance(clips, dict) or not clips:
        raise ValueError(f"{where}.clips: expected {{CLIP: POSITION}}")
    idx, pos = [], []
    for c, p in clips.items():
        idx.append(_clip(model, c, f"{where}.clips"))
        p = [p] if isinstance(p, int | float) and not isinstance(p, bool) else p
        if not isinstance(p, list) or len(p) != len(axes):
            raise ValueError(f"{where}.clips.{c}: expected {len(axes)} number(s), got {p!r}")
        pos.append([_number(x, f"{where}.clips.{c}") for x in p])
    return StateSpec(name, idx, np.array(pos), list(axes), loop, sync, speed)


def _transition(i: int, t, states: dict, params: dict) -> TransitionSpec:
    where = f"transitions[{i}]"
    if not isinstance(t, dict) or "to" not in t:
        raise ValueError(f"{where}: expected {{from: STATE, to: STATE, when: CONDITION, fade: S, exit_time: X}}")
    src, dst = str(t.get("from", "*")), str(t["to"])
    for s in (src, dst):
        if s != "*" and s not in states:
            raise ValueError(f"{where}: no state '{s}' (states: {', '.join(states)})")
    when = parse_conditions(t["when"], params, where + ".when") if "when" in t else []
    exit_time = t.get("exit_time")
    if exit_time is not None:
        exit_time = _number(exit_time, where + ".exit_time")
    if not when and exit_time is None:
        raise ValueError(f"{where}: give 'when' (a condition) or 'exit_time'")
    return TransitionSpec(src, dst, when, _number(t.get("fade", 0.25), where + ".fade"), exit_time)


def _layer(name: str, spec, model: Model, params: dict) -> LayerSpec:
    where = f"layers.{name}"
    if not isinstance(spec, dict) or "clip" not in spec:
        raise ValueError(f"{where}: expected {{clip: NAME, mask: [JOINT, ...], mode: override|additive, weight: W}}")
    mode = spec.get("mode", "override")
    if mode not in ("override", "additive"):
        raise ValueError(f"{where}.mode: override or additive, got {mode!r}")
    roots = []
    for j in spec.get("mask", []):
        try:
            roots.append(model.skeleton.index(str(j)))
        except ValueError:
            raise ValueError(f"{where}.mask: no joint '{j}'") from None
    if mode == "override" and not roots:
        raise ValueError(f"{where}.mask: an override layer names the root joints it drives")
    return LayerSpec(name, _clip(model, spec["clip"], where + ".clip"), mode, roots,
                     parse_weight(spec.get("weight", 1.0), params, where + ".weight"))
