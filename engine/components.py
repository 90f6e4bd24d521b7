"""The engine's own components: transform, orbit camera, primitive shape and material.
Plugins register theirs the same way (the `register_components` hook). Lists and tuples
given for vector fields become float64 arrays when a component is built."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from engine.core.fields import plain_values


def _v(*xs: float):
    return field(default_factory=lambda: np.array(xs, dtype=np.float64))


@plain_values
@dataclass
class Transform:
    """Where an entity is: position (m), rotation as a unit quaternion [x, y, z, w], scale."""

    position: tuple[float, float, float] = _v(0.0, 0.0, 0.0)
    rotation: tuple[float, float, float, float] = _v(0.0, 0.0, 0.0, 1.0)
    scale: tuple[float, float, float] = _v(1.0, 1.0, 1.0)

    def __post_init__(self) -> None:
        n = float(np.linalg.norm(self.rotation))
        if n < 1e-9:
            raise ValueError("rotation: quaternion of zero length")
        self.rotation = self.rotation / n

    def matrix(self) -> np.ndarray:
        """The 4x4 model matrix (row-major numpy; transpose for OpenGL), a new array each call."""
        from engine.math.quat import to_matrix

        m = np.eye(4)
        m[:3, :3] = to_matrix(self.rotation) * self.scale
        m[:3, 3] = self.position
        return m


@plain_values
@dataclass
class Camera:
    """An orbit camera around `target`: yaw about +Y and pitch above the floor, in radians.

    `frozen` stops the camera controls (pick modes set it)."""

    target: tuple[float, float, float] = _v(0.0, 1.0, 0.0)
    distance: float = 6.0
    yaw: float = 0.0
    pitch: float = 0.3
    fov_deg: float = 50.0
    near: float = 0.05
    far: float = 200.0
    move_speed: float = 3.0
    frozen: bool = False

    def __post_init__(self) -> None:
        if self.distance <= 0:
            raise ValueError("distance must be above 0")
        if not 1.0 <= self.fov_deg <= 170.0:
            raise ValueError("fov_deg must lie in [1, 170]")
        if not 0 < self.near < self.far:
            raise ValueError("need 0 < near < far")


SIZE_RANGE = (1e-6, 1e6)  # metres a shape may measure: past these its volume and inertia overflow or vanish


@plain_values
@dataclass
class Shape:
    """A lit primitive: `box` (size = full extents), `sphere` (radius) or `capsule`
    (radius, and height between the cap centres, along +Y)."""

    kind: Literal["box", "sphere", "capsule"] = "box"
    size: tuple[float, float, float] = _v(1.0, 1.0, 1.0)
    radius: float = 0.5
    height: float = 1.0

    def __post_init__(self) -> None:
        lo, hi = SIZE_RANGE
        sizes_ok = np.all(self.size >= lo) and np.all(self.size <= hi)
        if not lo <= self.radius <= hi or not 0 <= self.height <= hi or not sizes_ok:
            raise ValueError(f"shape dimensions must lie in [{lo:g}, {hi:g}] m (height may be 0)")


@plain_values
@dataclass
class Material:
    """Surface colour (linear RGB in [0, 1]) and opacity."""

    color: tuple[float, float, float] = _v(0.8, 0.8, 0.8)
    opacity: float = 1.0
    highlight: bool = False

    def __post_init__(self) -> None:
        if np.any(self.color < 0) or np.any(self.color > 1) or not 0 <= self.opacity <= 1:
            raise ValueError("color and opacity must lie in [0, 1]")


MAX_WINDOW = 16384      # pixels a side: what OpenGL implementations allow a framebuffer
MAX_GRID_LINES = 10000  # floor grid lines a side


@plain_values
@dataclass
class Settings:
    """The scene's `settings:` section: timing, window and look."""

    dt: float = 1.0 / 60.0
    max_steps_per_frame: int = 5
    window: tuple[float, float] = _v(1280, 720)
    title: str = "engine"
    background: tuple[float, float, float] = _v(0.62, 0.70, 0.78)
    grid: bool = True
    grid_size: float = 20.0
    grid_step: float = 0.5
    seed: int = 0
    msaa: int = 4

    def __post_init__(self) -> None:
        if not 0 < self.dt <= 1.0:
            raise ValueError("dt must lie in (0, 1] seconds")
        if self.msaa not in (0, 2, 4, 8):
            raise ValueError("msaa must be 0, 2, 4 or 8 samples")
        if self.max_steps_per_frame < 1:
            raise ValueError("max_steps_per_frame must be at least 1")
        if np.any(self.window < 16) or np.any(self.window > MAX_WINDOW) or np.any(self.window != np.round(self.window)):
            raise ValueError(f"window must be two whole numbers of pixels, 16 to {MAX_WINDOW}")
        if self.seed < 0:
            raise ValueError("seed must be 0 or more")
        if not self.grid_step > 0 or not self.grid_size > 0 or self.grid_size / self.grid_step > MAX_GRID_LINES:
            raise ValueError(f"grid_size and grid_step must be above 0, at most {MAX_GRID_LINES} steps apart")


def register_core(registry) -> None:
    """Register the engine's own component and section names."""
    registry.component("transform", Transform)
    registry.component("camera", Camera)
    registry.component("shape", Shape)
    registry.component("material", Material)
    registry.section("settings", Settings)
