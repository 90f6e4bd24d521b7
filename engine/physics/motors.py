"""Joint motors: a target rotation of body a relative to body b with stiffness and
damping (a PD servo), or a target relative spin, each with a torque limit; rows of the
one solver (engine.physics.rows, engine.physics.solver).

A motor drives q_rel = conj(q_b) q_a (b the world: q_a) towards `target` (xyzw), or a
hinge's angle (as its limits count it: 0 at the pose the joint was made in) towards
`angle`, or the relative spin w_a - w_b (in b's frame; a hinge's about its axis)
towards `velocity`. A hinge's motor is one row about its axis; a ball joint's three
rows along the world axes, on the rotation vector of q_rel conj(target).

The model is implicit PD, a soft constraint: each row's impulse over a sub-step h is
    lambda = -h (k (C + h C') + c C'),  C' the row's velocity after the impulse,
so (D + 1 / (h (h k + c))) lambda = -C' - k C / (h k + c), D the rows' Delassus matrix
through the joints' projection (the motor moves bodies only as their joints allow), or,
in an island solved directly with its contacts, through its whole system.
It is stable at any stiffness (k -> inf: a rigid servo). A velocity motor is rigid
(or soft with `damping` as its gain: torque c (w_target - w)). Each row's impulse is
clamped to +-max_torque h. The rows' velocity is taken at the middle of the coming
drift (gravity's half kick through the joints added), so a held pose balances the load
exactly: k theta_err = the load's torque.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field, fields

import numpy as np

from engine.math import quat
from engine.physics.bodies import pad_q
from engine.physics.values import vector


class NoMotor(ValueError):
    """A joint given to set_targets has no motor (`joint`: the first such)."""

    def __init__(self, joint) -> None:
        super().__init__(f"joint {joint!r} has no motor")
        self.joint = joint


@dataclass
class MotorSpec:
    """A `motor:` mapping: a position target (`target` xyzw, or a hinge's `angle` in rad)
    with `stiffness` (N m/rad) and `damping` (N m s/rad), or a `velocity` target (rad/s:
    [wx, wy, wz] in b's frame, or a scalar about a hinge's axis); `max_torque` (N m) per
    row, None: no limit."""

    target: tuple[float, float, float, float] | None = None
    angle: float | None = None
    velocity: float | tuple[float, float, float] | None = None
    stiffness: float | None = None
    damping: float | None = None
    max_torque: float | None = None

    def __post_init__(self) -> None:
        position = self.target is not None or self.angle is not None
        if self.target is not None and self.angle is not None:
            raise ValueError("motor: give a target rotation or an angle, not both")
        if position == (self.velocity is not None):
            raise ValueError("motor: give a position target (target or angle) or a velocity, one of them")
        for name in ("stiffness", "damping", "max_torque", "angle"):
            v = getattr(self, name)
            if v is not None and not np.isfinite(v):
                raise ValueError(f"motor: {name} must be a finite number (got {v})")
        if self.stiffness is not None and self.stiffness < 0 or self.damping is not None and self.damping < 0:
            raise ValueError(f"motor: stiffness and damping must be 0 or more (got {self.stiffness}, {self.damping})")
        if self.max_torque is not None and not self.max_torque > 0:
            raise ValueError(f"motor: max_torque must be above 0 N m (got {self.max_torque})")
        if position:
            if not (self.stiffness or 0.0) + (self.damping or 0.0) > 0:
                raise ValueError("motor: a position target needs stiffness (N m/rad) above 0")
        elif self.stiffness is not None:
            raise ValueError("motor: a velocity motor takes no stiffness (damping is its gain)")
        elif self.damping is not None and not self.damping > 0:
            raise ValueError(f"motor: a velocity motor's damping (its gain, N m s/rad) must be above 0 "
                             f"(got {self.damping}); leave it out for a rigid one")
        if self.target is not None:
            q = vector(self.target, 4, "motor: target (x, y, z, w)")
            if abs(np.linalg.norm(q) - 1.0) > 1e-3:
                raise ValueError(f"motor: target must be a unit quaternion (x, y, z, w) (got {list(q)})")
            self.target = q / np.linalg.norm(q)
        if self.velocity is not None and not np.isscalar(self.velocity):
            self.velocity = vector(self.velocity, 3, "motor: velocity")

    def changed(self, **new) -> MotorSpec:
        """This spec with some values replaced (set_motor): a new position target clears the
        velocity and the other way round; values not given stay."""
        given = {k: v for k, v in new.items() if v is not None}
        base = {f.name: getattr(self, f.name) for f in fields(self)}
        if "target" in given or "angle" in given:
            if base["velocity"] is not None:
                base["damping"] = None
            base.update(target=None, angle=None, velocity=None)
        if "velocity" in given:
            if base["velocity"] is None:
                base["damping"] = None
            base.update(target=None, angle=None, stiffness=None)
        base.update(given)
        return MotorSpec(**base)


@dataclass
class MotorTable:
    """The motors' specs as arrays (engine.physics.motor_step.table builds it), one entry
    per motor: position or velocity motor, stiffness, damping (NaN: a rigid velocity
    motor), torque limit, a hinge's goal angle, a ball joint's goal rotation (xyzw) and
    the goal spin (b's frame)."""

    pos: np.ndarray      # (M,) bool: a position target
    goal_q: np.ndarray   # (M, 4)
    angle: np.ndarray    # (M,) rad
    spin: np.ndarray     # (M, 3) rad/s
    k: np.ndarray        # (M,) N m/rad
    c: np.ndarray        # (M,) N m s/rad
    limit: np.ndarray    # (M,) N m, inf: none


@dataclass
class Motors:
    """M motors as arrays (a ball joint's motor is one entry of three rows)."""

    owner: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))     # (M,) joint id
    a: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))         # (M,) body a
    b: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))         # (M,) body b, -1 the world
    hinge: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))    # (M,) one row about axis_b
    axis_b: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))          # (M, 3) hinge axis, b's frame
    rest: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))            # (M, 4) q_rel at angle 0
    specs: list = field(default_factory=list)                                     # (M,) MotorSpec
    torque: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))          # (M, 3) last step's, on a
    table: MotorTable | None = field(default=None, repr=False)   # the specs as arrays; None: rebuild (a change)
    kernel: tuple | None = field(default=None, repr=False)   # (table, the compiled stage's arguments made from it)

    def __len__(self) -> int:
        return len(self.owner)


ARRAYS = ("owner", "a", "b", "hinge", "axis_b", "rest", "torque")


def attach(m: Motors, owner: int, spec: MotorSpec, ia: int, ib: int, q: np.ndarray, axis_b=None) -> None:
    """A motor on bodies ia, ib (-1: the world) for joint id `owner`, its angle 0 the pose now;
    `axis_b` (b's frame): a hinge's axis (one row), None: a ball joint's three rows."""
    hinge = axis_b is not None
    fits(spec, hinge)
    axis = np.zeros(3) if not hinge else np.asarray(axis_b, dtype=float) / np.linalg.norm(axis_b)
    qp = pad_q(q)
    rest = quat.mul(quat.conj(qp[ib]), qp[ia])
    m.owner, m.a, m.b = np.append(m.owner, owner), np.append(m.a, ia), np.append(m.b, ib)
    m.hinge = np.append(m.hinge, hinge)
    m.axis_b, m.rest = np.vstack([m.axis_b, axis]), np.vstack([m.rest, rest])
    m.torque = np.vstack([m.torque, np.zeros(3)])
    m.specs.append(spec)
    m.table = None


def fits(spec: MotorSpec, hinge: bool) -> None:
    """ValueError (one line) where a ball joint's motor is given a hinge's scalar target."""
    if not hinge and spec.angle is not None:
        raise ValueError("motor: an angle target belongs to a hinge (give target: [x, y, z, w])")
    if not hinge and spec.velocity is not None and np.isscalar(spec.velocity):
        raise ValueError("motor: a ball joint's velocity is [wx, wy, wz] (a scalar belongs to a hinge)")


def set_targets(m: Motors, joints, target, angle) -> np.ndarray:
    """New position targets for the motors of `joints` (World.set_motors): `target` (J, 4)
    rotations or `angle` (J,) hinge angles, each motor's gains kept and a velocity motor
    made a position one (set_motor's rule). Where every motor already held a target of
    that form (a rotation, or a hinge's angle) the specs and the built table take the new
    values in place, with no rebuild; returns the bodies to wake."""
    entries: dict[int, list[int]] = {}
    for i, o in enumerate(m.owner.tolist()):
        entries.setdefault(o, []).append(i)
    ids = [operator.index(j) for j in np.asarray(joints, dtype=object).reshape(-1)]
    if missing := [j for j in ids if j not in entries]:
        raise NoMotor(missing[0])
    row = np.array([k for k, j in enumerate(ids) for _ in entries[j]], dtype=np.int64)
    at = np.array([i for j in ids for i in entries[j]], dtype=np.int64)
    values = _targets(target, len(ids)) if target is not None else vector(angle, len(ids), "motor: angle")
    specs = [m.specs[i] for i in at.tolist()]
    rotation = target is not None
    if all(s.velocity is None and (s.target is not None) == rotation and (rotation or h)
           for s, h in zip(specs, m.hinge[at].tolist(), strict=True)):
        for i, s, k in zip(at.tolist(), specs, row.tolist(), strict=True):
            m.specs[i] = new = object.__new__(MotorSpec)   # already checked: the same form, a new value
            new.__dict__.update(s.__dict__)
            if rotation:
                new.target = values[k].copy()
            else:
                new.angle = float(values[k])
        if m.table is not None and rotation:   # a hinge's goal angle is its target rotation's (`table`)
            m.table.goal_q[at] = values[row]
            hinge = m.hinge[at]
            m.table.angle[at[hinge]] = hinge_angle(m.axis_b[at[hinge]], m.rest[at[hinge]], values[row[hinge]])
        elif m.table is not None:
            m.table.angle[at] = values[row]
    else:
        change(m, at.tolist(), [{"target": values[k].tolist()} if rotation else {"angle": float(values[k])}
                                for k in row.tolist()])
    return np.concatenate([m.a[at], m.b[at]])


def change(m: Motors, at: list[int], given: list[dict]) -> None:
    """Motors `at` changed by `given` (one mapping of set_motor's keys each, None: stays):
    every new spec made and checked (MotorSpec.changed, fits) before any is set, so a bad
    one leaves them all as they were; the table is made again."""
    made = []
    for i, new in zip(at, given, strict=True):
        made.append(spec := m.specs[i].changed(**new))
        fits(spec, bool(m.hinge[i]))
    for i, spec in zip(at, made, strict=True):
        m.specs[i] = spec
    m.table = None


def _targets(target, n: int) -> np.ndarray:
    """(n, 4) unit rotations xyzw, normalised (ValueError, one line, naming the first bad one)."""
    q = np.asarray(target, dtype=float)
    if q.shape != (n, 4) or not np.all(np.isfinite(q)):
        raise ValueError(f"target must be {n} finite rotations (x, y, z, w), shape ({n}, 4) (got shape {q.shape})")
    norm = np.linalg.norm(q, axis=1)
    if len(bad := np.flatnonzero(np.abs(norm - 1.0) > 1e-3)):
        raise ValueError(f"target {bad[0]} must be a unit quaternion (x, y, z, w) (got {q[bad[0]].tolist()})")
    return q / norm[:, None]


def keep(m: Motors, mask: np.ndarray, remap: np.ndarray | None = None) -> None:
    """Only the masked motors stay; `remap` renumbers their bodies (a body was removed)."""
    for name in ARRAYS:
        setattr(m, name, getattr(m, name)[mask])
    m.specs = [s for s, k in zip(m.specs, mask.tolist(), strict=True) if k]
    m.table = None
    if remap is not None:
        m.a, m.b = remap[m.a], remap[m.b]


def hinge_angle(axis_b: np.ndarray, rest: np.ndarray, rel: np.ndarray) -> np.ndarray:
    """A hinge's angle from its rest pose for relative rotations rel (as limits count it)."""
    d = quat.mul(rel, quat.conj(rest))
    return 2.0 * np.arctan2(np.sum(d[..., :3] * axis_b, axis=-1), d[..., 3])
