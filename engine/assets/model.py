"""A loaded model as plain data (no behaviour, as ozz-animation's Skeleton / Animation):
the node tree ordered parents first, skins, skinned or static mesh primitives and clips.
Quaternions are [x, y, z, w]; matrices are row-major numpy (column vectors)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class Skeleton:
    """Every node of the model, parents before children (index order), with rest TRS."""

    names: list[str]              # node names ('' where the file has none)
    keys: list[str]               # unique keys: the name where unique, else node_<file index>
    parents: np.ndarray           # (N,) int, -1 for roots
    rest_t: np.ndarray            # (N, 3)
    rest_r: np.ndarray            # (N, 4) unit quaternions
    rest_s: np.ndarray            # (N, 3)
    file_index: np.ndarray        # (N,) the node's index in the source file

    def __len__(self) -> int:
        return len(self.parents)

    def index(self, key: str) -> int:
        """Node index by key or name; KeyError when absent."""
        if key in self.keys:
            return self.keys.index(key)
        return self.names.index(key)

    def depth(self) -> np.ndarray:
        d = np.zeros(len(self), dtype=np.int64)
        for i, p in enumerate(self.parents):
            if p >= 0:
                d[i] = d[p] + 1
        return d

    def levels(self) -> list[np.ndarray]:
        """Node indices grouped by depth, for a vectorised local-to-world pass (cached:
        the tree of a loaded skeleton does not change)."""
        cached = self.__dict__.get("_levels")
        if cached is None:
            d = self.depth()
            cached = [np.flatnonzero(d == k) for k in range(int(d.max()) + 1 if len(d) else 0)]
            self.__dict__["_levels"] = cached
        return cached


@dataclass
class Channel:
    """Keys of one node's translation, rotation or scale. `values` is (K, dim), or
    (K, 3, dim) for CUBICSPLINE (in-tangent, value, out-tangent)."""

    node: int
    path: str                     # 'translation' | 'rotation' | 'scale'
    interpolation: str            # 'LINEAR' | 'STEP' | 'CUBICSPLINE'
    times: np.ndarray             # (K,) strictly increasing seconds
    values: np.ndarray


@dataclass
class Clip:
    name: str
    channels: list[Channel]
    extras: dict[str, Any] = field(default_factory=dict)

    @property
    def start(self) -> float:
        return min((float(c.times[0]) for c in self.channels), default=0.0)

    @property
    def duration(self) -> float:
        """The clip's last key time (glTF clips are sampled on [0, duration])."""
        return max((float(c.times[-1]) for c in self.channels), default=0.0)


@dataclass
class Skin:
    name: str
    joints: np.ndarray            # (J,) skeleton node indices
    inverse_bind: np.ndarray      # (J, 4, 4)


@dataclass
class Primitive:
    """One drawable primitive. Skinned ones carry K >= 4 joints (skin-local) and weights
    per vertex (every influence the file gives; the loaders order them heaviest first),
    weights normalised to sum 1, unused ones 0; static ones hang on `node`."""

    name: str
    node: int
    positions: np.ndarray         # (V, 3)
    normals: np.ndarray           # (V, 3)
    indices: np.ndarray           # (T*3,) uint32
    uvs: np.ndarray | None = None
    joints: np.ndarray | None = None    # (V, K) uint16, K >= 4
    weights: np.ndarray | None = None   # (V, K) float32
    skin: int | None = None
    color: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 1.0)
    texture: np.ndarray | None = None   # (H, W, 4) uint8, top row first


@dataclass
class Model:
    path: str
    skeleton: Skeleton
    skins: list[Skin]
    primitives: list[Primitive]
    clips: list[Clip]

    def clip(self, name_or_index: str | int) -> Clip:
        """A clip by name or index; KeyError lists the clips there are."""
        if isinstance(name_or_index, int) or str(name_or_index).isdigit():
            i = int(name_or_index)
            if 0 <= i < len(self.clips):
                return self.clips[i]
        for c in self.clips:
            if c.name == name_or_index:
                return c
        names = ", ".join(f"{i}: {c.name}" for i, c in enumerate(self.clips)) or "none"
        raise KeyError(f"no clip '{name_or_index}' (clips: {names})")
