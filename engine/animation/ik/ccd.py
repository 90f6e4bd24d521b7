"""Cyclic coordinate descent as the seed's AnimationManager::SolveIK describes it: one
compiled implementation (ccd_kernels.py) for one chain or many of one shape.

For each joint in priority order, the joint turns about vcurr x vdest (vcurr: joint to
end effector, vdest: joint to target) by `damping` times the angle between them,
pre-multiplying its current rotation, i.e. a turn in the parent's frame; a result beyond
the joint's limit is slerped back to the limit (chain.py). The seed expresses both vectors
in the joint's parent space; the angle between them is the same in any frame and their
cross product turns with the frame, so both are measured in model space, where the
effector and the target already are, and only the turn's axis is carried into the
parent's space, where the turn is applied (tests/test_hw3.py checks the pass against the
seed's pseudo-code written out in parent space with matrices). Cases the pseudo-code
leaves open, and what happens:
- effector (or target) on the joint itself (distance < eps): the pass stops, as the
  seed's "stop" says (the end effector, last in the list, always stops it);
- acos of a dot product just outside [-1, 1] by rounding: the angle is taken from
  tan(theta / 2) = |vcurr x vdest| / (|vcurr| |vdest| + vcurr . vdest) instead (halved on
  its tangent for a damping of 2^-m, the seed's 0.5 among them; atan2 of the same two
  numbers for any other damping): the same angle, always defined, accurate near 0 and pi
  where acos loses half its digits;
- parallel vectors (|vcurr x vdest| ~ 0): nothing to turn, the joint is skipped;
  opposite vectors: the turn axis is any axis perpendicular to vcurr;
- the axis is normalised before it builds the quaternion.
"""

from __future__ import annotations

import numpy as np

from engine.animation.ik.chain import Chain
from engine.math import small as sm

EPS = 1e-6


class CCDChains:
    """B chains of one shape in the flat arrays the compiled loop reads (see
    ccd_kernels.py): the caller owns them and reads the results from the views
    (`rotations`, `positions`, `effectors`); `targets`, `base_pos` and `base_rot` are
    views to write. Inputs are checked once, here."""

    def __init__(self, offsets, rest, limits, priority, rotations, base_pos, base_rot) -> None:
        from engine.animation.ik import ccd_kernels as kern

        rotations = np.asarray(rotations, dtype=np.float64)
        b, n = rotations.shape[:2]
        self.joints = kern.joints_table(np.asarray(offsets, dtype=np.float64).reshape(n, 3),
                                        np.asarray(rest, dtype=np.float64).reshape(n, 4),
                                        np.asarray(limits, dtype=np.float64).reshape(n))
        self.priority = np.asarray(priority, dtype=np.int64).reshape(-1)
        if self.priority.size and (self.priority.min() < 0 or self.priority.max() >= n):
            raise ValueError(f"priority must list joints 0 .. {n - 1}, got {self.priority.tolist()}")
        self.state = np.zeros((b, n, 11))
        self.frame = np.zeros((b, 10))
        self.rotations[...] = rotations.reshape(b, n, 4)
        self.base_pos[...] = np.asarray(base_pos, dtype=np.float64).reshape(b, 3)
        self.base_rot[...] = np.asarray(base_rot, dtype=np.float64).reshape(b, 4)
        self._solve = kern.solve

    @property
    def rotations(self) -> np.ndarray:
        """(B, n, 4) local rotations (what the solver changes)."""
        return self.state[:, :, 0:4]

    @property
    def positions(self) -> np.ndarray:
        """(B, n, 3) model-space joint positions."""
        return self.state[:, :, 4:7]

    @property
    def effectors(self) -> np.ndarray:
        """(B, 3) model-space end effectors."""
        return self.state[:, -1, 4:7]

    @property
    def targets(self) -> np.ndarray:
        return self.frame[:, 7:10]

    @property
    def base_pos(self) -> np.ndarray:
        return self.frame[:, 0:3]

    @property
    def base_rot(self) -> np.ndarray:
        return self.frame[:, 3:7]

    def solve(self, passes: int, damping: float = 0.5, tolerance: float = 0.0, pose_first: bool = True) -> int:
        """Up to `passes` passes for every chain (each stops within `tolerance` of its
        target; 0: never); `pose_first` re-poses every chain first. The most passes run."""
        if not 0 < damping <= 1:
            raise ValueError(f"damping must lie in (0, 1], got {damping}")
        return self._solve(self.joints, self.priority, self.state, self.frame, damping, passes, tolerance,
                           pose_first)

    def one_pass(self, damping: float) -> None:
        """One pass for every chain, from the positions they hold (current on entry)."""
        self._solve(self.joints, self.priority, self.state, self.frame, damping, 1, 0.0, False)


def of_chain(chain: Chain, target: sm.Vec) -> CCDChains:
    """A Chain (and its current positions, if any) as one CCDChains: its lists are read
    in one array each (the Chain's own data, already checked)."""
    one = CCDChains.__new__(CCDChains)
    one.joints = np.array([(*o, *r, c, s) for o, r, c, s in
                           zip(chain.offsets, chain.rest, chain.cos_limit, chain.sin_limit, strict=True)])
    one.priority = np.array(chain.priority, dtype=np.int64)
    if chain.positions:
        one.state = np.array([[(*q, *p, *w) for q, p, w in zip(chain.rotations, chain.positions, chain.world_rot,
                                                                strict=True)]])
    else:
        one.state = np.zeros((1, len(chain), 11))
        one.state[0, :, 0:4] = chain.rotations
    one.frame = np.array([(*chain.base_pos, *chain.base_rot, *target)], dtype=np.float64)
    from engine.animation.ik import ccd_kernels

    one._solve = ccd_kernels.solve
    return one


def _write_back(one: CCDChains, chain: Chain) -> None:
    rows = one.state[0].tolist()
    chain.rotations = [tuple(r[0:4]) for r in rows]
    chain.positions = [tuple(r[4:7]) for r in rows]
    chain.world_rot = [tuple(r[7:11]) for r in rows]


def ccd_pass(chain: Chain, target: sm.Vec, damping: float) -> None:
    """One pass over the priority list (chain.positions must be current on entry, and
    are current on return); the effector is left where the turns carried it."""
    one = of_chain(chain, target)
    one.one_pass(damping)
    _write_back(one, chain)


def solve(chain: Chain, target: sm.Vec, passes: int, damping: float = 0.5, tolerance: float = 1e-4) -> int:
    """Up to `passes` CCD passes from a fresh pose of the chain (stopping within
    `tolerance` m of the target); returns the passes run."""
    one = of_chain(chain, target)
    used = one.solve(passes, damping, tolerance)
    _write_back(one, chain)
    return used


def solve_many(offsets, rest, limits, priority, rotations, base_pos, base_rot, targets, damping: float,
               passes: int) -> np.ndarray:
    """`passes` passes (no early stop) for B chains of one shape; `rotations` (B, n, 4) is
    updated in place; returns the (B, 3) effectors."""
    many = CCDChains(offsets, rest, limits, priority, rotations, base_pos, base_rot)
    many.targets[...] = np.asarray(targets, dtype=np.float64).reshape(-1, 3)
    many.solve(passes, damping)
    rotations[...] = many.rotations
    return many.effectors.copy()
