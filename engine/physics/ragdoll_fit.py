"""A ragdoll fitted to a skinned character: which bones get a capsule, how big, and the
joints and default limits between them, from a table the caller gives (the Low Poly
Guy's is plugins/ragdoll_guy.py) or, without one, from the skeleton itself
(`skeleton_table`: every skin joint with a bone long enough, ball joints with default
limits).

Each body is a capsule carried by one skeleton joint (its bone): the segment between
the cap centres runs from that joint to the next (`ends`; a leaf bone's end is where its
vertices stop along the bone, less the radius), so the lengths come from the skeleton;
the radius is the 60th percentile of the distances to that segment of the skinned mesh's vertices whose
largest weight is on the bone or a joint merged into it (a bone with no body, such as a
clavicle or a toe, rides on its nearest ancestor's). An end lower than the radius in the
bind pose (the model stands on y = 0) is lifted to it, so the feet rest on the floor.
Mass is shared by volume. Joints sit at each body's own joint: ball joints with a cone
and twist about the child bone (spine, neck, shoulders, hips, wrists, ankles), hinges
about the joint's X axis (knees, elbows), all measured from the bind pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.math import quat

RADIUS_PERCENTILE = 60.0   # of the vertex distances to the segment: most of the mesh inside, not every bump
MIN_BONE = 0.02   # of the skeleton's extent: a shorter bone gets no body of its own (it rides on its parent's)
DEFAULT_BALL = ("ball", 45.0, (-30.0, 30.0))   # a fitted joint's swing and twist limits, degrees


@dataclass
class Fit:
    """The bodies (one per body bone, in skeleton order, parents first) and their joints."""

    bones: list[str]           # (K,) each body's bone (joint name)
    joint: np.ndarray          # (K,) skeleton node of each body's bone
    parent: np.ndarray         # (K,) the parent body, -1 for the root
    owner: np.ndarray          # (N,) per skeleton node: the body it rides on, -1 none
    radius: np.ndarray         # (K,)
    height: np.ndarray         # (K,) between the cap centres
    mass: np.ndarray           # (K,) kg
    centre: np.ndarray         # (K, 3) the capsule's centre in its bone's frame
    offset: np.ndarray         # (K, 4) the capsule's frame (its +Y the segment) in its bone's frame
    kinds: list[tuple]         # (K,) the joint to the parent: ("root",), ("ball", swing, (lo, hi)), ("hinge", lo, hi)
    body_of: np.ndarray = field(init=False)   # (N,) per skeleton node: the body whose bone it is, -1 none
    child: np.ndarray = field(init=False)     # (J,) each joint's child body (every body but the root)
    parent_of: np.ndarray = field(init=False)   # (J,) and its parent body

    def __post_init__(self) -> None:
        self.body_of = np.full(len(self.owner), -1, dtype=np.int64)
        self.body_of[self.joint] = np.arange(len(self.bones))
        self.child = np.flatnonzero(self.parent >= 0)
        self.parent_of = self.parent[self.child]


def fit(skeleton, skins: list, primitives: list, bind_world: np.ndarray, total_mass: float,
        overrides: dict[str, tuple] | None = None, table: dict | None = None) -> Fit:
    """The ragdoll of a model: `bind_world` (N, 4, 4) its nodes' model-space bind pose;
    `table` (bone: (segment ends, joint kind)) which bones get a body, `skeleton_table`'s
    when None; `overrides` replace joint kinds and limits by bone name. A KeyError names a
    bone the skeleton lacks."""
    table = dict(skeleton_table(skeleton, skins, bind_world) if table is None else table)
    index = {k: i for i, k in enumerate(skeleton.keys)}
    missing = [n for bone, (ends, _) in table.items() for n in (bone, *ends) if n is not None and n not in index]
    if missing:
        raise KeyError(missing[0])
    bones = [k for k in skeleton.keys if k in table]           # skeleton order: parents first
    joint = np.array([index[b] for b in bones], dtype=int)
    body_of = np.full(len(skeleton.keys), -1)
    body_of[joint] = np.arange(len(bones))
    owner = body_of.copy()
    for lvl in skeleton.levels():
        for n in lvl.tolist():
            p = skeleton.parents[n]
            if owner[n] < 0 and p >= 0:
                owner[n] = owner[p]
    parent = np.array([owner[skeleton.parents[j]] if skeleton.parents[j] >= 0 else -1 for j in joint], dtype=int)
    pos, rot = bind_world[:, :3, 3], bind_world[:, :3, :3]
    verts, vowner = _vertices(skins, primitives, bind_world, owner)
    radius, starts, ends = [], [], []
    for k, bone in enumerate(bones):
        (e0, e1), _ = table[bone]
        mine = verts[vowner == k]
        p0 = pos[index[e0]]
        p1 = pos[index[e1]] if e1 is not None else None
        if p1 is None:   # a leaf: along the bone from its parent joint, to where its vertices end
            up = skeleton.parents[index[e0]]
            along = p0 - pos[up] if up >= 0 else np.array([0.0, 1.0, 0.0])
            along /= max(float(np.linalg.norm(along)), 1e-12)
            reach = float(((mine - p0) @ along).max()) if len(mine) else 0.1
            p1 = p0 + along * reach
        r = float(np.percentile(_to_segment(mine, p0, p1), RADIUS_PERCENTILE)) if len(mine) else 0.05
        r = min(r, 0.45 * float(np.linalg.norm(p1 - p0)) + 0.02)
        if e1 is None:  # a leaf's cap ends at the vertices, not beyond
            span = p1 - p0
            p1 = p0 + span * max(0.2, 1.0 - r / max(float(np.linalg.norm(span)), 1e-9))
        p0, p1 = p0.copy(), p1.copy()
        p0[1], p1[1] = max(p0[1], r), max(p1[1], r)
        radius.append(r)
        starts.append(p0)
        ends.append(p1)
    radius, starts, ends = np.array(radius), np.array(starts), np.array(ends)
    seg = ends - starts
    height = np.linalg.norm(seg, axis=1)
    volume = np.pi * radius ** 2 * height + 4.0 / 3.0 * np.pi * radius ** 3
    mass = total_mass * volume / volume.sum()
    frame = _y_to(seg / height[:, None])
    bone_q = quat.from_matrix(rot[joint])
    centre = np.einsum("kji,kj->ki", rot[joint], 0.5 * (starts + ends) - pos[joint])
    offset = quat.mul(quat.conj(bone_q), frame)
    kinds = [tuple(overrides[b]) if overrides and b in overrides else table[b][1] for b in bones]
    return Fit(bones, joint, parent, owner, radius, height, mass, centre, offset, kinds)


def skeleton_table(skeleton, skins: list, bind_world: np.ndarray) -> dict[str, tuple]:
    """A body table for any character: every skin joint (every node without skins) whose
    bone, to its child with the most descendants, is at least MIN_BONE of the skeleton's
    extent (leaves end where their vertices do), the topmost the root; the others on
    ball joints with DEFAULT_BALL's limits."""
    n = len(skeleton.parents)
    joints = sorted({int(j) for s in skins for j in s.joints}) if skins else list(range(n))
    member = np.zeros(n, dtype=bool)
    member[joints] = True
    pos = bind_world[:, :3, 3]
    size = np.zeros(n, dtype=int)    # descendants among the joints
    for j in reversed(range(n)):     # parents come before children
        p = skeleton.parents[j]
        if p >= 0 and member[j]:
            size[p] += size[j] + 1
    extent = float(np.ptp(pos[joints], axis=0).max()) if joints else 0.0
    keys, table = skeleton.keys, {}
    for j in joints:
        kids = [c for c in range(n) if skeleton.parents[c] == j and member[c]]
        main = max(kids, key=lambda c: size[c]) if kids else None
        rooted = skeleton.parents[j] < 0 or not member[skeleton.parents[j]]
        if main is not None and float(np.linalg.norm(pos[main] - pos[j])) < MIN_BONE * extent and not rooted:
            continue
        kind = ("root",) if rooted else DEFAULT_BALL
        table[keys[j]] = ((keys[j], keys[main] if main is not None else None), kind)
    return table


def _vertices(skins: list, primitives: list, bind_world: np.ndarray, owner: np.ndarray):
    """Every skinned vertex in model space (bind pose) and the body its largest weight rides on."""
    pts, own = [np.zeros((0, 3))], [np.zeros(0, dtype=int)]
    for prim in primitives:
        if prim.skin is None or prim.joints is None:
            continue
        skin = skins[prim.skin]
        slot = prim.joints[np.arange(len(prim.joints)), np.argmax(prim.weights, axis=1)]
        m = (bind_world[skin.joints] @ skin.inverse_bind)[slot]        # the skin matrix of each top joint
        pts.append(np.einsum("vij,vj->vi", m[:, :3, :3], prim.positions) + m[:, :3, 3])
        own.append(owner[skin.joints[slot]])
    return np.concatenate(pts), np.concatenate(own)


def _to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances of points p (M, 3) to the segment a-b."""
    d = b - a
    t = np.clip((p - a) @ d / max(float(d @ d), 1e-18), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * d), axis=1)


def _y_to(d: np.ndarray) -> np.ndarray:
    """(K, 4): the shortest turns taking +Y to the unit directions d (K, 3)."""
    y = np.array([0.0, 1.0, 0.0])
    c = d @ y
    q = np.concatenate([np.cross(y, d), (1.0 + c)[:, None]], axis=1)
    flip = c < -1.0 + 1e-9   # straight down: half a turn about X
    q[flip] = [1.0, 0.0, 0.0, 0.0]
    return q / np.linalg.norm(q, axis=1, keepdims=True)
