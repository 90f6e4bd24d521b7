"""The motors' stage of a sub-step: their rows (engine.physics.rows, kind MOTOR) built
from the pose now, solved together through the joints' projection by the one solver
(engine.physics.solver), the impulses applied before the integrator moves the bodies.
The model is in engine.physics.motors."""

from __future__ import annotations

import numpy as np

from engine.math import quat
from engine.physics import rows as rw
from engine.physics.bodies import pad_q
from engine.physics.motors import Motors, MotorTable, hinge_angle

_UNIT = np.array([0.0, 0.0, 0.0, 1.0])


def _log(q: np.ndarray) -> np.ndarray:
    """Rotation vectors (M, 3) of unit quaternions, the short way round."""
    q = np.where(q[:, 3:] < 0.0, -q, q)
    s = np.linalg.norm(q[:, :3], axis=1)
    angle = 2.0 * np.arctan2(s, q[:, 3])
    scale = np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 2.0)
    return q[:, :3] * scale[:, None]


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
    one about its axis, a ball joint's three along the world axes."""
    t = table(m)
    qp = pad_q(q)
    qa, qb = qp[m.a], qp[m.b]
    rel = quat.mul(quat.conj(qb), qa)
    hinge = np.flatnonzero(m.hinge)
    ball = np.flatnonzero(~m.hinge)
    owner = np.concatenate([hinge, np.repeat(ball, 3)])
    axes = np.concatenate([quat.rotate(qb[hinge], m.axis_b[hinge]), np.tile(np.eye(3), (len(ball), 1))])
    err = np.concatenate([
        np.angle(np.exp(1j * (hinge_angle(m.axis_b[hinge], m.rest[hinge], rel[hinge]) - t.angle[hinge]))),
        quat.rotate(qb[ball], _log(quat.mul(rel[ball], quat.conj(t.goal_q[ball])))).reshape(-1)])
    spin_w = quat.rotate(qb, t.spin)
    spin = np.concatenate([np.einsum("ik,ik->i", spin_w[hinge], axes[:len(hinge)]), spin_w[ball].reshape(-1)])
    k, c, pos = t.k[owner], t.c[owner], t.pos[owner]
    rigid = np.isnan(c)
    denom = np.where(pos, h * k + c, 1.0)
    r = rw.empty(len(owner))
    r.kind[:] = rw.MOTOR
    r.a, r.b = m.a[owner].astype(np.int64), m.b[owner].astype(np.int64)
    r.ang_a, r.ang_b = axes, -axes
    r.target = np.where(pos, -err * k / denom, spin)
    r.soft = np.where(pos, 1.0 / (h * denom), np.where(rigid, 0.0, 1.0 / (h * np.where(rigid, 1.0, c))))
    r.hi = t.limit[owner] * h
    r.lo = -r.hi
    return r, owner


def drive(w, h: float) -> None:
    """Solve the motors' rows of World `w` for sub-step h and apply their impulses."""
    from engine.physics.solver import solve_rows

    m, b = w.motors, w.bodies
    n = len(b)
    rows, owner = rows_of(m, b.q, h)
    cols = rw.responses(rows, b.inv_mass, b.inv_inertia_world())
    if len(w.joints.kind):
        from engine.physics.integrators import project_columns

        cols = project_columns(b, w.joints, cols)
    force = np.zeros((n + 1, 6))
    force[:n, :3] = b.mass[:, None] * w.params.gravity
    if w.params.extra_force is not None:
        force[:n, :3] += w.params.extra_force
        force[:n, 3:] += w.params.extra_torque
    # the rows' speed over the coming drift: now, plus the half kick of the loads
    speed = rw.velocities(rows, b.v, b.w) + 0.5 * h * np.einsum("nkr,nk->r", cols, force)
    lam = solve_rows(rows, rw.apply_columns(rows, cols), speed)
    du = cols @ lam
    moving = (b.inv_mass > 0)[:, None]
    b.v = b.v + du[:n, :3] * moving
    b.w = b.w + du[:n, 3:] * moving
    torque = np.zeros((len(m), 3))
    np.add.at(torque, owner, lam[:, None] * rows.ang_a / h)
    m.torque = torque
