"""Rigid bodies as arrays: position, orientation (unit quaternion [x, y, z, w]), linear
and angular velocity (world frame), mass and the body-frame principal inertia."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.math import quat

MASS_RANGE = (1e-6, 1e9)  # kg a moving body may have: past these its inertia and impulses overflow or vanish


def mass_error(mass: float, fixed_hint: str) -> str | None:
    """Why a moving body cannot have this mass (outside MASS_RANGE), or None; the one check
    behind the scene's rigid_body and World.add_body (`fixed_hint` names their option)."""
    if MASS_RANGE[0] <= mass <= MASS_RANGE[1]:
        return None
    lo, hi = MASS_RANGE
    return f"mass must lie in [{lo:g}, {hi:g}] kg (got {mass:g}); use {fixed_hint} for a static body"


@dataclass
class Bodies:
    """N bodies. A body with `inv_mass` 0 is fixed (it never moves)."""

    names: list[str]
    x: np.ndarray                 # (N, 3)
    q: np.ndarray                 # (N, 4)
    v: np.ndarray                 # (N, 3)
    w: np.ndarray                 # (N, 3)
    inv_mass: np.ndarray          # (N,)
    inertia: np.ndarray           # (N, 3) principal moments in the body frame
    mass: np.ndarray = field(default=None)

    def __post_init__(self) -> None:
        if self.mass is None:
            self.mass = np.where(self.inv_mass > 0, 1.0 / np.where(self.inv_mass > 0, self.inv_mass, 1.0), 0.0)

    def __len__(self) -> int:
        return len(self.names)

    def inv_inertia_world(self, q: np.ndarray | None = None) -> np.ndarray:
        """(N, 3, 3) world-frame inverse inertia R I^-1 R^T (zero for fixed bodies), in
        the joint solver's compiled loops (a few microseconds, not some forty numpy
        calls: the contact stages ask for it several times a sub-step)."""
        from engine.physics import joint_kernels as jk

        f = np.ascontiguousarray
        return jk.inverse_inertia(jk.rotations(f(self.q if q is None else q, dtype=np.float64)),
                                  f(self.inv_mass, dtype=np.float64), f(self.inertia, dtype=np.float64))

    def inertia_world(self) -> np.ndarray:
        r = quat.to_matrix(self.q)
        return (r * self.inertia[:, None, :]) @ np.swapaxes(r, 1, 2)


def pad_zero(a: np.ndarray) -> np.ndarray:
    """a (N, k) with the world appended as row -1: zero (position, velocity, mass...)."""
    return np.concatenate([a, np.zeros((1,) + a.shape[1:])])


def pad_q(q: np.ndarray) -> np.ndarray:
    """Orientations (N, 4) with the world appended as row -1: the identity."""
    return np.concatenate([q, quat.IDENTITY[None]])


def padded(x: np.ndarray, q: np.ndarray):
    """Positions and orientations with the world appended as body -1 (origin, identity),
    so a joint, spring or contact on the world needs no special case."""
    return pad_zero(x), pad_q(q)


def shape_inertia(kind: str, mass: float, size=None, radius: float = 0.5, height: float = 1.0) -> np.ndarray:
    """Principal moments of inertia of a solid box (full extents `size`), sphere, or
    capsule (cylinder of `height` with hemispherical caps, along +Y) of `mass`."""
    if kind == "box":
        sx, sy, sz = (float(s) for s in size)
        return mass / 12.0 * np.array([sy * sy + sz * sz, sx * sx + sz * sz, sx * sx + sy * sy])
    if kind == "sphere":
        return np.full(3, 0.4 * mass * radius * radius)
    # capsule: split the mass by volume between the cylinder and the two caps
    r, h = radius, height
    v_cyl, v_caps = np.pi * r * r * h, 4.0 / 3.0 * np.pi * r ** 3
    m_cyl = mass * v_cyl / (v_cyl + v_caps)
    m_caps = mass - m_cyl
    axial = m_cyl * r * r / 2 + m_caps * 2 * r * r / 5
    side = (m_cyl * (r * r / 4 + h * h / 12)
            + m_caps * (2 * r * r / 5 + h * h / 4 + 3 * h * r / 8))
    return np.array([side, axial, side])
