"""Finding contacts: the floor plane y = 0 and every pair of touching bodies.

Shapes: a sphere; a capsule (a segment along its local Y of length `height`, swept by
`radius`); a box (half extents). Pairs:
- sphere / capsule against sphere / capsule: the closest points of the two segments
  (a sphere is a segment of length 0), one point;
- box against sphere / capsule: the closest point of the box to the sphere's centre, for
  each end sphere of a capsule;
- box against box: the separating-axis test over the 15 axes (three faces each, nine edge
  pairs), then for a face axis the incident face clipped against the reference face's
  sides (up to eight points), for an edge axis the closest points of the two edges (one);
- the floor: each box corner, each sphere's lowest point, each capsule end sphere's.

A contact is (body a, body b, point, normal, depth): the normal points from b towards a
(a is pushed along it), depth > 0 is overlap. b = -1 is the floor or the world. Bodies
joined by a joint never collide with each other (chain links overlap at their ends).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.math import quat
from engine.math.vec import cross
from engine.physics.bodies import Bodies

SPHERE, BOX, CAPSULE = 0, 1, 2
MARGIN = 1e-3   # metres: pairs closer than this are contacts already (resting ones stay found)
_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
_FACE_BIAS = 1e-4  # an edge axis wins over a face axis only by this much overlap (stable manifolds)


@dataclass
class Colliders:
    kind: np.ndarray        # (N,) SPHERE / BOX / CAPSULE, -1 for none
    half: np.ndarray        # (N, 3) box half extents
    radius: np.ndarray      # (N,)
    height: np.ndarray      # (N,) capsule: distance between the end spheres
    friction: float = 0.5
    restitution: np.ndarray | None = None   # (N,) bounce; a pair bounces with the larger
    floor: bool = True
    skip: frozenset = frozenset()           # pairs (i, j), i < j, that never collide (joined)
    group: np.ndarray | None = None         # (N,) bodies sharing a group >= 0 never collide
    fixed: np.ndarray | None = None         # (N,) two fixed bodies never collide

    def __post_init__(self) -> None:
        n = len(self.kind)
        if self.restitution is None:
            self.restitution = np.zeros(n)
        group = np.full(n, -1) if self.group is None else np.asarray(self.group)
        fixed = np.zeros(n, dtype=bool) if self.fixed is None else np.asarray(self.fixed)
        self.bound = np.select([self.kind == BOX, self.kind == CAPSULE],
                               [np.linalg.norm(self.half, axis=1), 0.5 * self.height + self.radius],
                               self.radius)
        i, j = np.triu_indices(n, 1)
        ok = ((self.kind[i] >= 0) & (self.kind[j] >= 0) & ~(fixed[i] & fixed[j])
              & ((group[i] < 0) | (group[i] != group[j])))
        if self.skip:
            ok &= np.array([(a, b) not in self.skip for a, b in zip(i.tolist(), j.tolist(), strict=True)])
        self.pairs = np.stack([i[ok], j[ok]], axis=1)   # the pairs that may collide, fixed at load


@dataclass
class Contacts:
    a: np.ndarray       # (M,)
    b: np.ndarray       # (M,) -1: the floor / the world
    point: np.ndarray   # (M, 3)
    normal: np.ndarray  # (M, 3) from b towards a
    depth: np.ndarray   # (M,)

    def __len__(self) -> int:
        return len(self.a)


def find(c: Colliders, b: Bodies) -> Contacts:
    """Every contact this step (floor first, then pairs in index order: deterministic)."""
    out: list[tuple[int, int, np.ndarray, np.ndarray, float]] = []
    live = c.kind >= 0
    rot = quat.to_matrix(b.q)
    if c.floor:
        _floor(c, b, rot, live, out)
    if len(c.pairs):
        i, j = c.pairs[:, 0], c.pairs[:, 1]
        d = b.x[i] - b.x[j]
        moves = b.inv_mass > 0   # (a sleeping body counts as fixed: two of them never touch anew)
        near = (np.einsum("ij,ij->i", d, d) < (c.bound[i] + c.bound[j] + MARGIN) ** 2) & (moves[i] | moves[j])
        for ia, ib in c.pairs[near].tolist():
            _pair(c, b, rot, ia, ib, out)
    if not out:
        z = np.zeros((0, 3))
        return Contacts(np.zeros(0, dtype=int), np.zeros(0, dtype=int), z, z, np.zeros(0))
    a, bb, p, n, dep = zip(*out, strict=True)
    return Contacts(np.array(a), np.array(bb), np.array(p), np.array(n), np.array(dep))


def _floor(c: Colliders, b: Bodies, rot: np.ndarray, live: np.ndarray, out: list) -> None:
    """Box corners, sphere bottoms and capsule end-sphere bottoms at or under y = 0."""
    up = np.array([0.0, 1.0, 0.0])
    moving = live & (b.inv_mass > 0)
    boxes = np.flatnonzero(moving & (c.kind == BOX))
    if len(boxes):
        pts = b.x[boxes, None, :] + np.einsum("kij,kcj->kci", rot[boxes], _CORNERS[None] * c.half[boxes, None, :])
        for k, corner in zip(*np.nonzero(pts[:, :, 1] < MARGIN), strict=True):
            p = pts[k, corner]
            out.append((int(boxes[k]), -1, p, up, float(-p[1])))
    round_ = np.flatnonzero(moving & ((c.kind == SPHERE) | (c.kind == CAPSULE)))
    if len(round_):
        axis = rot[round_, :, 1] * (0.5 * np.where(c.kind[round_] == CAPSULE, c.height[round_], 0.0))[:, None]
        centers = np.stack([b.x[round_] - axis, b.x[round_] + axis], axis=1)        # (k, 2, 3)
        depth = c.radius[round_, None] - centers[:, :, 1]
        for k, end in zip(*np.nonzero(depth > -MARGIN), strict=True):
            if end == 1 and c.kind[round_[k]] == SPHERE:
                continue
            body = int(round_[k])
            out.append((body, -1, centers[k, end] - up * c.radius[body], up, float(depth[k, end])))


def _segment(c: Colliders, b: Bodies, rot: np.ndarray, k: int) -> np.ndarray:
    """A sphere's centre, or a capsule's two end centres, (1 or 2, 3)."""
    if c.kind[k] == SPHERE:
        return b.x[k][None]
    axis = rot[k][:, 1] * (0.5 * c.height[k])
    return np.stack([b.x[k] - axis, b.x[k] + axis])


def _pair(c: Colliders, b: Bodies, rot: np.ndarray, i: int, j: int, out: list) -> None:
    ki, kj = c.kind[i], c.kind[j]
    if ki == BOX and kj == BOX:
        _box_box(c, b, rot, i, j, out)
        return
    if ki == BOX or kj == BOX:
        box, other = (i, j) if ki == BOX else (j, i)
        for center in _segment(c, b, rot, other):
            _box_sphere(c, b, rot, box, other, center, c.radius[other], out)
        return
    if ki == SPHERE and kj == SPHERE:
        p, q = b.x[i], b.x[j]
    else:
        p, q = _closest_on_segments(_segment(c, b, rot, i), _segment(c, b, rot, j))
    d = p - q
    dist = math.sqrt(float(d @ d))
    depth = c.radius[i] + c.radius[j] - dist
    if depth > -MARGIN:
        n = d / dist if dist > 1e-12 else np.array([0.0, 1.0, 0.0])
        out.append((i, j, q + n * (c.radius[j] - 0.5 * depth), n, depth))


def _closest_on_segments(s1: np.ndarray, s2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closest points of two segments given as (1 or 2, 3) end points."""
    p1, q1 = s1[0], s1[-1]
    p2, q2 = s2[0], s2[-1]
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    if a < 1e-12 and e < 1e-12:
        return p1, p2
    if a < 1e-12:
        return p1, p2 + d2 * np.clip(f / e, 0, 1)
    cc = d1 @ r
    if e < 1e-12:
        return p1 + d1 * np.clip(-cc / a, 0, 1), p2
    bb = d1 @ d2
    den = a * e - bb * bb
    s = np.clip((bb * f - cc * e) / den, 0, 1) if den > 1e-12 else 0.0
    t = (bb * s + f) / e
    if t < 0:
        t, s = 0.0, np.clip(-cc / a, 0, 1)
    elif t > 1:
        t, s = 1.0, np.clip((bb - cc) / a, 0, 1)
    return p1 + d1 * s, p2 + d2 * t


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


def _box_box(c: Colliders, b: Bodies, rot, i: int, j: int, out: list) -> None:
    ra, rb = rot[i], rot[j]
    ha, hb = c.half[i], c.half[j]
    d = b.x[j] - b.x[i]
    edges = cross(np.repeat(ra.T, 3, axis=0), np.tile(rb.T, (3, 1)))   # (9, 3): a_ka x b_kb
    length = np.linalg.norm(edges, axis=1)
    keep = length > 1e-6
    axes_m = np.concatenate([ra.T, rb.T, edges[keep] / length[keep, None]])
    kinds = ([("a", k) for k in range(3)] + [("b", k) for k in range(3)]
             + [("e", divmod(int(e), 3)) for e in np.flatnonzero(keep)])
    proj_a = np.abs(axes_m @ ra) @ ha
    proj_b = np.abs(axes_m @ rb) @ hb
    dist = axes_m @ d
    overlap = proj_a + proj_b - np.abs(dist)
    if np.any(overlap < -MARGIN):
        return
    face = int(np.argmin(overlap[:6]))
    best = face
    if len(overlap) > 6:
        edge = 6 + int(np.argmin(overlap[6:]))
        if overlap[edge] < overlap[face] - _FACE_BIAS:
            best = edge
    axis = axes_m[best] * (1.0 if dist[best] >= 0 else -1.0)   # from box i towards box j
    kind, which = kinds[best]
    if kind == "e":
        ka, kb = which
        pa = b.x[i] + ra @ (ha * np.sign(ra.T @ axis) * (np.arange(3) != ka))
        pb = b.x[j] + rb @ (hb * -np.sign(rb.T @ axis) * (np.arange(3) != kb))
        p, q = _closest_on_segments(np.stack([pa - ra[:, ka] * ha[ka], pa + ra[:, ka] * ha[ka]]),
                                    np.stack([pb - rb[:, kb] * hb[kb], pb + rb[:, kb] * hb[kb]]))
        out.append((j, i, 0.5 * (p + q), axis, float(overlap[best])))
        return
    if kind == "a":   # i holds the reference face, j is incident; push j along +axis
        _clip_faces(b.x[i], ra, ha, which, axis, b.x[j], rb, hb, j, i, out)
    else:             # j holds the reference face; its outward normal is -axis; push i along it
        _clip_faces(b.x[j], rb, hb, which, -axis, b.x[i], ra, ha, i, j, out)


def _clip_faces(cr, rr, hr, k: int, n: np.ndarray, ci, ri, hi, inc: int, ref: int, out: list) -> None:
    """Incident box's face most against the reference face (axis k, outward normal n)
    clipped to the reference face's rectangle; points below the face are contacts. The
    clipping runs on floats in the reference box's frame (an affine map, so clipped
    points map back exactly)."""
    m = int(np.argmax(np.abs(ri.T @ n)))
    s = -1.0 if ri[:, m] @ n > 0 else 1.0
    u, v = [t for t in range(3) if t != m]
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float)
    poly = (ci + ri[:, m] * (hi[m] * s) + (corners[:, :1] * hi[u]) * ri[:, u] + (corners[:, 1:] * hi[v]) * ri[:, v])
    local = ((poly - cr) @ rr).tolist()
    for t in (t for t in range(3) if t != k):
        for sign in (1.0, -1.0):
            local = _clip(local, t, sign, float(hr[t]))
            if not local:
                return
    side = 1.0 if rr[:, k] @ n > 0 else -1.0
    top = float(hr[k])
    keep = [(p, top - side * p[k]) for p in local]
    keep = [(p, d) for p, d in keep if d > -MARGIN]
    if not keep:
        return
    world = cr + np.array([p for p, _ in keep]) @ rr.T
    for w, (_, depth) in zip(world, keep, strict=True):
        out.append((inc, ref, w + n * (0.5 * depth), n, float(depth)))


def _clip(poly: list, axis: int, sign: float, limit: float) -> list:
    """Sutherland-Hodgman on float triples: the part of a polygon with sign * p[axis] <= limit."""
    res = []
    count = len(poly)
    for idx in range(count):
        p, q = poly[idx], poly[(idx + 1) % count]
        dp, dq = sign * p[axis] - limit, sign * q[axis] - limit
        if dp <= 0:
            res.append(p)
        if (dp <= 0) != (dq <= 0):
            f = dp / (dp - dq)
            res.append([p[0] + (q[0] - p[0]) * f, p[1] + (q[1] - p[1]) * f, p[2] + (q[2] - p[2]) * f])
    return res
