"""Time steps for bodies under gravity, damping and joints.

- `rattle` (the default): velocity Verlet with the constraints enforced exactly, as
  RATTLE does: half kick, drift, a SHAKE projection of positions back onto the
  constraints (Newton iterations on the Lagrange multipliers, corrections along the old
  Jacobian), half kick, and a projection of velocities onto the constraints' tangent
  space. Joint gaps stay at round-off, energy does not drift (it is symplectic for point
  masses), and the period error is second order in the step.
- `damped_euler`: the seed's Physics::DampedEulerIntegrate: Witkin's constraint forces
  from J W J^T lambda = -Jdot qdot - J W Q - ks C - kd Cdot, then forward Euler, then
  velocity damping v *= (1 - damping h). Plain forward Euler gains energy; give it
  damping.
- `symplectic_euler`: the same forces, velocities updated before positions.
- `rk4`: classic Runge-Kutta on the same equations of motion.

Rotations: q <- exp(h w / 2) q with w in the world frame; torques include the gyroscopic
term -w x (I w).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from engine.math import quat
from engine.physics.bodies import Bodies
from engine.physics.constraints import Joints, jacobian, violation
from engine.system import log


@dataclass
class Params:
    gravity: np.ndarray
    damping: float = 0.0       # linear and angular velocity damping, 1/s
    ks: float = 0.0            # Baumgarte stiffness (Witkin integrators), 1/s^2
    kd: float = 0.0            # Baumgarte damping, 1/s
    tolerance: float = 1e-12   # SHAKE: metres of constraint violation
    max_iterations: int = 25
    extra_force: np.ndarray | None = None    # (N, 3) applied forces this step (mouse spring)
    extra_torque: np.ndarray | None = None   # (N, 3)


_warned = {"singular": False}


def rotate_by(q: np.ndarray, rotvec: np.ndarray) -> np.ndarray:
    """q turned by the world-frame rotation vector `rotvec` (N, 3)."""
    angle = np.linalg.norm(rotvec, axis=1)
    axis = rotvec / np.where(angle > 0, angle, 1.0)[:, None]
    half = 0.5 * angle[:, None]
    dq = np.concatenate([axis * np.sin(half), np.cos(half)], axis=1)
    return quat.normalize(quat.mul(dq, q))


def mass_matrix_inverse(b: Bodies, q: np.ndarray | None = None) -> sp.csr_matrix:
    """W: the block-diagonal inverse mass matrix over [v, w] of every body."""
    n = len(b)
    iw = b.inv_inertia_world(q)
    blocks = np.zeros((n, 6, 6))
    blocks[:, 0, 0] = blocks[:, 1, 1] = blocks[:, 2, 2] = b.inv_mass
    blocks[:, 3:, 3:] = iw
    base = 6 * np.arange(n)[:, None, None]
    rows = np.broadcast_to(base + np.arange(6)[None, :, None], blocks.shape)
    cols = np.broadcast_to(base + np.arange(6)[None, None, :], blocks.shape)
    return sp.csr_matrix((blocks.reshape(-1), (rows.reshape(-1), cols.reshape(-1))), shape=(6 * n, 6 * n))


def forces(b: Bodies, p: Params, v: np.ndarray, w: np.ndarray, damping: bool = True):
    """Gravity and (unless the integrator damps by itself) damping forces; gyroscopic
    and damping torques."""
    c = p.damping if damping else 0.0
    f = b.mass[:, None] * p.gravity[None, :] - c * b.mass[:, None] * v
    iw = b.inertia_world()
    lw = np.einsum("nij,nj->ni", iw, w)
    tau = -np.cross(w, lw) - c * lw
    if p.extra_force is not None:
        f = f + p.extra_force
        tau = tau + p.extra_torque
    return f, tau


def _factor(a):
    """A solver for the constraint system a (sparse LU); a singular or over-constrained
    system is regularised with one warning instead of failing."""
    a = a.tocsc()
    try:
        with np.errstate(all="ignore"):
            return spla.splu(a).solve
    except RuntimeError:
        if not _warned["singular"]:
            log.warning("physics: the constraint system is singular or over-constrained; regularised")
            _warned["singular"] = True
        eps = 1e-9 * max(float(np.abs(a.diagonal()).max()), 1e-30)
        return spla.splu((a + eps * sp.identity(a.shape[0], format="csc")).tocsc()).solve


def _solve(a, rhs: np.ndarray) -> np.ndarray:
    """Solve the constraint system a x = rhs once (see _factor)."""
    if a.shape[0] == 0:
        return np.zeros(0)
    return np.atleast_1d(_factor(a)(rhs))


def _apply(b: Bodies, x, q, v, w, delta: np.ndarray, h: float):
    """Move positions by a generalised displacement and the velocities to match."""
    d = delta.reshape(-1, 6)
    x = x + d[:, :3]
    q = rotate_by(q, d[:, 3:])
    return x, q, v + d[:, :3] / h, w + d[:, 3:] / h


def rattle(b: Bodies, j: Joints, p: Params, h: float) -> int:
    """One RATTLE step; returns the SHAKE iterations used."""
    n = len(b)
    moving = (b.inv_mass > 0)[:, None]
    f, tau = forces(b, p, b.v, b.w)
    iw = b.inv_inertia_world()
    v = b.v + 0.5 * h * b.inv_mass[:, None] * f
    w = b.w + 0.5 * h * np.einsum("nij,nj->ni", iw, tau)
    x = b.x + h * v * moving
    q = rotate_by(b.q, h * w * moving)
    iters = 0
    if len(j.kind):
        # SHAKE: corrections along the old Jacobian, J_old W J_old^T factorised once and
        # reused (a frozen Newton matrix); a step that would make things worse is halved
        wm = mass_matrix_inverse(b)
        j_old = jacobian(j, b.x, b.q, n)
        wjt = (wm @ j_old.T).tocsr()
        lu = _factor(j_old @ wjt)
        c = violation(j, x, q)
        for iters in range(1, p.max_iterations + 1):  # noqa: B007
            if np.abs(c).max() < p.tolerance:
                break
            mu = lu(-c)
            step = 1.0
            while True:
                x2, q2, v2, w2 = _apply(b, x, q, v, w, wjt @ (step * mu), h)
                c2 = violation(j, x2, q2)
                if np.abs(c2).max() < np.abs(c).max() or step < 1e-3:
                    break
                step *= 0.5
            x, q, v, w, c = x2, q2, v2, w2, c2
    b.x, b.q = x, q
    f, tau = forces(b, p, v, w)
    iw = b.inv_inertia_world()
    v = v + 0.5 * h * b.inv_mass[:, None] * f
    w = w + 0.5 * h * np.einsum("nij,nj->ni", iw, tau)
    b.v, b.w = v * moving, w * moving
    if len(j.kind):
        project_velocities(b, j)
    return iters


def project_velocities(b: Bodies, j: Joints) -> None:
    """Velocities onto the joints' tangent space (J u = 0), the least change in the
    mass-weighted norm (RATTLE's second projection)."""
    n = len(b)
    jn = jacobian(j, b.x, b.q, n)
    wm = mass_matrix_inverse(b)
    u = np.concatenate([b.v, b.w], axis=1).reshape(-1)
    mu = _solve((jn @ wm @ jn.T).tocsr(), -(jn @ u))
    u = (u + wm @ (jn.T @ mu)).reshape(-1, 6)
    b.v, b.w = u[:, :3], u[:, 3:]


def constraint_accelerations(b: Bodies, j: Joints, p: Params, damping_force: bool = True):
    """Witkin: accelerations (N, 3) and angular accelerations (N, 3) with the constraint
    forces from J W J^T lambda = -Jdot qdot - J W Q - ks C - kd Cdot."""
    n = len(b)
    f, tau = forces(b, p, b.v, b.w, damping_force)
    wm = mass_matrix_inverse(b)
    big_q = np.concatenate([f, tau], axis=1).reshape(-1)
    u = np.concatenate([b.v, b.w], axis=1).reshape(-1)
    if len(j.kind):
        jac = jacobian(j, b.x, b.q, n)
        eps = 1e-7
        xs = b.x + eps * b.v
        qs = rotate_by(b.q, eps * b.w)
        jdot_u = (jacobian(j, xs, qs, n) @ u - jac @ u) / eps
        c = violation(j, b.x, b.q)
        rhs = -jdot_u - jac @ (wm @ big_q) - p.ks * c - p.kd * (jac @ u)
        lam = _solve((jac @ wm @ jac.T).tocsr(), rhs)
        big_q = big_q + jac.T @ lam
    acc = (wm @ big_q).reshape(-1, 6)
    return acc[:, :3], acc[:, 3:]


def damped_euler(b: Bodies, j: Joints, p: Params, h: float) -> int:
    a, alpha = constraint_accelerations(b, j, p, damping_force=False)
    moving = (b.inv_mass > 0)[:, None]
    b.x = b.x + h * b.v * moving
    b.q = rotate_by(b.q, h * b.w * moving)
    b.v = (b.v + h * a) * max(0.0, 1.0 - p.damping * h) * moving
    b.w = (b.w + h * alpha) * max(0.0, 1.0 - p.damping * h) * moving
    return 0


def symplectic_euler(b: Bodies, j: Joints, p: Params, h: float) -> int:
    a, alpha = constraint_accelerations(b, j, p)
    moving = (b.inv_mass > 0)[:, None]
    b.v = (b.v + h * a) * moving
    b.w = (b.w + h * alpha) * moving
    b.x = b.x + h * b.v
    b.q = rotate_by(b.q, h * b.w)
    return 0


def rk4(b: Bodies, j: Joints, p: Params, h: float) -> int:
    """Classic fourth-order Runge-Kutta on Witkin's constrained equations of motion (use
    Baumgarte ks / kd: the constraints are only held at the acceleration level)."""
    from dataclasses import replace

    moving = (b.inv_mass > 0)[:, None]
    x0, q0, v0, w0 = b.x.copy(), b.q.copy(), b.v.copy(), b.w.copy()

    def deriv(x, q, v, w):
        s = replace(b, x=x, q=q, v=v, w=w)
        a, alpha = constraint_accelerations(s, j, p)
        return v * moving, w * moving, a * moving, alpha * moving

    k1 = deriv(x0, q0, v0, w0)
    k2 = deriv(x0 + 0.5 * h * k1[0], rotate_by(q0, 0.5 * h * k1[1]), v0 + 0.5 * h * k1[2], w0 + 0.5 * h * k1[3])
    k3 = deriv(x0 + 0.5 * h * k2[0], rotate_by(q0, 0.5 * h * k2[1]), v0 + 0.5 * h * k2[2], w0 + 0.5 * h * k2[3])
    k4 = deriv(x0 + h * k3[0], rotate_by(q0, h * k3[1]), v0 + h * k3[2], w0 + h * k3[3])

    def combine(i):
        return (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) / 6.0

    b.x = x0 + h * combine(0)
    b.q = rotate_by(q0, h * combine(1))  # the averaged angular velocity, as one turn
    b.v = v0 + h * combine(2)
    b.w = w0 + h * combine(3)
    return 0


INTEGRATORS = {"rattle": rattle, "damped_euler": damped_euler, "symplectic_euler": symplectic_euler, "rk4": rk4}
