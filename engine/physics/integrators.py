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
  damping. Even damped, its energy cannot fall on every step: on an oscillation it gains
  about h^2 w^2 E per step at every phase while damping takes 2 c h KE, nothing at a
  turning point. With c > h w^2 / 2 it falls from each turning point to the next.
- `symplectic_euler`: the same forces, velocities updated before positions.
- `rk4`: classic Runge-Kutta on the same equations of motion.

Rotations in `rattle`: the kicks act on the world angular momentum L (torques, without
a gyroscopic term) and the drift turns each body by the exact flows of a symplectic
splitting of the free rigid body (engine.physics.free_rotation: Dullweber, Leimkuhler
and McLachlan 1997), which leaves L as it is; SHAKE's corrections add their angular
impulses J^T mu / h to L, as they add J^T mu / h to the momenta (and turn q by h I^-1 of
that impulse, the flow's first-order response, so the joints hold exactly where the step
ends). A free body keeps L to round-off and its energy to O(h^2) (a symmetric top
exactly). Chosen over NO_SQUISH (Miller et al. 2002), whose free part is the same kind
of splitting, because its sub-flows here act on the stored quaternion and L directly (no
4-vector conjugate momenta to convert each step) and the symmetric-top split makes the
common case (spheres, capsules, square boxes) exact; docs/physics_rotation.md.
`Params.rotation = "first_order"` keeps the old update (q <- exp(h w / 2) q, gyroscopic
torque -w x (I w) as a force) for comparison; the other integrators use it too. Every
linear system of the joints (J W J^T) is solved on the pattern fixed at load
(engine.physics.joint_pattern: sparse, O(n) on a tree of joints). With joints, RATTLE's sub-step is one compiled call
(engine.physics.joint_solver, rattle_kernel): at a chain's or a ragdoll's size numpy's
cost per call was the whole bill.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from engine.math import quat
from engine.math.vec import cross
from engine.physics import free_rotation
from engine.physics.bodies import Bodies
from engine.physics.constraints import Joints, blocks, violation
from engine.physics.springs import forces as spring_forces


@dataclass
class Params:
    gravity: np.ndarray
    damping: float = 0.0       # linear and angular velocity damping, 1/s
    ks: float = 0.0            # Baumgarte stiffness (Witkin integrators), 1/s^2
    kd: float = 0.0            # Baumgarte damping, 1/s
    tolerance: float = 1e-10   # SHAKE: metres of constraint violation
    max_iterations: int = 25
    springs: object | None = None            # engine.physics.springs.Springs
    extra_force: np.ndarray | None = None    # (N, 3) applied forces this step (mouse spring)
    extra_torque: np.ndarray | None = None   # (N, 3)
    rotation: Literal["splitting", "first_order"] = "splitting"  # rattle's; the old one kept for comparison


def rotate_by(q: np.ndarray, rotvec: np.ndarray) -> np.ndarray:
    """q turned by the world-frame rotation vector `rotvec` (N, 3), renormalised (the
    RATTLE kernel's compiled turn, body by body)."""
    from engine.physics.rattle_kernel import rotate_all

    return rotate_all(np.ascontiguousarray(q, dtype=np.float64), np.ascontiguousarray(rotvec, dtype=np.float64))


def forces(b: Bodies, p: Params, v: np.ndarray, w: np.ndarray, damping: bool = True,
           momentum: np.ndarray | None = None):
    """Gravity and (unless the integrator damps by itself) damping forces; gyroscopic
    and damping torques. Given the angular momentum (the splitting's own variable, whose
    free flow carries the gyroscopic effect exactly), the gyroscopic torque is left out,
    and the torque is None where there is none (so a free body's L is not even touched)."""
    c = p.damping if damping else 0.0
    f = b.mass[:, None] * p.gravity[None, :] - c * b.mass[:, None] * v
    if momentum is None:
        lw = np.einsum("nij,nj->ni", b.inertia_world(), w)
        tau = -cross(w, lw) - c * lw
    else:
        tau = -c * momentum if c else None
    if p.springs is not None and len(p.springs):
        fs, ts = spring_forces(p.springs, b.x, b.q, v, w)
        f, tau = f + fs, ts if tau is None else tau + ts
    if p.extra_force is not None:
        f = f + p.extra_force
        tau = p.extra_torque if tau is None else tau + p.extra_torque
    return f, tau


MAX_SPLITS = 8  # a step whose SHAKE fails is redone as two half steps, at most this deep
RETRY = 64      # steps between tries of a coarser split after one was needed


def rattle(b: Bodies, j: Joints, p: Params, h: float) -> int:
    """One RATTLE step of h; returns the SHAKE iterations used.

    Where the positions cannot be brought back onto the joints along the old Jacobian, the
    step is redone as two half steps, recursively. That happens when a link turns fast
    (the whip), and when a long chain's tension makes its links' sideways swing faster
    than the step resolves (a link under tension T swings at about sqrt(2 T l / I), 490
    rad/s at the top of a 200-link chain: over 2 / h at h = 1/240 s). The split that was
    needed is remembered and a coarser one retried every RETRY steps, so a chain that
    needs half steps does not pay for failing first each time. All of it depends only on
    the state: runs stay bit-identical."""
    level = split_level(j)
    tries = count_step(j)
    if level and tries % RETRY == 0:
        level -= 1
    n = 2 ** level
    iters, deepest = 0, level
    for _ in range(n):
        i, d = _rattle(b, j, p, h / n, level)
        iters, deepest = iters + i, max(deepest, d)
    j.cache["level"] = deepest
    return iters


def split_level(j: Joints) -> int:
    """The split `rattle` remembers for these joints (0: steps run whole; k: as 2^k parts)."""
    return j.cache.get("level", 0)


def count_step(j: Joints, steps: int = 1) -> int:
    """`steps` more steps of these joints counted (rattle's, or whole ones its caller made
    itself: engine.physics.step's compiled calls); returns the count (the retries' clock)."""
    j.cache["tries"] = tries = j.cache.get("tries", 0) + steps
    return tries


def _rattle(b: Bodies, j: Joints, p: Params, h: float, depth: int) -> tuple[int, int]:
    """One RATTLE step (split in two while SHAKE fails); returns the iterations and the
    deepest split used. With joints it is one compiled call (engine.physics.rattle_kernel
    .step), also where every joint of a jointed world sleeps (engine.physics.awake marks
    that set `compiled`: a sixth of the numpy path's cost for a ball rolling on); without,
    the kicks and the drift are a few vectorised numpy calls, and a world without joints
    (a pile, a tumbling box) loads no kernels for them."""
    if len(j.kind) or j.cache.get("compiled", False):
        from engine.physics.joint_solver import JointSolver

        out, iters = JointSolver.of(j, len(b)).step(b, p, split_of(b, j), h, depth < MAX_SPLITS)
        if out is None:
            i1, d1 = _rattle(b, j, p, 0.5 * h, depth + 1)
            i2, d2 = _rattle(b, j, p, 0.5 * h, depth + 1)
            return iters + i1 + i2, max(d1, d2)
        b.x, b.q, b.v, b.w = out
        return iters, depth
    moving = (b.inv_mass > 0)[:, None]
    split = None if p.rotation == "first_order" else split_of(b, j)
    x, q, v, w, lm = _kick_drift(b, p, h, moving, split)
    b.x, b.q = x, q
    v, w = _kick(b, p, h, v, w, lm, moving)
    b.v, b.w = v * moving, w * moving
    return 0, depth


def split_of(b: Bodies, j: Joints) -> free_rotation.Split:
    """The free-rotation splitting of the bodies' moments, kept with the joints (made
    again where a moment changed: their bytes compared, a tenth of np.array_equal's cost)."""
    split = j.cache.get("split")
    if split is None or split.key.tobytes() != np.asarray(b.inertia, dtype=float).tobytes():
        j.cache["split"] = split = free_rotation.Split(b.inertia)
    return split


def _inv_moments(b: Bodies, moving: np.ndarray) -> np.ndarray:
    """Inverse principal moments (N, 3), zero for a body that does not move."""
    return np.where(moving, 1.0 / b.inertia, 0.0)


def _kick_drift(b: Bodies, p: Params, h: float, moving: np.ndarray, split: free_rotation.Split | None):
    """The first half kick and the drift: positions and orientations at the step's end, the
    half-step velocities, and with the splitting the half-step angular momenta (then the
    angular velocities returned are zero: SHAKE adds only its corrections to them)."""
    if split is None:
        f, tau = forces(b, p, b.v, b.w)
        v = b.v + 0.5 * h * b.inv_mass[:, None] * f
        w = b.w + 0.5 * h * np.einsum("nij,nj->ni", b.inv_inertia_world(), tau)
        return b.x + h * v * moving, rotate_by(b.q, h * w * moving), v, w, None
    r = quat.to_matrix(b.q)
    lb = b.inertia * np.einsum("nji,nj->ni", r, b.w)
    lm = np.einsum("nij,nj->ni", r, lb)
    f, tau = forces(b, p, b.v, b.w, momentum=lm)
    v = b.v + 0.5 * h * b.inv_mass[:, None] * f
    if tau is not None:
        lm = lm + 0.5 * h * tau
        lb = np.einsum("nji,nj->ni", r, lm)
    q = np.where(moving, free_rotation.turn(b.q, lb, lm, split, h), b.q)
    return b.x + h * v * moving, q, v, np.zeros_like(v), lm


def _kick(b: Bodies, p: Params, h: float, v, w, lm, moving: np.ndarray):
    """The second half kick at the step's end configuration (the bodies' present one)."""
    if lm is None:
        f, tau = forces(b, p, v, w)
        v = v + 0.5 * h * b.inv_mass[:, None] * f
        return v, w + 0.5 * h * np.einsum("nij,nj->ni", b.inv_inertia_world(), tau)
    r, inv = quat.to_matrix(b.q), _inv_moments(b, moving)
    springs = p.springs is not None and len(p.springs)
    f, tau = forces(b, p, v, free_rotation.velocity(r, lm, inv) if springs else None, momentum=lm)
    v = v + 0.5 * h * b.inv_mass[:, None] * f
    return v, free_rotation.velocity(r, lm if tau is None else lm + 0.5 * h * tau, inv)


def project_positions(b: Bodies, j: Joints, p: Params) -> None:
    """Positions back onto the joints after something else moved them (the contacts'
    push-out): chord Newton steps (engine.physics.rattle_kernel.project_positions),
    velocities untouched."""
    if len(j.kind):
        from engine.physics.joint_solver import JointSolver

        JointSolver.of(j, len(b)).project_positions(b, p.tolerance, p.max_iterations)


class Reprojection:
    """`project_positions(b, j, p)` as a callable (the contacts' `reproject`), which can
    also hand a compiled caller what the projection takes (`kernel_args`), so a sub-step
    whose contacts are solved in one compiled call puts its joints back in that call."""

    def __init__(self, b: Bodies, j: Joints, p: Params) -> None:
        self.b, self.j, self.p = b, j, p

    def __call__(self) -> None:
        project_positions(self.b, self.j, self.p)

    def kernel_args(self) -> tuple | None:
        """(pattern, kept system, masses, jointed bodies, tolerance, iterations) of the joints'
        solver (engine.physics.rattle_kernel.project_positions' own), or None without joints."""
        if not len(self.j.kind):
            return None
        from engine.physics.joint_solver import JointSolver

        return JointSolver.of(self.j, len(self.b)).projection_args(self.b, self.p)

    def warn(self, outcome: int) -> None:
        """The singular-system warning where the compiled caller's projection regularised."""
        from engine.physics.joint_solver import JointSolver

        JointSolver.of(self.j, len(self.b)).warn(int(outcome))


def project_velocities(b: Bodies, j: Joints) -> None:
    """Velocities onto the joints' tangent space (J u = 0), the least change in the
    mass-weighted norm (RATTLE's second projection)."""
    from engine.physics.joint_solver import JointSolver

    JointSolver.of(j, len(b)).project_velocities(b)


def constraint_accelerations(b: Bodies, j: Joints, p: Params, damping_force: bool = True):
    """Witkin: accelerations (N, 3) and angular accelerations (N, 3) with the constraint
    forces from J W J^T lambda = -Jdot qdot - J W Q - ks C - kd Cdot."""
    f, tau = forces(b, p, b.v, b.w, damping_force)
    iw = b.inv_inertia_world()
    acc = np.concatenate([b.inv_mass[:, None] * f, np.einsum("nij,nj->ni", iw, tau)], axis=1)  # W Q
    if len(j.kind):
        from engine.physics.joint_solver import JointSolver

        s = JointSolver.of(j, len(b))
        jb, wjb, solve = s.system(b)
        u = np.concatenate([b.v, b.w], axis=1)
        eps = 1e-7
        ju = s.times(jb, u)
        jdot_u = (s.times(blocks(j, b.x + eps * b.v, rotate_by(b.q, eps * b.w)), u) - ju) / eps
        c = violation(j, b.x, b.q)
        lam = solve(-jdot_u - s.times(jb, acc) - p.ks * c - p.kd * ju)
        acc = acc + s.spread(wjb, lam)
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
