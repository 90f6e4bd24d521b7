"""Finding contacts: the floor plane y = 0 and every pair of touching bodies.

Shapes: a sphere; a capsule (a segment along its local Y of length `height`, swept by
`radius`); a box (half extents). Pairs:
- sphere / capsule against sphere / capsule: the closest points of the two segments
  (a sphere is a segment of length 0), one point;
- box against sphere / capsule: the closest point of the box to the sphere's centre, for
  each end sphere of a capsule;
- box against box: the separating-axis test over the 15 axes, then clipping (compiled,
  many pairs at once: engine.physics.box_box);
- the floor: each box corner, each sphere's lowest point, each capsule end sphere's
  (compiled: engine.physics.floor_contacts).

Only the pairs the broadphase finds (engine.physics.broadphase: sweep and prune over each
shape's own bounds) are tested.

A contact is (body a, body b, point, normal, depth): the normal points from b towards a
(a is pushed along it), depth > 0 is overlap. b = -1 is the floor or the world. Bodies
joined by a joint never collide with each other (chain links overlap at their ends).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.math import quat
from engine.physics import box_box
from engine.physics.bodies import Bodies
from engine.physics.broadphase import SweepAndPrune
from engine.physics.islands import make as make_islands
from engine.physics.segments import round_pairs
from engine.physics.shapes import BOX, CAPSULE, MARGIN, SPHERE

__all__ = ["BOX", "CAPSULE", "MARGIN", "SPHERE", "Colliders", "Contacts", "find"]


@dataclass
class Colliders:
    kind: np.ndarray        # (N,) SPHERE / BOX / CAPSULE, -1 for none
    half: np.ndarray        # (N, 3) box half extents
    radius: np.ndarray      # (N,)
    height: np.ndarray      # (N,) capsule: distance between the end spheres
    friction: float = 0.5
    restitution: np.ndarray | None = None   # (N,) bounce; a pair bounces with the larger
    floor: bool = True
    skip: frozenset = frozenset()           # pairs (i, j), i < j, that never collide (joined, or `never`)
    never: frozenset = frozenset()          # pairs that never collide though not joined (a ragdoll's overlaps)
    group: np.ndarray | None = None         # (N,) bodies sharing a group >= 0 never collide
    collisions: bool = True                 # body-body contacts at all (the floor is `floor`)
    mu: np.ndarray | None = None            # (N,) each body's friction (None: `friction` for all)
    bullet: np.ndarray | None = None        # (N,) bool: continuous collision against moving bodies too

    def __post_init__(self) -> None:
        n = len(self.kind)
        if self.restitution is None:
            self.restitution = np.zeros(n)
        self.mu = np.full(n, float(self.friction)) if self.mu is None else np.asarray(self.mu, dtype=float)
        self.bullet = np.zeros(n, dtype=bool) if self.bullet is None else np.asarray(self.bullet, dtype=bool)
        self.group = np.full(n, -1, dtype=np.int64) if self.group is None else np.asarray(self.group, dtype=np.int64)
        self.broad = SweepAndPrune(n, self.skip)
        self.islands = make_islands(n)   # kept step to step (engine.physics.islands)
        self.cache: dict = {}   # the solver's: last step's impulses (warm start), contacts

    def __len__(self) -> int:
        return len(self.kind)

    def pair_friction(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Each contact's friction: the geometric mean of its two bodies' (Box2D's and
        Bullet's rule); against the floor or the world, the body's own with the world's
        (the rule compiled in engine.physics.contact_rules.pairs)."""
        from engine.physics.contact_rules import pairs

        f = np.ascontiguousarray
        return pairs(f(a, dtype=np.int64), f(b, dtype=np.int64), f(self.mu, dtype=np.float64), float(self.friction),
                     f(self.restitution, dtype=np.float64))[0]

    def candidates(self, b: Bodies, rot: np.ndarray, margin=MARGIN) -> np.ndarray:
        """The broadphase's pairs (P, 2), i < j: bounds (grown by `margin`) overlap, at least
        one of the two moves, not joined, not in one collision group."""
        if not self.collisions:
            return np.zeros((0, 2), dtype=np.int64)
        return self.broad.candidates(self.kind, self.half, self.radius, self.height, b.x, rot, margin, b.inv_mass,
                                     self.group)


@dataclass
class Contacts:
    a: np.ndarray       # (M,)
    b: np.ndarray       # (M,) -1: the floor / the world
    point: np.ndarray   # (M, 3)
    normal: np.ndarray  # (M, 3) from b towards a
    depth: np.ndarray   # (M,)

    def __len__(self) -> int:
        return len(self.a)


_NONE = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))


def no_contacts() -> Contacts:
    """No contacts (the empty arrays every empty answer shares: they cannot change in place)."""
    return Contacts(*_NONE)


def find(c: Colliders, b: Bodies, rot: np.ndarray | None = None) -> Contacts:
    """Every contact this step: the floor first (body order), then box-box pairs, then
    the other pairs (each in pair order): deterministic. A sleeping body counts as fixed,
    so two sleepers never touch anew. Without a box among the pairs (a ragdoll), the floor
    and the pairs come from one compiled call (floor_contacts.with_round_pairs)."""
    from engine.physics.floor_contacts import with_round_pairs

    if rot is None:
        rot = quat.to_matrix(b.q)
    pairs = c.candidates(b, rot)
    if not len(pairs) and not c.floor:   # nothing near anything (a hanging chain): no call at all
        return no_contacts()
    f = np.ascontiguousarray
    done, *found = with_round_pairs(c.floor, pairs, f(c.kind, dtype=np.int64), f(c.half, dtype=float),
                                    f(c.radius, dtype=float), f(c.height, dtype=float), f(b.inv_mass, dtype=float),
                                    f(b.x, dtype=float), f(rot, dtype=float), MARGIN)
    parts = [found]
    if not done:
        boxes = (c.kind[pairs[:, 0]] == BOX) & (c.kind[pairs[:, 1]] == BOX)
        if np.count_nonzero(boxes):
            axes = np.ascontiguousarray(np.swapaxes(rot, 1, 2))
            parts.append(box_box.find(np.ascontiguousarray(pairs[boxes]), np.ascontiguousarray(b.x), axes,
                                      np.ascontiguousarray(c.half, dtype=float)))
        rest = pairs[~boxes]
        if len(rest):
            parts.append(_round(c, b, rot, rest))
    parts = [p for p in parts if len(p[0])]
    if not parts:   # empty arrays cannot change in place, so every empty answer shares them
        return no_contacts()
    if len(parts) == 1:   # one kind of contact (the floor, or the pairs): its arrays as found
        return Contacts(*parts[0])
    return Contacts(*(np.concatenate([p[k] for p in parts]) for k in range(5)))


def floor(c: Colliders, b: Bodies, rot: np.ndarray):
    """Box corners, sphere bottoms and capsule end-sphere bottoms at or under y = 0 (within
    MARGIN), as arrays (a, b, point, normal, depth): boxes first, then the round bodies,
    each in body order (engine.physics.floor_contacts, compiled)."""
    from engine.physics.floor_contacts import contacts

    f = np.ascontiguousarray
    a, point, depth = contacts(f(c.kind, dtype=np.int64), f(c.half, dtype=float), f(c.radius, dtype=float),
                               f(c.height, dtype=float), f(b.inv_mass, dtype=float), f(b.x, dtype=float),
                               f(rot, dtype=float), MARGIN)
    normal = np.zeros((len(a), 3))
    normal[:, 1] = 1.0
    return a, np.full(len(a), -1, dtype=np.int64), point, normal, depth


def _round(c: Colliders, b: Bodies, rot: np.ndarray, rest: np.ndarray):
    """The pairs with a sphere or capsule as arrays (a, b, point, normal, depth), in pair
    order: sphere and capsule pairs in one compiled call (engine.physics.segments.
    round_pairs), a box against one by `_pair`."""
    paired = (c.kind[rest[:, 0]] != BOX) & (c.kind[rest[:, 1]] != BOX)
    if paired.all():   # no box among them (a ragdoll): round_pairs' answer is in pair order already
        r, p, n, d = round_pairs(rest, c.kind, np.ascontiguousarray(b.x), rot, c.radius, c.height, MARGIN, CAPSULE)
        return rest[r, 0], rest[r, 1], p, n, d
    rows, ab = [np.zeros(0, dtype=np.int64)], [np.zeros((0, 2), dtype=np.int64)]
    pts, nrm, dep = [np.zeros((0, 3))], [np.zeros((0, 3))], [np.zeros(0)]
    if paired.any():
        at = np.flatnonzero(paired)
        r, p, n, d = round_pairs(np.ascontiguousarray(rest[at]), c.kind, np.ascontiguousarray(b.x), rot, c.radius,
                                 c.height, MARGIN, CAPSULE)
        rows.append(at[r])
        ab.append(rest[at[r]])
        pts.append(p)
        nrm.append(n)
        dep.append(d)
    out: list[tuple[int, int, np.ndarray, np.ndarray, float]] = []
    for k in np.flatnonzero(~paired).tolist():
        before = len(out)
        _pair(c, b, rot, int(rest[k, 0]), int(rest[k, 1]), out)
        rows.append(np.full(len(out) - before, k, dtype=np.int64))
    if out:
        ia, ib, p, n, d = zip(*out, strict=True)
        ab.append(np.stack([np.array(ia), np.array(ib)], axis=1).astype(np.int64))
        pts.append(np.array(p))
        nrm.append(np.array(n))
        dep.append(np.array(d))
    order = np.argsort(np.concatenate(rows), kind="stable")   # pair order; a pair's contacts as found
    pair = np.concatenate(ab)[order]
    return (pair[:, 0], pair[:, 1], np.concatenate(pts)[order], np.concatenate(nrm)[order],
            np.concatenate(dep)[order])


def _segment(c: Colliders, b: Bodies, rot: np.ndarray, k: int) -> np.ndarray:
    """A sphere's centre, or a capsule's two end centres, (1 or 2, 3)."""
    if c.kind[k] == SPHERE:
        return b.x[k][None]
    axis = rot[k][:, 1] * (0.5 * c.height[k])
    return np.stack([b.x[k] - axis, b.x[k] + axis])


def _pair(c: Colliders, b: Bodies, rot: np.ndarray, i: int, j: int, out: list) -> None:
    """A box against a sphere or capsule: the box's closest point to each of the other's
    end centres (sphere and capsule pairs: round_pairs; box-box: engine.physics.box_box)."""
    box, other = (i, j) if c.kind[i] == BOX else (j, i)
    for center in _segment(c, b, rot, other):
        _box_sphere(c, b, rot, box, other, center, c.radius[other], out)


def _box_sphere(c: Colliders, b: Bodies, rot, box: int, other: int, center, radius: float, out: list) -> None:
    r, h = rot[box], c.half[box]
    local = r.T @ (center - b.x[box])
    inside = np.all(np.abs(local) <= h)
    if not inside:
        closest = np.clip(local, -h, h)
        d = local - closest
        dist = float(np.linalg.norm(d))
        depth = radius - dist
        if depth <= -MARGIN:
            return
        n_local = d / dist
    else:  # the centre is inside: out through the nearest face
        k = int(np.argmin(h - np.abs(local)))
        n_local = np.zeros(3)
        n_local[k] = 1.0 if local[k] >= 0 else -1.0
        closest = local.copy()
        closest[k] = h[k] * n_local[k]
        depth = radius + float(h[k] - abs(local[k]))
    n = r @ n_local
    surface = b.x[box] + r @ closest
    out.append((other, box, surface - n * (0.5 * depth), n, depth))
