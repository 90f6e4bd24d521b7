"""A skeleton and its skins as plain data (as ozz-animation's Skeleton): the node tree
ordered parents first with rest transforms, and each skin's joints and inverse bind
matrices. Loaders (engine/assets) produce them; the pose jobs read them."""

from __future__ import annotations

from dataclasses import dataclass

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

    def order(self) -> np.ndarray:
        """Every node, each after its parent (int64): the order the compiled local-to-world
        job visits them (cached with the levels)."""
        cached = self.__dict__.get("_order")
        if cached is None:
            levels = self.levels()
            cached = np.concatenate(levels).astype(np.int64) if levels else np.zeros(0, np.int64)
            self.__dict__["_order"] = cached
        return cached


@dataclass
class Skin:
    name: str
    joints: np.ndarray            # (J,) skeleton node indices
    inverse_bind: np.ndarray      # (J, 4, 4)
