"""Continuous collision: a body that moved further in one step than its own inner radius
(a sphere's or capsule's radius, a box's smallest half extent) is swept from where it
started the step to where it ended, against the fixed bodies (and the sleeping ones, held
fixed), the floor, and for a body marked `bullet` the moving bodies too (at their poses
at the step's end). Where the sweep meets one, the body is put back at the first touch
(its time of impact, as Box2D v3 does for fast bodies against static ones), keeping its
velocity and orientation, so this step's contact solve stops or bounces it there.

The sweep is the body's centre as a point against each target grown by the moving body's
inner radius: a box (or a capsule's bounding box) by slabs in its own frame, a sphere by
its radius. Targets it starts inside are left to the contacts. Only fast bodies are
swept, so a pile or a ragdoll costs one comparison per body.
"""

from __future__ import annotations

import numpy as np

from engine.math import quat
from engine.physics.bodies import Bodies
from engine.physics.collide import Colliders
from engine.physics.shapes import BOX, CAPSULE, SPHERE


def inner_radius(c: Colliders) -> np.ndarray:
    """(N,) the radius of the largest sphere about each body's centre inside its shape."""
    box = np.min(c.half, axis=1) if len(c.kind) else np.zeros(0)
    return np.where(c.kind == BOX, box, np.where((c.kind == SPHERE) | (c.kind == CAPSULE), c.radius, 0.0))


def sweep(c: Colliders, b: Bodies, x0: np.ndarray) -> np.ndarray:
    """Put each fast body of `b` (moved from `x0` this step) back at its first touch;
    returns the indices of the bodies moved back."""
    inner = inner_radius(c)
    d = b.x - x0
    travel = np.sqrt(np.einsum("ij,ij->i", d, d))
    fast = np.flatnonzero((c.kind >= 0) & (b.inv_mass > 0) & (travel > inner) & (inner > 0))
    hit = []
    for i in fast.tolist():
        t = _first_touch(c, b, i, x0[i], d[i], inner[i])
        if t < 1.0:
            b.x[i] = x0[i] + t * d[i]
            hit.append(i)
    return np.array(hit, dtype=int)


def _targets(c: Colliders, b: Bodies, i: int) -> np.ndarray:
    """The bodies body i is swept against: shaped, not itself, not joined or grouped with
    it; fixed (or asleep) ones only, unless i is a bullet."""
    ok = c.kind >= 0
    if not c.collisions:
        return np.zeros(0, dtype=int)
    ok[i] = False
    if not c.bullet[i]:
        ok &= b.inv_mass == 0
    if c.group[i] >= 0:
        ok &= c.group != c.group[i]
    out = np.flatnonzero(ok)
    if c.skip:
        out = np.array([j for j in out.tolist() if (min(i, j), max(i, j)) not in c.skip], dtype=int)
    return out


def _first_touch(c: Colliders, b: Bodies, i: int, p0: np.ndarray, d: np.ndarray, r: float) -> float:
    """The least fraction t in [0, 1) of the step at which body i's centre, moving from p0
    by d, comes within r of a target (of the floor: its centre at height r); 1 if none."""
    best = 1.0
    if c.floor and d[1] < 0.0 and p0[1] >= r:
        t = (r - p0[1]) / d[1]
        best = min(best, t) if t >= 0.0 else best
    js = _targets(c, b, i)
    if not len(js):
        return best
    sph = js[c.kind[js] == SPHERE]
    if len(sph):
        best = min(best, _spheres(b.x[sph] - p0, c.radius[sph] + r, d))
    box = js[c.kind[js] != SPHERE]
    if len(box):
        half = np.where((c.kind[box] == CAPSULE)[:, None],
                        np.stack([c.radius[box], 0.5 * c.height[box] + c.radius[box], c.radius[box]], axis=1),
                        c.half[box])
        best = min(best, _boxes(b.x[box], quat.to_matrix(b.q[box]), half + r, p0, d))
    return best


def _spheres(rel: np.ndarray, reach: np.ndarray, d: np.ndarray) -> float:
    """First t in [0, 1) with |t d - rel| = reach, for centres starting outside."""
    aa = float(d @ d)
    bb = rel @ d
    cc = np.einsum("ij,ij->i", rel, rel) - reach * reach
    disc = bb * bb - aa * cc
    ok = (cc > 0.0) & (disc >= 0.0) & (bb > 0.0)
    if not ok.any() or aa <= 0.0:
        return 1.0
    t = (bb[ok] - np.sqrt(disc[ok])) / aa
    t = t[(t >= 0.0) & (t < 1.0)]
    return float(t.min()) if len(t) else 1.0


def _boxes(x: np.ndarray, rot: np.ndarray, half: np.ndarray, p0: np.ndarray, d: np.ndarray) -> float:
    """First t in [0, 1) at which p0 + t d enters an oriented box (slabs in its frame),
    for a start outside it."""
    p = np.einsum("mji,mj->mi", rot, p0 - x)
    v = np.einsum("mji,j->mi", rot, d)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - p) / v
        t2 = (half - p) / v
    still = v == 0.0
    lo = np.where(still, np.where(np.abs(p) <= half, -np.inf, np.inf), np.minimum(t1, t2))
    hi = np.where(still, np.where(np.abs(p) <= half, np.inf, -np.inf), np.maximum(t1, t2))
    enter, leave = lo.max(axis=1), hi.min(axis=1)
    inside = np.all(np.abs(p) <= half, axis=1)
    ok = ~inside & (enter <= leave) & (enter >= 0.0) & (enter < 1.0)
    return float(enter[ok].min()) if ok.any() else 1.0
