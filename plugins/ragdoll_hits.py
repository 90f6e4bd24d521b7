"""What hits a ragdoll: scripted hits (`hits: [{t, bone, impulse}]`), a click on a body
part in the window (middle button, or left with CTRL), and moving bodies whose path this
frame passes a capsule (a kinematic ragdoll's trigger)."""

from __future__ import annotations

import difflib

import numpy as np

from engine.math import quat

HIT_MARGIN = 0.01   # m: a body this close to a capsule (along its path this frame) counts as a hit
HIT_KEYS = {"t", "bone", "impulse"}


def check_hits(hits) -> list[dict]:
    """The `hits:` list as [{t: s, bone: name, impulse: (3,) N s}], sorted by time; a
    ValueError (one line) for a malformed entry."""
    if not isinstance(hits, list):
        raise ValueError("hits: expected a list of {t: SECONDS, bone: NAME, impulse: [X, Y, Z]}")
    out = []
    for n, h in enumerate(hits):
        if not isinstance(h, dict) or set(h) != HIT_KEYS:
            got = sorted(h) if isinstance(h, dict) else type(h).__name__
            raise ValueError(f"hits[{n}]: expected {{t: SECONDS, bone: NAME, impulse: [X, Y, Z]}} (got {got})")
        try:
            t = float(h["t"])
            impulse = np.array([float(v) for v in h["impulse"]])
        except (TypeError, ValueError):
            raise ValueError(f"hits[{n}]: t is seconds and impulse three numbers (N s)") from None
        if not (np.isfinite(t) and t >= 0 and impulse.shape == (3,) and np.all(np.isfinite(impulse))):
            raise ValueError(f"hits[{n}]: t must be 0 s or more and impulse three finite numbers (N s)")
        out.append({"t": t, "bone": str(h["bone"]), "impulse": impulse, "n": n})
    return sorted(out, key=lambda h: h["t"])


def bone_error(bone: str, names: list[str]) -> str | None:
    """None for a bone of the model, else the line naming the nearest ones."""
    if bone in names:
        return None
    near = difflib.get_close_matches(bone, names, n=4, cutoff=0.5) or names[:6]
    return f"no bone '{bone}' in the model (nearest: {', '.join(near)})"


def body_of_bone(f, skeleton, bone: str) -> int:
    """The ragdoll body that carries `bone` (a bone without a body rides on an ancestor's)."""
    node = skeleton.keys.index(bone)
    while f.owner[node] < 0 and skeleton.parents[node] >= 0:
        node = skeleton.parents[node]
    return int(max(f.owner[node], 0))


def due(hits: list[dict], t0: float, t1: float) -> list[dict]:
    """The hits whose time falls in this frame, (t0, t1] (t = 0 in the first frame)."""
    return [h for h in hits if t0 < h["t"] <= t1 or (h["t"] == 0.0 and t0 == 0.0)]


def clicked_body(origin: np.ndarray, direction: np.ndarray, f, x: np.ndarray, q: np.ndarray):
    """The nearest capsule the ray (origin, unit direction) passes through: (body, distance)
    or None; a capsule is its segment swept by its radius."""
    half = quat.rotate(q, np.array([0.0, 1.0, 0.0])) * (0.5 * f.height)[:, None]
    best = None
    far = origin + 100.0 * direction
    from engine.physics.segments import closest

    for k in range(len(f.bones)):
        p, r = closest(origin, far, x[k] - half[k], x[k] + half[k])
        if np.linalg.norm(p - r) <= f.radius[k]:
            s = float(np.dot(p - origin, direction))
            if best is None or s < best[1]:
                best = (k, s)
    return best


def touched(ps, index: np.ndarray, f, dt: float) -> bool:
    """Whether a moving body outside the ragdoll would touch one of its capsules this
    frame: its path (a segment) against each capsule's, by bounding radius."""
    from engine.physics.collide import BOX, CAPSULE, SPHERE
    from engine.physics.segments import closest

    b, c = ps.bodies, ps.colliders
    mine = np.zeros(len(b), dtype=bool)
    mine[index] = True
    movers = np.flatnonzero((b.inv_mass > 0) & ~mine & (c.kind >= 0))
    if not len(movers):
        return False
    x, q = b.x[index], b.q[index]
    half = quat.rotate(q, np.array([0.0, 1.0, 0.0])) * (0.5 * f.height)[:, None]
    centre = x.mean(axis=0)
    reach = float(np.max(np.linalg.norm(x - centre, axis=1) + 0.5 * f.height + f.radius))
    for k in movers.tolist():
        size = {SPHERE: c.radius[k], CAPSULE: c.radius[k] + 0.5 * c.height[k],
                BOX: float(np.linalg.norm(c.half[k]))}[int(c.kind[k])]
        path = np.stack([b.x[k], b.x[k] + dt * b.v[k] + 0.5 * dt * dt * ps.params.gravity])
        if np.linalg.norm(0.5 * (path[0] + path[1]) - centre) > reach + size + np.linalg.norm(path[1] - path[0]):
            continue
        for i in range(len(f.bones)):
            p, r = closest(path[0], path[1], x[i] - half[i], x[i] + half[i])
            if np.linalg.norm(p - r) < size + f.radius[i] + HIT_MARGIN:
                return True
    return False
