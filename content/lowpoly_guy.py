"""The procedural "Low Poly Guy 2": the seed's skeleton (names and hierarchy from DESIGN),
a low-poly skinned mesh with smooth two-bone weights at the joints, and keyframed clips
`idle`, `walk` and `run` (stride length per cycle in the clips' extras) and `wave`.

Deterministic: `python -m content.lowpoly_guy assets/lowpoly_guy.glb` writes the
same bytes every time. The walk is built from foot paths: each foot is planted for 60% of
the cycle and moves backwards at exactly stride/cycle metres per second relative to the
pelvis (2-link leg IK gives the hip and knee angles), so a root moving forwards at that
speed leaves the planted foot still; in the swing the foot travels one stride in the
world, starting and ending at rest, so it lifts off and lands without a skid. The run is
the same gait faster (3 m/s), each foot planted for 35% of the cycle (a flight phase),
knees higher, arms bent and pumping, the spine leaning forwards.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from engine.assets.model import Channel, Clip, Model, Primitive, Skeleton, Skin
from engine.math import quat

# name, parent, world position of the joint origin (rest pose, facing +Z, right side at -X)
JOINTS = [
    ("Dummy01", None, (0.0, 0.95, 0.0)),
    ("Bone01", "Dummy01", (0.0, 1.00, 0.0)),
    ("Bone02", "Bone01", (0.0, 1.15, 0.0)),
    ("Bone03", "Bone02", (0.0, 1.30, 0.0)),
    ("Bone04", "Bone03", (0.0, 1.50, 0.0)),
    ("Bone05", "Bone04", (0.0, 1.60, 0.0)),
    ("Bone06", "Bone03", (-0.05, 1.45, 0.0)),
    ("Bone07", "Bone06", (-0.20, 1.45, 0.0)),
    ("Bone08", "Bone07", (-0.27, 1.18, 0.0)),
    ("Bone09", "Bone08", (-0.31, 0.93, 0.03)),
    ("Bone10", "Bone03", (0.05, 1.45, 0.0)),
    ("Bone11", "Bone10", (0.20, 1.45, 0.0)),
    ("Bone12", "Bone11", (0.27, 1.18, 0.0)),
    ("Bone13", "Bone12", (0.31, 0.93, 0.03)),
    ("Bone14", "Dummy01", (0.10, 0.92, 0.0)),
    ("Bone15", "Bone14", (0.10, 0.50, 0.01)),
    ("Bone16", "Bone15", (0.10, 0.08, 0.0)),
    ("Bone17", "Bone16", (0.10, 0.02, 0.14)),
    ("Bone18", "Dummy01", (-0.10, 0.92, 0.0)),
    ("Bone19", "Bone18", (-0.10, 0.50, 0.01)),
    ("Bone20", "Bone19", (-0.10, 0.08, 0.0)),
    ("Bone21", "Bone20", (-0.10, 0.02, 0.14)),
]
NAMES = [j[0] for j in JOINTS]
IDX = {n: i for i, n in enumerate(NAMES)}
POS = np.array([j[2] for j in JOINTS])

WALK_CYCLE = 1.0      # seconds per cycle (two steps)
WALK_STRIDE = 1.0     # metres the body travels per cycle
STANCE = 0.6          # share of the cycle a foot is planted
RUN_CYCLE = 0.7       # the run: seconds per cycle, metres per cycle (3 m/s), planted share
RUN_STRIDE = 2.1
RUN_STANCE = 0.35
ANKLE_HEIGHT = 0.08
PELVIS_DROP = 0.06    # the pelvis sits lower in the walk, so the legs reach the foot paths
SKIN_COLOR = (0.86, 0.67, 0.52, 1.0)
SHIRT_COLOR = (0.25, 0.45, 0.70, 1.0)
PANTS_COLOR = (0.22, 0.22, 0.26, 1.0)
SHOE_COLOR = (0.35, 0.20, 0.12, 1.0)


def skeleton() -> Skeleton:
    parents = np.array([IDX[p] if p else -1 for _, p, _ in JOINTS])
    rest_t = POS - np.where(parents[:, None] >= 0, POS[np.maximum(parents, 0)], 0.0)
    n = len(JOINTS)
    return Skeleton(names=list(NAMES), keys=list(NAMES), parents=parents, rest_t=rest_t,
                    rest_r=np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), rest_s=np.ones((n, 3)),
                    file_index=np.arange(n))


# -- mesh ----------------------------------------------------------------------------------
class _Mesh:
    def __init__(self) -> None:
        self.pos: list = []
        self.joints: list = []
        self.weights: list = []
        self.tris: list = []

    def vertex(self, p, influences: dict[str, float]) -> int:
        items = sorted(influences.items(), key=lambda kv: -kv[1])[:4]
        total = sum(w for _, w in items)
        j = [IDX[n] for n, _ in items] + [0] * (4 - len(items))
        w = [wt / total for _, wt in items] + [0.0] * (4 - len(items))
        self.pos.append(np.asarray(p, dtype=np.float64))
        self.joints.append(j)
        self.weights.append(w)
        return len(self.pos) - 1

    def tube(self, points, radii, bones, up=(0.0, 0.0, 1.0), sides=8, rings_per_segment=3,
             caps=(True, True), blend=0.3):
        """A tube along `points` (elliptic radii (a, b) per point); segment k belongs to
        bones[k]; rings near a joint blend the two bones' weights smoothly."""
        points = np.asarray(points, dtype=np.float64)
        rings = []
        nseg = len(points) - 1
        for k in range(nseg):
            for r in range(rings_per_segment + (1 if k == nseg - 1 else 0)):
                u = r / rings_per_segment
                rings.append((k, u))
        ring_ids = []
        for k, u in rings:
            p = points[k] * (1 - u) + points[k + 1] * u
            ra = np.asarray(radii[k], dtype=float) * (1 - u) + np.asarray(radii[k + 1], dtype=float) * u
            d = points[k + 1] - points[k]
            d /= np.linalg.norm(d)
            ref = np.asarray(up, dtype=float)
            if abs(np.dot(ref, d)) > 0.9:
                ref = np.array([1.0, 0.0, 0.0])
            e1 = np.cross(d, ref)
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(e1, d)
            infl = self._blend(bones, k, u, blend)
            ids = []
            for s in range(sides):
                a = 2 * math.pi * (s + 0.5) / sides
                ids.append(self.vertex(p + ra[0] * math.cos(a) * e1 + ra[1] * math.sin(a) * e2, infl))
            ring_ids.append(ids)
        for a, b in zip(ring_ids, ring_ids[1:], strict=False):
            for s in range(sides):
                t = (s + 1) % sides
                self.tris += [(a[s], b[s], b[t]), (a[s], b[t], a[t])]
        for end, ids, k, u in ((0, ring_ids[0], *rings[0]), (1, ring_ids[-1], *rings[-1])):
            if not caps[end]:
                continue
            p = points[0] if end == 0 else points[-1]
            d = points[1] - points[0] if end == 0 else points[-1] - points[-2]
            c = self.vertex(p - 0.35 * min(np.asarray(radii[0 if end == 0 else -1])) * d / np.linalg.norm(d)
                            * (1 if end == 0 else -1), self._blend(bones, k, u, blend))
            for s in range(sides):
                t = (s + 1) % sides
                self.tris.append((c, ids[t], ids[s]) if end == 0 else (c, ids[s], ids[t]))

    @staticmethod
    def _blend(bones, k, u, blend) -> dict[str, float]:
        own = {bones[k]: 1.0}
        if u < blend and k > 0 and bones[k - 1] != bones[k]:
            w = 0.5 + 0.5 * u / blend
            return {bones[k]: w, bones[k - 1]: 1 - w}
        if u > 1 - blend and k + 1 < len(bones) and bones[k + 1] != bones[k]:
            w = 0.5 + 0.5 * (1 - u) / blend
            return {bones[k]: w, bones[k + 1]: 1 - w}
        return own

    def ellipsoid(self, center, radii, bone, rings=6, sides=10):
        c = np.asarray(center, dtype=float)
        top = self.vertex(c + [0, radii[1], 0], {bone: 1})
        ids = []
        for r in range(1, rings):
            lat = math.pi / 2 - math.pi * r / rings
            ring = []
            for s in range(sides):
                lon = 2 * math.pi * s / sides
                offset = [radii[0] * math.cos(lat) * math.sin(lon), radii[1] * math.sin(lat),
                          radii[2] * math.cos(lat) * math.cos(lon)]
                ring.append(self.vertex(c + offset, {bone: 1}))
            ids.append(ring)
        bottom = self.vertex(c - [0, radii[1], 0], {bone: 1})
        for s in range(sides):
            t = (s + 1) % sides
            self.tris.append((top, ids[0][s], ids[0][t]))
            self.tris.append((bottom, ids[-1][t], ids[-1][s]))
        for a, b in zip(ids, ids[1:], strict=False):
            for s in range(sides):
                t = (s + 1) % sides
                self.tris += [(a[s], b[s], b[t]), (a[s], b[t], a[t])]

    def primitive(self, name: str, color) -> Primitive:
        pos = np.array(self.pos)
        tris = np.array(self.tris, dtype=np.int64)
        # outward winding: flip triangles whose normal points towards the part's inside
        from engine.assets.gltf_mesh import flat_normals

        idx = tris.reshape(-1).astype(np.uint32)
        return Primitive(name=name, node=0, positions=pos, normals=flat_normals(pos, idx), indices=idx,
                         joints=np.array(self.joints, dtype=np.uint16),
                         weights=np.array(self.weights, dtype=np.float32), skin=0, color=color)


def _body() -> tuple[_Mesh, _Mesh, _Mesh, _Mesh]:
    skin, shirt, pants, shoes = _Mesh(), _Mesh(), _Mesh(), _Mesh()
    # torso: hips to shoulders, wider across than front to back
    shirt.tube([(0, 0.93, 0), (0, 0.95, 0), (0, 1.00, 0), (0, 1.15, 0), (0, 1.30, 0), (0, 1.47, 0)],
               [(0.15, 0.10), (0.16, 0.10), (0.15, 0.095), (0.15, 0.10), (0.18, 0.11), (0.16, 0.09)],
               ["Dummy01", "Dummy01", "Bone01", "Bone02", "Bone03"], up=(1, 0, 0), sides=10,
               rings_per_segment=2)
    skin.tube([(0, 1.45, 0), (0, 1.50, 0), (0, 1.60, 0)], [(0.05, 0.05), (0.05, 0.05), (0.05, 0.05)],
              ["Bone03", "Bone04"], up=(1, 0, 0), caps=(False, False), rings_per_segment=2)
    skin.ellipsoid((0, 1.69, 0.01), (0.095, 0.11, 0.105), "Bone05")
    for side, (clav, up_arm, fore, hand) in ((-1, ("Bone06", "Bone07", "Bone08", "Bone09")),
                                              (1, ("Bone10", "Bone11", "Bone12", "Bone13"))):
        sh, el, wr = POS[IDX[up_arm]], POS[IDX[fore]], POS[IDX[hand]]
        tip = wr + (wr - el) / np.linalg.norm(wr - el) * 0.14
        shirt.tube([(side * 0.10, 1.45, 0), sh, el], [(0.06, 0.06), (0.06, 0.06), (0.048, 0.048)],
                   [clav, up_arm], up=(0, 0, 1), rings_per_segment=3)
        skin.tube([el - (el - sh) * 0.08, wr, tip], [(0.045, 0.045), (0.035, 0.033), (0.03, 0.014)],
                  [fore, hand], up=(0, 0, 1), rings_per_segment=3)
    for thigh, shin, foot, toe in (("Bone14", "Bone15", "Bone16", "Bone17"),
                                   ("Bone18", "Bone19", "Bone20", "Bone21")):
        hip, knee, ankle, toe_p = POS[IDX[thigh]], POS[IDX[shin]], POS[IDX[foot]], POS[IDX[toe]]
        pants.tube([hip + [0, 0.04, 0], knee, ankle + [0, 0.03, 0]],
                   [(0.08, 0.08), (0.055, 0.055), (0.045, 0.045)], [thigh, shin], up=(0, 0, 1),
                   rings_per_segment=4, caps=(True, False))
        x = hip[0]
        shoes.tube([(x, 0.045, -0.06), (x, 0.045, 0.02), (x, 0.04, toe_p[2]), (x, 0.03, 0.21)],
                  [(0.045, 0.045), (0.05, 0.045), (0.05, 0.035), (0.045, 0.03)], [foot, foot, toe],
                  up=(0, 1, 0), rings_per_segment=2)
    # the hips in trouser colour, so the legs meet the shirt at a waistline
    pants.tube([(0, 0.80, 0), (0, 0.88, 0), (0, 0.97, 0)], [(0.155, 0.10), (0.162, 0.104), (0.157, 0.1)],
               ["Dummy01", "Dummy01"], up=(1, 0, 0), sides=10, rings_per_segment=2, caps=(True, False))
    return skin, shirt, pants, shoes


# -- clips ---------------------------------------------------------------------------------
def _about(axis, angle):
    return quat.from_axis_angle(np.asarray(axis, dtype=float), angle)


def _signed_angle_x(a, b) -> float:
    """Angle about +X that turns the (y, z) direction a into b."""
    return math.atan2(a[1] * b[2] - a[2] * b[1], a[1] * b[1] + a[2] * b[2])


def _leg_angles(hip, ankle, thigh_len, shin_len, rest_thigh, rest_shin):
    """Thigh and shin world pitch (about X) putting the ankle at `ankle`, knee forwards."""
    d = ankle - hip
    dist = min(np.linalg.norm(d[1:]), (thigh_len + shin_len) * 0.9999)
    cos_hip = (thigh_len ** 2 + dist ** 2 - shin_len ** 2) / (2 * thigh_len * dist)
    a_hip = math.acos(max(-1.0, min(1.0, cos_hip)))
    to_ankle = math.atan2(d[2], -d[1])            # 0 straight down, + forwards
    thigh_dir = to_ankle + a_hip                  # knee forwards of the hip-ankle line
    knee = hip + thigh_len * np.array([0, -math.cos(thigh_dir), math.sin(thigh_dir)])
    shin_vec = ankle - knee
    thigh_vec = knee - hip
    return _signed_angle_x(rest_thigh, thigh_vec), _signed_angle_x(rest_shin, shin_vec)


def _keys(times, fn) -> dict[str, list]:
    out: dict[str, list] = {}
    for t in times:
        for name, value in fn(t).items():
            out.setdefault(name, []).append(value)
    return out


def _clip(name, times, fn, extras=None) -> Clip:
    chans = []
    for key, values in _keys(times, fn).items():
        joint, path = key.split(".")
        v = np.array(values, dtype=np.float64)
        if path == "rotation":
            v = quat.normalize(v)
            for i in range(1, len(v)):  # keep neighbours on one hemisphere for slerp
                if np.dot(v[i], v[i - 1]) < 0:
                    v[i] = -v[i]
        chans.append(Channel(IDX[joint], path, "LINEAR", np.array(times, dtype=np.float64), v))
    chans.sort(key=lambda c: (c.node, c.path))
    return Clip(name, chans, extras or {})


@dataclass(frozen=True)
class Gait:
    """A cyclic gait from foot paths: seconds per cycle (two steps), metres per cycle, the
    share of the cycle a foot is planted (below 0.5: a flight phase, a run), and its style."""

    cycle: float
    stride: float
    stance: float
    lift: float = 0.07       # swing foot height, m
    bob: float = 0.012       # pelvis bob, m
    drop: float = PELVIS_DROP
    arm_swing: float = 0.35  # rad
    elbow: float = 0.25      # forearm bend, rad
    lean: float = 0.04       # forward lean of the spine, rad


WALK = Gait(WALK_CYCLE, WALK_STRIDE, STANCE)
RUN = Gait(RUN_CYCLE, RUN_STRIDE, RUN_STANCE, lift=0.16, bob=0.025, drop=0.10, arm_swing=0.7, elbow=1.1,
           lean=0.18)


def _gait_pose(t: float, g: Gait) -> dict:
    T, L, stance = g.cycle, g.stride, g.stance
    phase = (t / T) % 1.0
    bob = g.bob * math.cos(4 * math.pi * phase)
    pelvis_y = POS[0][1] - g.drop + bob
    out = {"Dummy01.translation": [0.0, pelvis_y, 0.0]}
    for side, (thigh, shin, foot, toe, ph0) in enumerate((("Bone18", "Bone19", "Bone20", "Bone21", 0.0),
                                                         ("Bone14", "Bone15", "Bone16", "Bone17", 0.5))):
        p = (phase + ph0) % 1.0
        half = stance * L / 2
        if p < stance:  # planted: backwards at exactly L / T
            z = half - L * (p * T) / T
            lift = 0.0
            foot_pitch = 0.0
        else:  # swing: in the world the foot goes from rest to rest, one stride on
            s = (p - stance) / (1 - stance)
            z = -half + L * (0.5 - 0.5 * math.cos(math.pi * s)) - L * (1 - stance) * s
            lift = g.lift * math.sin(math.pi * s)
            foot_pitch = -0.25 * math.sin(math.pi * s)
        hip = POS[IDX[thigh]] + [0, pelvis_y - POS[0][1], 0]
        ankle = np.array([hip[0], ANKLE_HEIGHT + lift, z])
        rest_thigh = POS[IDX[shin]] - POS[IDX[thigh]]
        rest_shin = POS[IDX[foot]] - POS[IDX[shin]]
        a_thigh, a_shin = _leg_angles(hip, ankle, np.linalg.norm(rest_thigh), np.linalg.norm(rest_shin),
                                      rest_thigh, rest_shin)
        out[f"{thigh}.rotation"] = _about([1, 0, 0], a_thigh)
        out[f"{shin}.rotation"] = _about([1, 0, 0], a_shin - a_thigh)
        out[f"{foot}.rotation"] = _about([1, 0, 0], foot_pitch - a_shin)
        out[f"{toe}.rotation"] = _about([1, 0, 0], 0.0)
        # the arm on this side swings against the leg
        arm, fore = ("Bone07", "Bone08") if side == 0 else ("Bone11", "Bone12")
        swing = g.arm_swing * math.sin(2 * math.pi * (p - stance / 2 + 0.5))
        out[f"{arm}.rotation"] = _about([1, 0, 0], -swing)
        out[f"{fore}.rotation"] = _about([1, 0, 0], -g.elbow - 0.15 * max(0.0, math.sin(2 * math.pi * p)))
    twist = 0.06 * math.sin(2 * math.pi * phase)
    out["Bone01.rotation"] = _about([0, 1, 0], twist)
    out["Bone03.rotation"] = _about([0, 1, 0], -1.5 * twist)
    out["Bone02.rotation"] = _about([1, 0, 0], g.lean)
    out["Bone05.rotation"] = _about([0, 1, 0], 0.5 * twist)
    return out


def _walk_pose(t: float) -> dict:
    return _gait_pose(t, WALK)


def _run_pose(t: float) -> dict:
    return _gait_pose(t, RUN)


def _idle_pose(t: float) -> dict:
    w = 2 * math.pi * t / 3.0
    return {
        "Dummy01.translation": [0.004 * math.sin(w), POS[0][1] - 0.004 + 0.004 * math.cos(2 * w), 0.0],
        "Bone02.rotation": _about([1, 0, 0], 0.02 * math.sin(2 * w)),
        "Bone03.rotation": _about([1, 0, 0], 0.015 * math.sin(2 * w + 0.5)),
        "Bone05.rotation": _about([0, 1, 0], 0.12 * math.sin(w)),
        "Bone07.rotation": _about([0, 0, 1], -0.08 - 0.02 * math.sin(2 * w)),
        "Bone11.rotation": _about([0, 0, 1], 0.08 + 0.02 * math.sin(2 * w)),
        "Bone08.rotation": _about([1, 0, 0], -0.15),
        "Bone12.rotation": _about([1, 0, 0], -0.15),
    }


def _wave_pose(t: float) -> dict:
    raise_amount = min(1.0, t / 0.5, (2.5 - t) / 0.5) if t < 2.5 else 0.0
    r = max(0.0, raise_amount)
    r = r * r * (3 - 2 * r)
    wave = math.sin(2 * math.pi * 2.0 * t) * r
    return {
        "Bone07.rotation": _about([0, 0, 1], -2.3 * r),
        "Bone08.rotation": _about([0, 0, 1], (-0.5 + 0.45 * wave) * r),
        "Bone05.rotation": _about([0, 0, 1], -0.1 * r),
        "Bone11.rotation": _about([0, 0, 1], 0.08),
        "Bone03.rotation": _about([0, 0, 1], 0.04 * r),
    }


def clips() -> list[Clip]:
    walk_t = np.linspace(0.0, WALK_CYCLE, 49)
    return [
        _clip("idle", np.linspace(0.0, 3.0, 37), _idle_pose),
        _clip("walk", walk_t, _walk_pose, {"stride_length": WALK_STRIDE, "cycle": WALK_CYCLE,
                                           "speed": WALK_STRIDE / WALK_CYCLE, "stance": STANCE}),
        _clip("wave", np.linspace(0.0, 2.5, 61), _wave_pose),
        _clip("run", np.linspace(0.0, RUN_CYCLE, 43), _run_pose, {"stride_length": RUN_STRIDE, "cycle": RUN_CYCLE,
                                                                  "speed": RUN_STRIDE / RUN_CYCLE,
                                                                  "stance": RUN_STANCE}),
    ]


def build() -> Model:
    sk = skeleton()
    skin, shirt, pants, shoes = _body()
    world = POS
    ibm = np.tile(np.eye(4), (len(sk), 1, 1))
    ibm[:, :3, 3] = -world
    return Model("lowpoly_guy.glb", sk, [Skin("LowPolyGuy", np.arange(len(sk)), ibm)],
                 [skin.primitive("skin", SKIN_COLOR), shirt.primitive("shirt", SHIRT_COLOR),
                  pants.primitive("trousers", PANTS_COLOR), shoes.primitive("shoes", SHOE_COLOR)], clips())


def main(argv: list[str]) -> int:
    from engine.assets.gltf_write import generate_main

    return generate_main(argv, "assets/lowpoly_guy.glb", build, "content.lowpoly_guy")

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
