"""The animation graph as data, parsed from a scene's `graph` component: parameters
(with optional time curves and key bindings), states (a clip, or a blend space over 1 or
2 parameters), transitions (conditions on parameters, a cross-fade, an exit time), layers
(a clip over a subtree, override or additive, weighted by a number or a parameter) and
morph weights from parameters. Every name is checked against the model here, so a typo
is one error naming the field (docs/graph.md has the YAML)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

OPS = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal, "==": np.equal,
       "!=": np.not_equal}
_COND = re.compile(r"^\s*([A-Za-z_]\w*)\s*(<=|>=|==|!=|<|>)\s*(-?[\d.]+(?:e-?\d+)?)\s*$")
_VALUE = re.compile(r"^\s*([A-Za-z_]\w*)\s*(?:([*/])\s*(-?[\d.]+(?:e-?\d+)?))?\s*$")


@dataclass
class StateSpec:
    """A clip (one entry at position 0) or a blend space: clip indices and their positions
    in the parameter space ((C, D), D = len(params)); `sync`: advance by one phase."""

    name: str
    clips: list[int]
    positions: np.ndarray
    params: list[str]
    loop: bool = True
    sync: bool = True
    speed: float = 1.0


@dataclass
class TransitionSpec:
    source: str            # a state, or '*' for any
    target: str
    when: list[tuple[str, str, float]]
    fade: float = 0.25
    exit_time: float | None = None   # share of the source state's cycle, 0..1


@dataclass
class Weight:
    """A number, or a parameter times a factor."""

    constant: float = 0.0
    parameter: str | None = None
    factor: float = 1.0

    def value(self, params: dict[str, float]) -> float:
        return self.constant if self.parameter is None else params[self.parameter] * self.factor


@dataclass
class LayerSpec:
    name: str
    clip: int
    mode: str
    roots: list[int]
    weight: Weight


@dataclass
class GraphSpec:
    parameters: dict[str, float]
    states: dict[str, StateSpec]
    start: str
    transitions: list[TransitionSpec] = field(default_factory=list)
    layers: list[LayerSpec] = field(default_factory=list)
    morphs: dict[str, Weight] = field(default_factory=dict)
    curves: dict[str, np.ndarray] = field(default_factory=dict)    # (K, 2) time, value
    keys: dict[str, dict[str, float]] = field(default_factory=dict)  # key -> {param: delta}
    feet: list[int] | None = None   # foot joints, left first (None: found by name)


def parse_weight(value, params: dict, where: str) -> Weight:
    """A number, `PARAM`, `PARAM * K` or `PARAM / K`."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return Weight(float(value))
    m = _VALUE.match(str(value))
    if not m or m.group(1) not in params:
        raise ValueError(f"{where}: expected a number or a parameter ({', '.join(params)}), "
                         f"optionally '* K' or '/ K', got {value!r}")
    k = float(m.group(3)) if m.group(3) else 1.0
    return Weight(0.0, m.group(1), 1.0 / k if m.group(2) == "/" else k)


def parse_conditions(text, params: dict, where: str) -> list[tuple[str, str, float]]:
    """`speed > 0.5 and jump == 1` as [(param, op, value)]."""
    out = []
    for part in str(text).split(" and "):
        m = _COND.match(part)
        if not m or m.group(1) not in params:
            raise ValueError(f"{where}: expected PARAM OP NUMBER joined by 'and' (parameters: "
                             f"{', '.join(params)}), got {part.strip()!r}")
        out.append((m.group(1), m.group(2), float(m.group(3))))
    return out


def holds(conditions: list[tuple[str, str, float]], params: dict[str, float]) -> bool:
    return all(bool(OPS[op](params[p], v)) for p, op, v in conditions)
