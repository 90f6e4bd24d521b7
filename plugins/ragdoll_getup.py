"""Getting up: from the pose a limp ragdoll lies in, through key poses, into the idle
clip's first frame.

He lies face up or face down (his pelvis's forward axis, +Z, below or above the
horizontal). The character is put where he lies, turned to face where he will stand
up facing: towards his head when face down (he pushes up onto hands and knees), towards
his feet when face up (he sits up). The first key is his lying pose in that frame, the
next ones the model's table of key poses (the Low Poly Guy's in plugins/ragdoll_guy.py;
a character without one goes straight from lying to idle), the last the idle clip at
0 s. Between keys every joint turns by slerp and the root moves in a line, on a
smoothstep clock; each frame the whole pose is lifted where a joint would be below
FLOOR_CLEARANCE, so no joint (no foot) passes through the floor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.math import quat

FLOOR_CLEARANCE = 0.015   # m: no joint lower than this during the get-up


@dataclass
class GetUp:
    """A planned get-up: key poses (local T, R per key), the times they are reached (s,
    from the start), the character's new model transform, face up or down."""

    keys: list[tuple[np.ndarray, np.ndarray]]
    times: np.ndarray
    model: np.ndarray        # (4, 4)
    face: str
    elapsed: float = 0.0

    @property
    def duration(self) -> float:
        return float(self.times[-1])


def facing(root_world: np.ndarray) -> tuple[str, np.ndarray]:
    """'up' or 'down' and the heading he stands up facing (unit, horizontal), from the
    root's world matrix (its +Y runs up the spine, +Z is where he faces)."""
    spine, front = root_world[:3, 1], root_world[:3, 2]
    face = "down" if front[1] < 0 else "up"
    head = np.array([spine[0], 0.0, spine[2]])
    if np.linalg.norm(head) < 1e-6:       # sitting or standing already: keep where he faces
        head = np.array([front[0], 0.0, front[2]])
    head /= max(np.linalg.norm(head), 1e-12)
    return face, (head if face == "down" else -head)


def plan(skeleton, lying: tuple[np.ndarray, np.ndarray], model_old: np.ndarray, idle: tuple[np.ndarray, np.ndarray],
         table: dict | None, last: float) -> GetUp:
    """The get-up from the local pose `lying` (T, R) under the model matrix `model_old`,
    into `idle` (T, R) through `table`'s key poses ({'up'|'down': [(seconds, {bone: (axis,
    degrees)}, root xyz, root (axis, degrees))]}), the last `last` seconds long."""
    from engine.animation.local_to_world import world_matrices

    root = int(np.flatnonzero(skeleton.parents < 0)[0])
    lt, lr = (a.copy() for a in lying)
    world = model_old @ world_matrices(skeleton, lt, lr, skeleton.rest_s)
    face, heading = facing(world[root])
    model = np.eye(4)
    model[:3, :3] = quat.to_matrix(quat.from_axis_angle(np.array([0.0, 1.0, 0.0]),
                                                        np.arctan2(heading[0], heading[2])))
    model[:3, 3] = [world[root, 0, 3], 0.0, world[root, 2, 3]]
    local_root = np.linalg.inv(model) @ world[root]
    lt[root] = local_root[:3, 3]
    lr[root] = quat.normalize(quat.from_matrix(local_root[:3, :3]))
    keys, times = [(lt, lr)], [0.0]
    index = {k: i for i, k in enumerate(skeleton.keys)}
    for seconds, bones, at, turn in (table or {}).get(face, []):
        t, r = idle[0].copy(), idle[1].copy()
        for bone, (axis, degrees) in bones.items():
            r[index[bone]] = quat.from_axis_angle(np.asarray(axis, dtype=float), np.radians(degrees))
        t[root] = at
        r[root] = quat.from_axis_angle(np.asarray(turn[0], dtype=float), np.radians(turn[1]))
        keys.append((t, r))
        times.append(times[-1] + seconds)
    keys.append((idle[0].copy(), idle[1].copy()))
    times.append(times[-1] + last)
    return GetUp(keys, np.array(times), model, face)


def pose_at(g: GetUp, skeleton, scale: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """The local pose (T, R) t seconds into the get-up, lifted off the floor."""
    from engine.animation.local_to_world import world_matrices

    t = min(max(t, 0.0), g.duration)
    k = int(min(np.searchsorted(g.times, t, side="right") - 1, len(g.keys) - 2))
    u = (t - g.times[k]) / max(g.times[k + 1] - g.times[k], 1e-9)
    u = u * u * (3.0 - 2.0 * u)
    (t0, r0), (t1, r1) = g.keys[k], g.keys[k + 1]
    lt = (1.0 - u) * t0 + u * t1
    lr = quat.normalize(quat.slerp(r0, r1, u))
    root = int(np.flatnonzero(skeleton.parents < 0)[0])
    low = float((g.model @ world_matrices(skeleton, lt, lr, scale))[:, 1, 3].min())
    if low < FLOOR_CLEARANCE:
        lt[root, 1] += FLOOR_CLEARANCE - low
    return lt, lr


def at_rest(b, index: np.ndarray, speed: float = 0.3, spin: float = 2.0) -> bool:
    """Whether every body of the ragdoll moves slower than `speed` m/s and `spin` rad/s."""
    return bool(np.linalg.norm(b.v[index], axis=1).max() < speed and np.linalg.norm(b.w[index], axis=1).max() < spin)
