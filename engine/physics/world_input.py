"""The World's input checked: each call's body and motor specs made from what a user
passes (engine.physics.world; its numbers and vectors by engine.physics.values), a bad
value one ValueError line that names the call (`add_body: mass must be a number (got
'heavy')`), never a traceback."""

from __future__ import annotations

import numpy as np

from engine.physics.bodies import mass_error, shape_inertia
from engine.physics.bodies_live import KINDS, BodySpec
from engine.physics.values import number, vector


def listed(v):
    """Arrays and tuples as lists (what a scene's YAML gives), inside mappings too."""
    if isinstance(v, dict):
        return {k: listed(x) for k, x in v.items()}
    return list(np.asarray(v, dtype=float).reshape(-1)) if isinstance(v, np.ndarray | tuple | list) else v


def motor_spec(motor: dict):
    """A checked MotorSpec from `motor:` keys (ValueError, one line)."""
    from engine.core.schema import Lines, build
    from engine.errors import EngineError
    from engine.physics.motors import MotorSpec

    try:
        return build(MotorSpec, listed(motor), ("motor",), Lines("add_motor"))
    except EngineError as exc:
        raise ValueError(f"add_motor: {exc.message}") from None


def body_spec(name: str, shape, size, radius, height, mass, fixed, position, rotation, velocity,
              angular_velocity, friction, restitution, inertia, group, bullet, call: str = "add_body") -> BodySpec:
    """A checked BodySpec (ValueError, one line naming `call`, for a bad value); inertia
    from the shape unless given."""
    if shape is not None and shape not in KINDS:
        raise ValueError(f"{call}: shape must be one of box, sphere, capsule or None (got {shape!r})")
    mass = mass if fixed else number(mass, f"{call}: mass")
    radius = None if radius is None else number(radius, f"{call}: radius")
    height = None if height is None else number(height, f"{call}: height")
    friction = None if friction is None else number(friction, f"{call}: friction")
    restitution = number(restitution, f"{call}: restitution")
    why = None if fixed else mass_error(mass, "fixed=True")
    if why:
        raise ValueError(f"{call}: {why}")
    if friction is not None and not friction >= 0:
        raise ValueError(f"{call}: friction must be 0 or more (got {friction})")
    if not 0.0 <= restitution <= 1.0:
        raise ValueError(f"{call}: restitution must lie in [0, 1] (got {restitution})")
    half, r, hh = np.zeros(3), 0.0, 0.0
    if shape == "box":
        half = 0.5 * vector(size if size is not None else (1.0, 1.0, 1.0), 3, f"{call}: size")
        if np.any(half <= 0):
            raise ValueError(f"{call}: a box's size must be above 0 (got {size!r})")
    elif shape in ("sphere", "capsule"):
        r = 0.5 if radius is None else float(radius)
        hh = (1.0 if height is None else float(height)) if shape == "capsule" else 0.0
        if not (r > 0 and hh >= 0):
            raise ValueError(f"{call}: radius must be above 0 and height 0 or more (got {radius}, {height})")
    q = vector(rotation, 4, f"{call}: rotation (x, y, z, w)")
    if abs(np.linalg.norm(q) - 1.0) > 1e-6:
        raise ValueError(f"{call}: rotation must be a unit quaternion (x, y, z, w) (got {rotation!r})")
    m = 1.0 if fixed else float(mass)
    if inertia is not None:
        moments = vector(inertia, 3, f"{call}: inertia")
        if np.any(moments <= 0):
            raise ValueError(f"{call}: inertia must be three moments above 0")
    elif shape is not None:
        moments = shape_inertia(shape, m, 2 * half, r, hh)
    else:
        moments = np.full(3, 0.4 * m * 0.1 ** 2)
    return BodySpec(name, shape, half, r, hh, m, bool(fixed), vector(position, 3, f"{call}: position"), q,
                    vector(velocity, 3, f"{call}: velocity"), vector(angular_velocity, 3, f"{call}: angular_velocity"),
                    moments, float(restitution), friction, group, bool(bullet))
