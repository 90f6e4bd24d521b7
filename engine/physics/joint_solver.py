"""The joints' compiled solver for one set of joints over N bodies: their arrays and
pattern (the factor's shape included) in the form the kernels take (engine.physics.joint_kernels, rattle_kernel), and
the last J W J^T factorised, kept from one call to the next (a sub-step's velocity
projection, the contacts' projections in between, the next sub-step's SHAKE all start
from it while the jointed bodies have not moved). Built once per Joints and body count
(`of`), with the step's loads, springs and splitting in the kernels' form kept beside
it until one of them is replaced; RATTLE's sub-step, the velocity and position
projections and the projection of impulse columns run through it."""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from engine.physics import joint_pattern
from engine.physics.bodies import Bodies
from engine.physics.constraints import Joints, arrays, row_bodies

_I = np.int64
_SAID = {"compiling": False}   # the cold-cache line said this run (as joint_pattern's singular warning)
ACCEPT = 1e-9   # metres: a SHAKE that ends above its tolerance but under this (or the tolerance) is accepted


class JointSolver:
    """One set of joints' kernel arguments and kept system."""

    def __init__(self, j: Joints, n_bodies: int) -> None:
        self.pattern = p = joint_pattern.pattern(row_bodies(j), n_bodies)
        self.cons = arrays(j)
        self.pat = _kernel_pattern(p)
        self.jointed = p.jointed.astype(_I)
        r = p.rows
        self.kept = (np.zeros((n_bodies, 3)), np.zeros((n_bodies, 4)), np.zeros((r, 2, 6)), np.zeros((r, 2, 6)),
                     np.zeros(p.factor.nnz), np.zeros(2, dtype=_I))
        self._inputs: tuple | None = None   # inputs()'s: (damping, the sources' objects, the kernels' tuples)
        if not _SAID["compiling"] and not kernels_cached():
            from engine.core.system import log

            _SAID["compiling"] = True   # once a run: a World's add_joint builds a solver for each new set of joints
            j.cache["announced"] = True   # the contacts' direct solve says nothing more (contacts._announce)
            log.warning("physics: compiling the joint solver's kernels (numba; once per checkout, 20 s to six "
                        "minutes with the contact kernels a jointed scene needs)")

    @classmethod
    def of(cls, j: Joints, n_bodies: int) -> JointSolver:
        """The solver kept with the joints, built on first use."""
        key = ("solver", n_bodies)
        if key not in j.cache:
            j.cache[key] = cls(j, n_bodies)
        return j.cache[key]

    def body(self, b: Bodies, x=None, q=None, v=None, w=None) -> tuple:
        """The bodies' kernel tuple (state arrays default to the bodies' own)."""
        return (_f(b.x if x is None else x), _f(b.q if q is None else q), _f(b.v if v is None else v),
                _f(b.w if w is None else w), _f(b.inv_mass), _f(b.mass), _f(b.inertia), self.jointed)

    def warn(self, outcome: int = 0) -> None:
        """The singular-system warning (once per run), where a factorisation regularised:
        one the kept flags hold (then cleared) or `outcome`."""
        flags = self.kept[5]
        if flags[1]:
            outcome, flags[1] = max(outcome, int(flags[1])), 0
        if outcome:
            joint_pattern.singular()

    def inputs(self, p, split) -> tuple:
        """The step's inputs that stay put from call to call (the loads, springs and the
        splitting in the kernels' form), kept on the solver and made again only where one
        of their sources is another object (or the damping another number) than last time;
        arrays already of the kernels' type are passed as they are, so edits in place
        carry through."""
        sp = p.springs
        key = (p.gravity, p.extra_force, p.extra_torque, sp, split,
               *(() if sp is None else tuple(getattr(sp, f.name) for f in fields(sp))))
        old = self._inputs
        if (old is None or old[0] != float(p.damping) or len(old[1]) != len(key)
                or any(a is not b for a, b in zip(old[1], key, strict=True))):
            n = self.pattern.n_bodies
            zero = np.zeros((n, 3))
            load = (_f(p.gravity), np.array([float(p.damping)]),
                    zero if p.extra_force is None else _f(p.extra_force),
                    zero if p.extra_torque is None else _f(p.extra_torque))
            parts = (load, _springs(sp), (split.order, split.sign[:, 2].copy(), split.iso, split.c_lo, split.c_hi))
            self._inputs = old = (float(p.damping), key, parts)
        return old[2]

    def step(self, b: Bodies, p, split, h: float, may_split: bool):
        """One RATTLE sub-step of h (engine.physics.rattle_kernel.step) from the bodies'
        state; returns (x, q, v, w) or None where SHAKE failed and `may_split`, and the
        SHAKE iterations."""
        from engine.physics import rattle_kernel as rk

        args = self.step_args(b, p, split, h, may_split)
        iters, _, done, outcome = rk.step(*args)
        self.warn(outcome)
        return (args[-4:] if done else None), int(iters)

    def step_args(self, b: Bodies, p, split, h: float, may_split: bool) -> tuple:
        """rattle_kernel.step's arguments for a sub-step of h from the bodies' state, the
        last four the new arrays (x, q, v, w) it writes the step's end into."""
        n = len(b)
        load, springs, splitting = self.inputs(p, split)
        return (self.cons, self.pat, self.kept, self.body(b), load, springs, splitting, p.rotation == "first_order", h,
                float(p.tolerance), int(p.max_iterations), ACCEPT, may_split, np.empty((n, 3)), np.empty((n, 4)),
                np.empty((n, 3)), np.empty((n, 3)))

    def projection_args(self, b: Bodies, p) -> tuple:
        """rattle_kernel.project_positions' arguments after the joints and bodies (as a
        compiled caller passes them on): the pattern, the kept system, the bodies' masses,
        the jointed bodies, the tolerance and the most iterations."""
        return self.pat, self.kept, _f(b.mass), self.jointed, float(p.tolerance), int(p.max_iterations)

    def project_velocities(self, b: Bodies) -> None:
        """b.v, b.w onto the joints' tangent space (in place on fresh arrays)."""
        from engine.physics import rattle_kernel as rk

        b.v, b.w = np.array(b.v, dtype=float), np.array(b.w, dtype=float)
        rk.project_velocities(self.cons, self.pat, self.kept, self.body(b))
        self.warn()

    def project_positions(self, b: Bodies, tolerance: float, iterations: int) -> None:
        """b.x, b.q back onto the joints by chord Newton steps (rattle_kernel.project_positions),
        the kept system factored where they start."""
        from engine.physics import rattle_kernel as rk

        b.x, b.q = np.array(b.x, dtype=float), np.array(b.q, dtype=float)
        _, outcome = rk.project_positions(self.cons, self.pat, self.kept, self.body(b), tolerance, iterations)
        self.warn(int(outcome))

    def system(self, b: Bodies):
        """The blocks J and W J^T at the bodies' configuration now and solve(rhs) with
        J W J^T (in row order)."""
        from engine.physics import joint_kernels as jk
        from engine.physics import rattle_kernel as rk

        rk.ensure(self.cons, self.pat, self.kept, self.body(b))
        self.warn()

        def solve(rhs: np.ndarray) -> np.ndarray:
            rhs = np.ascontiguousarray(rhs, dtype=float)
            if rhs.ndim == 2:
                return np.stack([solve(col) for col in rhs.T], axis=1)
            out = np.empty(len(rhs))
            jk.solve(self.pat, self.kept[4], rhs, out)
            return out

        return self.kept[2], self.kept[3], solve

    def project_columns(self, b: Bodies, cols: np.ndarray) -> np.ndarray:
        """Velocity changes (N + 1, 6, C) (engine.physics.motor_kernel.responses) onto the joints'
        tangent space at the bodies' configuration now, (I - W J^T (J W J^T)^-1 J) cols, as
        a new array (compiled: engine.physics.joint_kernels.project_columns)."""
        from engine.physics import joint_kernels as jk
        from engine.physics import rattle_kernel as rk

        rk.ensure(self.cons, self.pat, self.kept, self.body(b))
        self.warn()
        out = np.array(cols, dtype=np.float64, order="C")
        jk.project_columns(self.pat, self.kept[2], self.kept[3], self.kept[4], out)
        return out

    def times(self, jb: np.ndarray, u: np.ndarray) -> np.ndarray:
        """J u (R,) of the blocks jb for generalised velocities u (N, 6)."""
        from engine.physics import joint_kernels as jk

        out = np.empty(len(jb))
        jk.times(self.pat[jk.BODY], _f(jb), _f(u), out)
        return out

    def spread(self, wjb: np.ndarray, lam: np.ndarray) -> np.ndarray:
        """W J^T lam (N, 6) from the weighted blocks."""
        from engine.physics import joint_kernels as jk

        out = np.zeros((self.pattern.n_bodies, 6))
        jk.spread(self.pat[jk.BODY], _f(wjb), _f(lam), 1.0, out)
        return out


NO_PROJECTION = (tuple(np.zeros(0, dtype=_I) for _ in range(12)),   # projection_args' form with no joints
                 (np.zeros((0, 3)), np.zeros((0, 4)), np.zeros((0, 2, 6)), np.zeros((0, 2, 6)), np.zeros(0),
                  np.zeros(2, dtype=_I)), np.zeros(0), np.zeros(0, dtype=_I), 0.0, 0)


def kernels_cached() -> bool:
    """Whether numba's cache holds the compiled RATTLE step (engine.physics.kernel_cache)."""
    from engine.physics import rattle_kernel as rk
    from engine.physics.kernel_cache import cached

    return cached(rk.step)


def _kernel_pattern(p: joint_pattern.Pattern) -> tuple:
    """The pattern in the kernels' form: 12 int64 arrays in the order joint_kernels names
    (WHERE, the pairs FI to FSJ, their SLOT, BODY, the factor's shape COLPTR to ROWPOS)."""
    f = p.factor
    arrays = (f.where, *p.pairs, p.slot, p.body, f.colptr, f.rowidx, f.rowptr, f.rowcol, f.rowpos)
    return tuple(np.ascontiguousarray(a, dtype=_I) for a in arrays)


def _springs(s) -> tuple:
    """The springs' kernel tuple (empty arrays where there are none)."""
    if s is None or not len(s):
        return (np.zeros(0, dtype=_I), np.zeros(0, dtype=_I), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0),
                np.zeros(0), np.zeros(0))
    return (_i(s.a), _i(s.b), _f(s.ra), _f(s.rb), _f(s.length), _f(s.stiffness), _f(s.damping))


def _f(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def _i(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=_I)
