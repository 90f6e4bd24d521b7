"""A clip as plain data (as ozz-animation's Animation): keyed channels of node
translations, rotations and scales, and morph-target weights. Loaders (engine/assets) produce them; sampling
compiles them."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class Channel:
    """Keys of one node's translation, rotation or scale. `values` is (K, dim), or
    (K, 3, dim) for CUBICSPLINE (in-tangent, value, out-tangent)."""

    node: int
    path: str                     # 'translation' | 'rotation' | 'scale' | 'weights' (morphs)
    interpolation: str            # 'LINEAR' | 'STEP' | 'CUBICSPLINE'
    times: np.ndarray             # (K,) strictly increasing seconds
    values: np.ndarray


@dataclass
class Clip:
    name: str
    channels: list[Channel]
    extras: dict[str, Any] = field(default_factory=dict)
    morphs: list[Channel] = field(default_factory=list)   # 'weights' channels: (K, M) values

    @property
    def start(self) -> float:
        return min((float(c.times[0]) for c in self.channels + self.morphs), default=0.0)

    @property
    def duration(self) -> float:
        """The clip's last key time (glTF clips are sampled on [0, duration])."""
        return max((float(c.times[-1]) for c in self.channels + self.morphs), default=0.0)
