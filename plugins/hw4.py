"""hw4: constrained rigid-body dynamics scenes. The `chain:` section builds a hanging
chain of capsule links joined by ball joints, its first link on a fixed anchor, released
straight at `release_angle` degrees from the vertical (`--set chain.links=200`). The links
share the collision group "chain": they pass through each other, not through other bodies."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from engine.builtins.physics import JointSpec, RigidBody
from engine.components import Material, Shape, Transform
from engine.math.quat import from_axis_angle
from engine.plugins import hookimpl

MAX_LINKS = 10_000


@dataclass
class ChainSpec:
    """links (count), link_length (m, joint to joint), mass per link (kg), capsule radius
    (m), release_angle (degrees from hanging straight down), anchor (world point)."""

    links: int = 10
    link_length: float = 0.1
    mass: float = 0.1
    radius: float = 0.012
    release_angle: float = 30.0
    anchor: tuple[float, float, float] = field(default_factory=lambda: np.array([0.0, 2.5, 0.0]))
    color: tuple[float, float, float] = field(default_factory=lambda: np.array([0.75, 0.55, 0.2]))

    def __post_init__(self) -> None:
        if not 1 <= self.links <= MAX_LINKS:
            raise ValueError(f"links must be 1 to {MAX_LINKS}")
        if not self.link_length > 0 or not self.mass > 0 or not self.radius > 0:
            raise ValueError("link_length, mass and radius must be above 0")
        if self.radius * 2 >= self.link_length:
            raise ValueError("radius must be under half the link length")
        self.link_shape()  # its sizes and its body's mass in range, checked here at the chain's line
        RigidBody(mass=self.mass)

    def link_shape(self) -> Shape:
        """Each link's capsule."""
        return Shape(kind="capsule", radius=self.radius, height=self.link_length - 2 * self.radius)


@hookimpl
def register_components(registry):
    registry.section("chain", ChainSpec)


@hookimpl(tryfirst=True)
def scene_loaded(app):
    spec: ChainSpec | None = app.sections.get("chain")
    if spec is None:
        return
    theta = math.radians(spec.release_angle)
    down = np.array([math.sin(theta), -math.cos(theta), 0.0])
    rot = from_axis_angle([0.0, 0.0, 1.0], theta)  # the capsule's +Y points up the chain
    half = spec.link_length / 2
    joints = list(app.sections.get("joints", []))
    prev = None
    for i in range(spec.links):
        name = f"link{i:03d}"
        center = spec.anchor + down * (i + 0.5) * spec.link_length
        app.world.create(name, Transform(position=center, rotation=rot.copy()),
                         spec.link_shape(),
                         Material(color=spec.color.copy()), RigidBody(mass=spec.mass, collision_group="chain"))
        top = np.array([0.0, half, 0.0])
        if prev is None:
            joints.append(JointSpec("ball", name, "world", top, np.asarray(spec.anchor, dtype=float).copy()))
        else:
            joints.append(JointSpec("ball", name, prev, top, np.array([0.0, -half, 0.0])))
        prev = name
    app.sections["joints"] = joints
