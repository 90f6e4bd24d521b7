"""The motors of a sub-step: their rows (engine.physics.rows, kind MOTOR) built from the
pose after the integrator (`prepare`), taken into the system of the direct island they
are in (engine.physics.coupled_kernel: one solve with its contacts, limits and joints),
the rest solved together through the joints' projection by the one solver
(engine.physics.solver; `rest`); their impulses act over the next sub-step's drift.
The model is in engine.physics.motors; the loops over rows are compiled
(engine.physics.motor_kernel)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.physics import rows as rw
from engine.physics.bodies import pad_q
from engine.physics.motors import Motors, MotorTable, hinge_angle

_UNIT = np.array([0.0, 0.0, 0.0, 1.0])


def table(m: Motors) -> MotorTable:
    """The specs as arrays, kept on `m` until a motor is added, removed or changed (which
    set m.table to None)."""
    if m.table is not None:
        return m.table
    specs = m.specs
    pos = np.array([s.velocity is None for s in specs], dtype=bool)
    goal_q = np.array([s.target if s.target is not None else _UNIT for s in specs]).reshape(-1, 4)
    angle = np.array([0.0 if not (h and p) else s.angle if s.angle is not None
                      else float(hinge_angle(ax, r, s.target))
                      for s, h, p, ax, r in zip(specs, m.hinge, pos, m.axis_b, m.rest, strict=True)])
    spin = np.zeros((len(specs), 3))
    for i, s in enumerate(specs):
        if s.velocity is not None:
            spin[i] = s.velocity if not np.isscalar(s.velocity) else float(s.velocity) * m.axis_b[i]
    m.table = MotorTable(pos=pos, goal_q=goal_q, angle=angle, spin=spin,
                         k=np.array([s.stiffness or 0.0 for s in specs]),
                         c=np.array([np.nan if s.velocity is not None and s.damping is None else (s.damping or 0.0)
                                     for s in specs]),
                         limit=np.array([np.inf if s.max_torque is None else s.max_torque for s in specs]))
    return m.table


def rows_of(m: Motors, q: np.ndarray, h: float) -> tuple[rw.Rows, np.ndarray]:
    """The motors' rows for orientations q at sub-step h, and each row's motor: a hinge's
    one about its axis, a ball joint's three along the world axes (compiled:
    engine.physics.motor_kernel.rows)."""
    from engine.physics.motor_kernel import rows

    t = table(m)
    f = np.ascontiguousarray
    owner, axes, target, soft, hi = rows(f(m.a, dtype=np.int64), f(m.b, dtype=np.int64), f(m.hinge, dtype=bool),
                                         f(m.axis_b, dtype=float), f(m.rest, dtype=float), pad_q(q), t.angle,
                                         t.goal_q, t.spin, t.k, t.c, t.pos, t.limit, float(h))
    r = rw.empty(len(owner))
    r.kind[:] = rw.MOTOR
    r.body[:, 0], r.body[:, 1] = m.a[owner], m.b[owner]
    r.jac[:, 0, 3:], r.jac[:, 1, 3:] = axes, -axes   # about the axis, side b with a minus
    r.target, r.soft, r.hi, r.lo = target, soft, hi, -hi
    return r, owner


def kernel_args(m: Motors) -> tuple:
    """The motors as motor_kernel.stage takes them (with the one solver's settings); no
    motors: arrays of none, of the same types. Kept on `m` with the table they were made
    from (a change makes a new table; set_motors' targets, written into it in place,
    reach them)."""
    t = table(m)
    if m.kernel is not None and m.kernel[0] is t:
        return m.kernel[1]
    from engine.physics import solver

    f = np.ascontiguousarray
    m.kernel = t, (f(m.a, dtype=np.int64), f(m.b, dtype=np.int64), f(m.hinge, dtype=bool),
                   f(m.axis_b, dtype=float), f(m.rest, dtype=float), f(t.angle, dtype=float),
                   f(t.goal_q, dtype=float), f(t.spin, dtype=float), f(t.k, dtype=float), f(t.c, dtype=float),
                   f(t.pos, dtype=bool), f(t.limit, dtype=float), solver.REGULARISE, solver.ITERATIONS,
                   solver.TOLERANCE)
    return m.kernel[1]


def loads(w) -> np.ndarray:
    """The loads (N + 1, 6) over the coming drift that the motors' rows balance: gravity
    and the caller's forces for this sub-step (the mouse spring); none (0, 6) where there
    is no motor."""
    if not len(w.motors):
        return _NO_LOADS
    b = w.bodies
    n = len(b)
    force = np.zeros((n + 1, 6))
    force[:n, :3] = b.mass[:, None] * w.params.gravity
    if w.params.extra_force is not None:
        force[:n, :3] += w.params.extra_force
        force[:n, 3:] += w.params.extra_torque
    return force


_NO_LOADS = np.zeros((0, 6))


@dataclass
class MotorRows:
    """A sub-step's motors' rows (motor_kernel.prepared's tuple, `args`) and which of them
    a direct island took into its system (`took` (R,), their impulses `lam`), for `rest`."""

    args: tuple
    took: np.ndarray
    lam: np.ndarray

    @classmethod
    def of(cls, args: tuple) -> MotorRows:
        """Rows none of which an island has taken yet."""
        count = len(args[0])
        return cls(args, np.zeros(count, dtype=bool), np.zeros(count))


def driven(w) -> np.ndarray:
    """(N,) bool: the bodies a motor of World `w` moves (either side, fixed bodies not)."""
    b, m = w.bodies, w.motors
    out = np.zeros(len(b), dtype=bool)
    out[m.a] = True
    out[m.b[m.b >= 0]] = True
    return out & (b.inv_mass > 0)


NO_ROWS = (np.zeros(0, dtype=np.int64), np.zeros((0, 2), dtype=np.int64), np.zeros((0, 2, 6)), np.zeros(0),
           np.zeros(0), np.zeros(0), np.zeros((0, 6, 0)), 0.0)
"""motor_kernel.prepared's rows where there are no motors, of its types (read, never written)."""


def prepare(w, h: float, joints=None) -> MotorRows | None:
    """The motors' rows of World `w` for sub-step h at the pose after the integrator,
    through the projection of `joints` (None: the World's; the step passes those with a
    body awake, engine.physics.awake), the loads' half kick folded in: one compiled call
    (motor_kernel.prepared; a world without joints: prepared_free). None: no motors."""
    if not len(w.motors):
        return None
    from engine.physics import motor_kernel as mk

    b = w.bodies
    args = kernel_args(w.motors)
    joints = w.joints if joints is None else joints
    if len(joints.kind):
        from engine.physics.joint_solver import JointSolver

        js = JointSolver.of(joints, len(b))
        rows = mk.prepared(args, js.cons, js.pat, js.kept, js.body(b), loads(w), float(h))
        js.warn()
    else:
        f = np.ascontiguousarray
        rows = mk.prepared_free(args, f(b.q, dtype=float), f(b.inertia, dtype=float), f(b.inv_mass, dtype=float),
                                loads(w), float(h))
    return MotorRows.of(rows)


def rest(w, rows: MotorRows | None) -> None:
    """The motors' rows no direct island took solved by the one solver and their impulses
    applied (motor_kernel.rest); every motor's torque set from its rows' impulses."""
    if rows is None:
        return
    from engine.physics import motor_kernel as mk

    m, b = w.motors, w.bodies
    args = kernel_args(m)
    u, m.torque = mk.rest(rows.args, rows.took, rows.lam, np.concatenate([b.v, b.w], axis=1),
                          np.ascontiguousarray(b.inv_mass, dtype=float), len(m), *args[12:])
    b.v, b.w = u[:, :3].copy(), u[:, 3:].copy()


def drive(w, h: float, joints=None) -> None:
    """The motors' stage where no contact solve comes between (a world without shapes):
    `prepare` then `rest` on every row."""
    rest(w, prepare(w, h, joints))
