"""A scene's whole `joints:` list into a World at once (the physics builtin's load, and
any script holding a list of JointSpecs): rows, springs, hinge and cone-twist limits and
motors, each entry's id its place in the list. Where the joints do not hold in the
start pose, the bodies move to the nearest pose where they do.

Problems are `JointLoadError`s that name the entry (`where`: the path of keys inside
`joints:`), so the scene loader can point at the line."""

from __future__ import annotations

import numpy as np

from engine.physics import constraints as cons
from engine.physics.joints_live import HOLD, Owners, cones_of, entries, limits_of, motor_of, refresh, springs_of


class JointLoadError(ValueError):
    """A joints entry that cannot load: `where` the keys inside `joints:` (e.g. (3, "motor"))."""

    def __init__(self, where: tuple, message: str) -> None:
        super().__init__(message)
        self.where = where


def load_joints(w, specs: list) -> float:
    """Every JointSpec of `specs` into World `w` (bodies by name, "world" for none);
    returns how far off the start pose was (m: above HOLD, the bodies were moved onto
    the joints). Raises JointLoadError for a bad entry, ValueError where the joints
    cannot all hold at once."""
    bodies = w.bodies
    index = {nm: i for i, nm in enumerate(bodies.names)}
    rows, hinge_limits, springs, cones, owner = [], [], [], [], ([], [], [], [])
    ends = []
    for i, s in enumerate(specs):
        for side in (s.a, s.b):
            if side != "world" and side not in index:
                raise JointLoadError((i,), f"joints.{i}: no rigid body named '{side}'")
        ia, ib = (-1 if side == "world" else index[side] for side in (s.a, s.b))
        if ia < 0 and ib < 0:
            raise JointLoadError((i,), f"joints.{i}: a joint needs at least one body")
        ends.append((ia, ib))
        mine, spring, limit, cone = entries(s, ia, ib)
        rows += mine
        owner[0].extend([i] * len(mine))
        for store, got, mark in ((springs, spring, owner[1]), (hinge_limits, limit, owner[2]), (cones, cone, owner[3])):
            if got is not None:
                store.append(got)
                mark.append(i)
    joints = cons.from_rows(rows, bodies.x, bodies.q)
    off = 0.0
    if len(rows):
        if np.any(joints.length[joints.kind == cons.DISTANCE] <= 0):
            raise JointLoadError((), "joints: a distance joint of zero length")
        off = float(np.abs(cons.violation(joints, bodies.x, bodies.q)).max())
        if off > HOLD:  # start from the nearest pose where they hold (a step from here could explode)
            _hold(w, joints, off)
    w.joints = joints
    w.params.springs = springs_of(springs, bodies)
    w.limits = limits_of(hinge_limits, bodies)
    w.cone_limits = cones_of(cones, bodies)
    w.owners = Owners(*(np.array(o, dtype=int) for o in owner), dict(enumerate(specs)), len(specs))
    refresh(w)
    for i, s in enumerate(specs):
        if s.motor is not None:
            try:
                motor_of(w, i, s, *ends[i])
            except ValueError as exc:
                raise JointLoadError((i, "motor"), f"joints.{i}: {exc}") from None
    return off if off > HOLD else 0.0


def _hold(w, joints: cons.Joints, off: float) -> None:
    """The bodies onto `joints` (the nearest pose where all hold), or ValueError."""
    from engine.physics.integrators import Params, project_positions
    from engine.physics.joint_pattern import quiet

    with quiet():
        project_positions(w.bodies, joints, Params(np.zeros(3), max_iterations=100))
    left = np.abs(cons.violation(joints, w.bodies.x, w.bodies.q)).max()
    if not left < HOLD:
        raise ValueError(f"physics: the joints cannot all hold at once (off by {off:.3g} m in the start "
                         f"pose, {left:.3g} after projecting); check their anchors and lengths")
