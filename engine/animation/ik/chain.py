"""An IK chain as data: joints along one parent path, their local translations, current and
rest rotations, angle limits, and the fixed transform of the chain's base (the first
joint's parent) in the character's model space.

Joint limits (the seed's model): each joint's rotation may differ from its rest rotation
by at most `max_angle`, measured as acos(|q . q_rest|), which is HALF the angle of the
rotation between them (so 0.6 lets Bone08 bend 1.2 rad from its rest pose). A rotation
beyond it is slerped back towards the rest rotation until it is exactly on the limit.
The test and the slerp need no acos: q is past the limit when |q . q_rest| < cos(max_angle),
and the slerp's weights follow from sin and cos of the limit (`clamp`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from engine.math import small as sm


@dataclass
class Chain:
    """Joints from the base of the chain to its end effector (the last joint's origin)."""

    names: list[str]
    offsets: list[sm.Vec]           # each joint's translation in its parent's space
    rest: list[sm.Quat]             # rest (bind) local rotations: the limits' reference
    rotations: list[sm.Quat]        # current local rotations (what the solvers change)
    max_angle: list[float]          # half-angle limits from `rest`, radians
    base_pos: sm.Vec = (0.0, 0.0, 0.0)   # the first joint's parent, in model space
    base_rot: sm.Quat = sm.IDENTITY
    priority: list[int] = field(default_factory=list)   # CCD visiting order (chain indices)
    # world (model-space) positions and rotations of the joints, kept by forward(); not the
    # end effector's rotation (world_rot[-1]), as no joint of the chain hangs from it
    positions: list[sm.Vec] = field(default_factory=list)
    world_rot: list[sm.Quat] = field(default_factory=list)
    # cos and sin of max_angle, for the acos-free limit test and slerp (clamp_to_limit)
    cos_limit: list[float] = field(init=False, repr=False)
    sin_limit: list[float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # plain Python floats: numpy scalars would make the per-joint arithmetic 10x slower
        def floats(v):
            return tuple(float(x) for x in v)

        self.offsets = [floats(o) for o in self.offsets]
        self.rest = [floats(q) for q in self.rest]
        self.rotations = [floats(q) for q in self.rotations]
        self.max_angle = [float(a) for a in self.max_angle]
        self.base_pos, self.base_rot = floats(self.base_pos), floats(self.base_rot)
        self.cos_limit = [math.cos(a) for a in self.max_angle]
        self.sin_limit = [math.sin(a) for a in self.max_angle]

    def __len__(self) -> int:
        return len(self.names)

    @property
    def effector(self) -> sm.Vec:
        return self.positions[-1]

    def reach(self) -> float:
        """The longest distance from the first joint the effector can be (all straight)."""
        return sum(sm.norm(o) for o in self.offsets[1:])

    def forward(self, start: int = 0, stop: int | None = None, turned: bool = False) -> None:
        """Recompute model-space positions and rotations of joints start .. stop - 1
        (`turned`: joint `start` only turned, so its position is current already)."""
        if not self.positions:
            self.positions = [(0.0, 0.0, 0.0)] * len(self)
            self.world_rot = [sm.IDENTITY] * len(self)
            start, stop, turned = 0, None, False
        positions, world_rot, offsets, rotations = self.positions, self.world_rot, self.offsets, self.rotations
        if turned:
            world_rot[start] = sm.qmul(self.base_rot if start == 0 else world_rot[start - 1], rotations[start])
            start += 1
        last = len(self) - 1
        for i in range(start, len(self) if stop is None else stop):
            if i == 0:
                (x, y, z, w), (px, py, pz) = self.base_rot, self.base_pos
            else:
                (x, y, z, w), (px, py, pz) = world_rot[i - 1], positions[i - 1]
            vx, vy, vz = offsets[i]
            # position: parent + q v q* (written out), rotation: q * local
            tx, ty, tz = 2 * (y * vz - z * vy), 2 * (z * vx - x * vz), 2 * (x * vy - y * vx)
            positions[i] = (px + vx + w * tx + y * tz - z * ty, py + vy + w * ty + z * tx - x * tz,
                            pz + vz + w * tz + x * ty - y * tx)
            if i == last:
                break   # the end effector's own rotation moves nothing in the chain: not kept
            bx, by, bz, bw = rotations[i]
            world_rot[i] = (w * bx + x * bw + y * bz - z * by, w * by - x * bz + y * bw + z * bx,
                            w * bz + x * by - y * bx + z * bw, w * bw - x * bx - y * by - z * bz)

    def parent_frame(self, i: int) -> tuple[sm.Vec, sm.Quat]:
        """Model-space position and rotation of joint i's parent."""
        if i == 0:
            return self.base_pos, self.base_rot
        return self.positions[i - 1], self.world_rot[i - 1]

    def clamp(self, i: int, q: sm.Quat) -> sm.Quat:
        """q, or the rotation on joint i's limit between its rest rotation and q."""
        return clamp_to_limit(q, self.rest[i], self.cos_limit[i], self.sin_limit[i])

    def limit_error(self) -> float:
        """How far the worst joint is past its limit (radians of the measure; 0 if none)."""
        worst = 0.0
        for q, rest, limit in zip(self.rotations, self.rest, self.max_angle, strict=True):
            c = math.acos(min(1.0, abs(sm.qdot(q, rest))))
            worst = max(worst, c - limit)
        return worst


def clamp_to_limit(q: sm.Quat, rest: sm.Quat, cos_limit: float, sin_limit: float) -> sm.Quat:
    """slerp(rest, q, limit / c) where c = acos|q . rest| exceeds the limit, else q. With
    d = |q . rest| the slerp's weights are sin(c - limit) / sin c = cos_limit - d sin_limit / s
    and sin(limit) / s, s = sqrt(1 - d^2): no trigonometry per call (q's sign is taken
    so that the short way round is used, as q and -q are one rotation)."""
    d = q[0] * rest[0] + q[1] * rest[1] + q[2] * rest[2] + q[3] * rest[3]
    if not -cos_limit < d < cos_limit:
        return q
    wb = sin_limit / math.sqrt(1.0 - d * d)
    wa = cos_limit - abs(d) * wb
    if d < 0:
        wb = -wb
    x, y, z, w = wa * rest[0] + wb * q[0], wa * rest[1] + wb * q[1], wa * rest[2] + wb * q[2], wa * rest[3] + wb * q[3]
    m = 1.0 / math.sqrt(x * x + y * y + z * z + w * w)
    return (x * m, y * m, z * m, w * m)


def distance(a: sm.Vec, b: sm.Vec) -> float:
    return sm.norm(sm.sub(a, b))


def iterate(one_pass, chain: Chain, target: sm.Vec, passes: int, tolerance: float) -> int:
    """Run `one_pass(chain, target)` up to `passes` times, stopping once the effector is
    within `tolerance` (m) of the target; returns the passes run (every solver's loop)."""
    chain.forward()
    for k in range(passes):
        if distance(chain.effector, target) < tolerance:
            return k
        one_pass(chain, target)
    return passes
