"""Continuous collision: a body whose motion bound over a step, |dx| + |turn| r_max,
exceeds its inner radius (a sphere's or capsule's radius, a box's smallest half extent)
is swept from where it started the step to where it ended, against the fixed bodies (and
the sleeping ones, held fixed), the floor, and for a body marked `bullet` the moving
bodies too (at their poses at the step's end). Where the sweep meets one, the body is
put back at the first touch (its time of impact, as Box2D v3 does for fast bodies
against static ones), keeping its velocity, so this step's contact solve stops it there.

A sphere's sweep is its centre as a point against each target grown by its radius: a
box (or a capsule's bounding box) by slabs in its own frame, a sphere by its radius;
targets it starts inside are left to the contacts. A box or capsule (its bounding box)
is advanced conservatively (Erin Catto's "Continuous Collision"), turning as it spins, by
the separating-axis gaps of engine.physics.separation. Only fast bodies are swept, so a
pile or a ragdoll costs one comparison per body.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.math import quat
from engine.physics.bodies import Bodies
from engine.physics.collide import Colliders
from engine.physics.separation import floor_gap, gaps_to, targets
from engine.physics.shapes import BOX, CAPSULE, MARGIN, SPHERE

TOUCH = 0.5 * MARGIN   # metres: conservative advancement stops this close (inside the contacts' reach)
SLOP = 0.2             # of its inner radius: how much deeper a body already touching may go in a step
MAX_TURN = 0.25 * np.pi  # radians a step: the most a body put back at its impact may turn
ADVANCE_STEPS = 64     # at most this many advances per body and step (then it stops where it got)


def outer_radius(c: Colliders, k: np.ndarray | None = None) -> np.ndarray:
    """Each body's farthest point from its centre (a box's half diagonal; bodies k, or all)."""
    kind, half, radius, height = ((c.kind, c.half, c.radius, c.height) if k is None
                                  else (c.kind[k], c.half[k], c.radius[k], c.height[k]))
    box = np.linalg.norm(half, axis=1) if len(kind) else np.zeros(0)
    return np.where(kind == BOX, box, np.where(kind == CAPSULE, 0.5 * height + radius,
                                               np.where(kind == SPHERE, radius, 0.0)))


@njit(cache=True)
def maybe_fast(kind, half, radius, height, inv_mass, x, x0, q, q0, w, h, turning, no_ids, no_radii):
    """The bodies that may be fast this step, by one cheap bound per body: a shaped moving
    body whose travel |dx| plus (where it is `turning`, not a sphere) the larger of its
    short turn from q0 and |w| h, times its farthest point from its centre, exceeds its
    inner radius. Where both angles are under a radian, as for every body let through,
    the wound turn is the short angle, so the bound holds. Returns those bodies and their
    inner radii and outer ones (outer_radius), which the sweep goes on with; where none
    is fast, the empty `no_ids`, `no_radii` given (handed back as they are: cheaper than
    three new arrays, every sub-step)."""
    out = np.empty(len(kind), dtype=np.int64)
    inners, outers = np.empty(len(kind)), np.empty(len(kind))
    count = 0
    for i in range(len(kind)):
        k = kind[i]
        if k < 0 or inv_mass[i] <= 0.0:
            continue
        if k == BOX:
            inner = min(half[i, 0], half[i, 1], half[i, 2])
        elif k == SPHERE or k == CAPSULE:
            inner = radius[i]
        else:
            continue
        outer = outer_of(kind, half, radius, height, i)
        if inner <= 0.0:
            continue
        d0, d1, d2 = x[i, 0] - x0[i, 0], x[i, 1] - x0[i, 1], x[i, 2] - x0[i, 2]
        bound = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if turning[i] and k != SPHERE and outer > 0.0 and bound <= inner:
            dot = abs(q[i, 0] * q0[i, 0] + q[i, 1] * q0[i, 1] + q[i, 2] * q0[i, 2] + q[i, 3] * q0[i, 3])
            spun = np.sqrt(w[i, 0] ** 2 + w[i, 1] ** 2 + w[i, 2] ** 2) * h
            bound += max(2.0 * np.arccos(min(dot, 1.0)), spun) * outer
        if bound > inner:
            out[count], inners[count], outers[count] = i, inner, outer
            count += 1
    if count == 0:
        return no_ids, no_radii, no_radii
    return out[:count], inners[:count], outers[:count]


@njit(cache=True)
def outer_of(kind, half, radius, height, i) -> float:
    """Body i's farthest point from its centre (outer_radius's rule, compiled): a box's half
    diagonal, a capsule's half height plus radius, a sphere's radius, 0 for no shape."""
    k = kind[i]
    if k == BOX:
        return np.sqrt(half[i, 0] ** 2 + half[i, 1] ** 2 + half[i, 2] ** 2)
    if k == CAPSULE:
        return 0.5 * height[i] + radius[i]
    if k == SPHERE:
        return radius[i]
    return 0.0


def fast_args(c: Colliders, inv_mass: np.ndarray, x: np.ndarray, x0: np.ndarray, q: np.ndarray, q0: np.ndarray | None,
              w: np.ndarray, h: float, turning: np.ndarray) -> tuple:
    """maybe_fast's arguments for bodies moved from (x0, q0) to (x, q) with angular
    velocity w this step of h, the bodies whose turn is swept `turning` (turning_mask)."""
    return (c.kind, c.half, c.radius, c.height, inv_mass, x, x0, q, q if q0 is None else q0, w, float(h), turning,
            _NO_IDS, _NO_RADII)


def turning_mask(n: int, q0: np.ndarray | None, jointed: np.ndarray | None) -> np.ndarray:
    """Which of n bodies the sweep turns back too: all where a start orientation is given,
    none where not, and never a jointed body."""
    return np.full(n, q0 is not None) if jointed is None or q0 is None else ~jointed


def turn(q0: np.ndarray, q1: np.ndarray, spin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each body's turn over the step, q1 = exp(axis * angle) q0 (world frame): the unit
    axis (N, 3) and the angle (N,), wound the way `spin` (its angular velocity times the
    step) points, so a body turning more than half a turn a step is not swept backwards."""
    rel = quat.mul(q1, quat.conj(q0))
    rel *= np.where(rel[:, 3:] < 0.0, -1.0, 1.0)
    size = np.linalg.norm(rel[:, :3], axis=1)
    axis = rel[:, :3] / np.where(size > 0.0, size, 1.0)[:, None]
    angle = 2.0 * np.arctan2(size, rel[:, 3])
    along = np.einsum("ij,ij->i", spin, axis)
    return axis, angle + 2.0 * np.pi * np.round((along - angle) / (2.0 * np.pi))


def sweep(c: Colliders, b: Bodies, x0: np.ndarray, q0: np.ndarray | None = None, h: float = 0.0,
          jointed: np.ndarray | None = None) -> np.ndarray:
    """Put each fast body of `b` (moved from pose `x0`, `q0` this step of `h` s) back at
    its first touch; returns the indices of the bodies moved back. A body is fast where
    its motion bound |dx| + |turn| r_max exceeds its inner radius (a sphere's turning is
    not motion). Jointed bodies are swept along their travel only: turning one body of a
    ragdoll back alone would wrench its joints and limits open."""
    turning = turning_mask(len(b.x), q0, jointed)
    fast, inner_of, outers = maybe_fast(*fast_args(c, b.inv_mass, b.x, x0, b.q, q0, b.w, h, turning))
    if len(fast):
        near = _near(c, b, x0, fast, outers)
        fast, inner_of, outers = fast[near], inner_of[near], outers[near]
    if not len(fast):   # the usual step: nothing fast, nothing more to make
        return fast
    d = b.x - x0
    inner = np.zeros(len(d))
    inner[fast] = inner_of
    travel = np.sqrt(np.einsum("ij,ij->i", d, d))
    axis, angle = np.zeros((len(d), 3)), np.zeros(len(d))
    if q0 is not None:   # the wound turn only for the few that may be fast
        axis[fast], angle[fast] = turn(q0[fast], b.q[fast], b.w[fast] * h)
    spin = np.zeros(len(d))
    spin[fast] = np.where(c.kind[fast] == SPHERE, 0.0, np.abs(angle[fast]) * outers)
    hit = []
    for i in fast.tolist():
        swept_turn = q0 is not None and c.kind[i] != SPHERE and turning[i]
        if not swept_turn:
            t = _first_touch(c, b, i, x0[i], d[i], inner[i])
        else:
            t = advance(c, b, i, x0[i], q0[i], axis[i] * angle[i], travel[i] + spin[i], SLOP * inner[i])
        if t < 1.0:
            b.x[i] = x0[i] + t * d[i]
            if swept_turn:
                b.q[i] = _turned(q0[i], axis[i] * angle[i], t)
                _cap_spin(b, i, h)
            hit.append(i)
    return np.array(hit, dtype=int)


_NO_IDS, _NO_RADII = np.zeros(0, dtype=np.int64), np.zeros(0)   # shared: empty arrays cannot change in place


def _near(c: Colliders, b: Bodies, x0: np.ndarray, fast: np.ndarray, outer: np.ndarray) -> np.ndarray:
    """Which fast bodies (their outer radii `outer`) may meet something this step
    (near_mask, compiled); the sweep of any other finds nothing, so a fast chain in the
    air costs no per-body sweep."""
    bullet, floor, collisions, margin = near_args(c)
    return near_mask(c.kind, c.half, c.radius, c.height, b.inv_mass, bullet, floor, collisions, x0, b.x, fast, outer,
                     margin)


def near_args(c: Colliders) -> tuple:
    """near_mask's flags and margin for these shapes: (bullets, floor, collisions, margin)."""
    return c.bullet, c.floor, c.collisions, MARGIN


@njit(cache=True)
def near_mask(kind, half, radius, height, inv_mass, bullet, floor, collisions, x0, x, fast, outer, margin):
    """Per fast body (`fast`, their outer radii `outer`, moved from x0 to x): a bullet
    always; any other where the box around its swept bounding sphere (grown by `margin`)
    reaches the floor (where `floor`) or, where bodies collide, a fixed or sleeping
    body's bounding sphere (outer_radius), those listed once."""
    targets = np.empty(len(kind), dtype=np.int64)
    reach = np.empty(len(kind))
    count = 0
    for k in range(len(kind)):
        if not collisions or kind[k] < 0 or inv_mass[k] != 0.0:
            continue
        reach[count] = outer_of(kind, half, radius, height, k)
        targets[count] = k
        count += 1
    out = np.zeros(len(fast), dtype=np.bool_)
    lo, hi = np.empty(3), np.empty(3)
    for t in range(len(fast)):
        i = fast[t]
        r = outer[t] + margin
        for e in range(3):
            lo[e] = min(x0[i, e], x[i, e]) - r
            hi[e] = max(x0[i, e], x[i, e]) + r
        if bullet[i] or (floor and lo[1] <= 0.0):
            out[t] = True
            continue
        for m in range(count):
            k, rt = targets[m], reach[m]
            if (lo[0] <= x[k, 0] + rt and hi[0] >= x[k, 0] - rt and lo[1] <= x[k, 1] + rt and hi[1] >= x[k, 1] - rt
                    and lo[2] <= x[k, 2] + rt and hi[2] >= x[k, 2] - rt):
                out[t] = True
                break
    return out


def _cap_spin(b: Bodies, i: int, h: float) -> None:
    """A body put back at its impact turns at most MAX_TURN a step from there (Box2D v3
    caps every body so): pivoting faster about the touching corner, its contacts cannot
    see the rest of it coming, and it would be put back at once, step after step."""
    speed = float(np.linalg.norm(b.w[i]))
    if h > 0.0 and speed * h > MAX_TURN:
        b.w[i] *= MAX_TURN / (speed * h)


def _turned(q0: np.ndarray, phi: np.ndarray, t: float) -> np.ndarray:
    """q0 turned by the fraction t of the rotation vector phi (world frame)."""
    size = float(np.linalg.norm(phi))
    if size == 0.0:
        return q0.copy()
    return quat.normalize(quat.mul(quat.from_axis_angle(phi / size, t * size), q0))


def _half(c: Colliders, js: np.ndarray) -> np.ndarray:
    """(M, 3) half extents of boxes holding each shape: a box's own, a sphere's cube, a
    capsule's bounding box in its frame (its axis along local y)."""
    r = c.radius[js][:, None]
    cap = np.concatenate([r, 0.5 * c.height[js][:, None] + r, r], axis=1)
    return np.where((c.kind[js] == BOX)[:, None], c.half[js], np.where((c.kind[js] == CAPSULE)[:, None], cap,
                                                                     np.repeat(r, 3, axis=1)))


def advance(c: Colliders, b: Bodies, i: int, p0: np.ndarray, q0: np.ndarray, phi: np.ndarray, bound: float,
            slop: float) -> float:
    """Conservative advancement of body i (its bounding box) from (p0, q0) to its pose now,
    the centre moved linearly and the orientation turned by t phi: t steps by the least gap over
    `bound` (no point of the body moves further than that over the whole step) until a
    gap is under its stop. A target apart at the start (separating-axis gap at least
    TOUCH) stops it at TOUCH; one touching or overlapping at the start (and the floor)
    is measured along its fixed face axes and stops it `slop` deeper than it started.
    Returns that t, or 1 if it gets through."""
    p1 = b.x[i].copy()
    ha = _half(c, np.array([i]))[0]
    js = _targets(c, b, i)
    boxes = targets(b.x[js], quat.to_matrix(b.q[js]), _half(c, js))   # their rotations laid out once, not per advance

    def gaps(t: float) -> tuple[np.ndarray, np.ndarray]:
        """Each target's separating-axis gap and face-axis gap (the floor's last) at t."""
        xa = p0 + t * (p1 - p0)
        ra = quat.to_matrix(_turned(q0, phi, t)[None])[0]
        g = gaps_to(xa, ra, ha, boxes)
        sat, face = g.max(axis=1), g[:, 3:6].max(axis=1)
        if c.floor:
            ground = floor_gap(xa, ra, ha)
            sat, face = np.append(sat, ground), np.append(face, ground)
        return sat, face

    sat, face = gaps(0.0)
    apart = sat >= TOUCH
    stop = np.where(apart, TOUCH, face - slop)
    if not len(stop):
        return 1.0
    t = 0.0
    for _ in range(ADVANCE_STEPS):
        left = np.where(apart, sat, face) - stop
        least = float(left.min())
        if least <= 0.0 or (t > 0.0 and least < 0.25 * TOUCH):
            return t
        t += least / bound
        if t >= 1.0:
            return 1.0
        sat, face = gaps(t)
    return t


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
        best = min(best, _boxes(b.x[box], quat.to_matrix(b.q[box]), _half(c, box) + r, p0, d))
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
