"""The hw4 chain built in PyBullet the same way (one free body per capsule link, a
point-to-point constraint per joint, maximal coordinates), for side-by-side timings.
PyBullet is an optional benchmark dependency: `pip install pybullet`."""

from __future__ import annotations

import math

import numpy as np


def available() -> bool:
    try:
        import pybullet  # noqa: F401
    except ImportError:
        return False
    return True


class Chain:
    """links capsules 0.1 m long, 0.1 kg, radius 0.012, hanging from (0, 2.5, 0) and
    released straight at `release_angle` degrees; gravity -9.81 along Y; dt 1/240 s."""

    def __init__(self, links: int, release_angle: float = 30.0, length: float = 0.1, mass: float = 0.1,
                 radius: float = 0.012, anchor=(0.0, 2.5, 0.0)) -> None:
        import pybullet as pb

        self.pb = pb
        self.client = pb.connect(pb.DIRECT)
        pb.setGravity(0, -9.81, 0, physicsClientId=self.client)
        pb.setTimeStep(1 / 240, physicsClientId=self.client)
        theta = math.radians(release_angle)
        down = np.array([math.sin(theta), -math.cos(theta), 0.0])
        # PyBullet's capsule lies along its local z; turn z onto the chain's upward direction
        up = -down
        axis = np.cross([0.0, 0.0, 1.0], up)
        angle = math.acos(float(np.clip(up[2], -1, 1)))
        axis = axis / np.linalg.norm(axis)
        orn = [*(axis * math.sin(angle / 2)), math.cos(angle / 2)]
        shape = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=radius, height=length - 2 * radius,
                                        physicsClientId=self.client)
        self.bodies, self.joints = [], []
        half = length / 2
        prev = None
        for i in range(links):
            center = np.asarray(anchor) + down * (i + 0.5) * length
            body = pb.createMultiBody(mass, shape, -1, center.tolist(), orn, physicsClientId=self.client)
            pb.setCollisionFilterGroupMask(body, -1, 0, 0, physicsClientId=self.client)
            pb.changeDynamics(body, -1, linearDamping=0, angularDamping=0, physicsClientId=self.client)
            if prev is None:
                c = pb.createConstraint(body, -1, -1, -1, pb.JOINT_POINT2POINT, [0, 0, 0], [0, 0, half],
                                        list(anchor), physicsClientId=self.client)
                self.joints.append((body, None))
            else:
                c = pb.createConstraint(prev, -1, body, -1, pb.JOINT_POINT2POINT, [0, 0, 0], [0, 0, -half],
                                        [0, 0, half], physicsClientId=self.client)
                self.joints.append((prev, body))
            pb.changeConstraint(c, maxForce=1e9, physicsClientId=self.client)
            self.bodies.append(body)
            prev = body
        self.anchor, self.half = np.asarray(anchor, dtype=float), half

    def step(self) -> None:
        self.pb.stepSimulation(physicsClientId=self.client)

    def gap(self) -> float:
        """The largest joint gap (m)."""
        pb, c = self.pb, self.client
        ends = []
        for b in self.bodies:
            pos, orn = pb.getBasePositionAndOrientation(b, physicsClientId=c)
            m = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
            ends.append((np.array(pos) + m[:, 2] * self.half, np.array(pos) - m[:, 2] * self.half))
        gaps = [np.linalg.norm(ends[0][0] - self.anchor)]
        gaps += [np.linalg.norm(ends[i][1] - ends[i + 1][0]) for i in range(len(ends) - 1)]
        return float(max(gaps))

    def close(self) -> None:
        self.pb.disconnect(physicsClientId=self.client)
