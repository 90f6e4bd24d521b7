"""The motors' stage of a sub-step: their rows (engine.physics.rows, kind MOTOR) built
from the pose now, solved together through the joints' projection by the one solver
(engine.physics.solver), the impulses applied before the integrator moves the bodies.
The model is in engine.physics.motors; the loops over rows are compiled
(engine.physics.motor_kernel)."""

from __future__ import annotations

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


def drive(w, h: float, joints=None) -> None:
    """Solve the motors' rows of World `w` for sub-step h and apply their impulses, through
    the projection of `joints` (None: the World's; the step passes those with a body
    awake, engine.physics.awake): motor_kernel.stage on the joints' solver, one compiled
    call (a world without joints: `prepare` and `impulses`, no projection)."""
    from engine.physics import motor_kernel as mk

    m, b = w.motors, w.bodies
    args = kernel_args(m)
    joints = w.joints if joints is None else joints
    if len(joints.kind):
        from engine.physics.joint_solver import JointSolver

        js = JointSolver.of(joints, len(b))
        b.v, b.w, m.torque = mk.stage(args, js.cons, js.pat, js.kept, js.body(b), loads(w), float(h))
        js.warn()
        return
    f = np.ascontiguousarray
    owner, body, jac, target, soft, hi, cols = mk.prepare(*args[:12], float(h), f(b.q, dtype=float),
                                                          f(b.inertia, dtype=float), f(b.inv_mass, dtype=float))
    u, m.torque = mk.impulses(body, jac, cols, np.concatenate([b.v, b.w], axis=1), loads(w), float(h), target, soft,
                              hi, owner, len(m), *args[12:], f(b.inv_mass, dtype=float))
    b.v, b.w = u[:, :3].copy(), u[:, 3:].copy()
