"""Issue 14's ragdoll row: ms per frame of games/ragdoll.yaml (update, no render) while
the guy falls and once he lies still, beside PyBullet stepping the same 17 capsules
(masses, inertias from its own capsule shapes, the same start poses and velocities at
the hit, point-to-point joints at the same anchors, a floor, friction 0.8, 4 steps of
1/240 s per frame). PyBullet's constraints there are ball joints without the hinges'
axes and without any limit (createConstraint has no cone or twist limits; a limited
ragdoll needs a URDF multibody, not built here), so its figure is a lower bound on the
work."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from benchmarks.registry import bench
from benchmarks.timing import median_time
from engine.math import quat

ROOT = Path(__file__).resolve().parents[1]
FALL, REST = 60, 60   # frames timed after the hit, and from 5 s on


def ours() -> tuple[float, float, object]:
    """Median ms per frame during the fall and at rest; the app at the hit (for PyBullet)."""
    from engine.run.app import App

    app = App.load(str(ROOT / "games/ragdoll.yaml"))
    st = app.resources.ragdolls[0]
    while st.limp_at is None:
        app.step()
    ps = app.resources.physics
    start = (ps.bodies.x[st.index].copy(), ps.bodies.q[st.index].copy(), ps.bodies.v[st.index].copy(),
             ps.bodies.w[st.index].copy())
    fall = median_time(app.step, FALL)
    while app.frame < 300:
        app.step()
    return fall * 1e3, median_time(app.step, REST) * 1e3, (st, start, ps)


def pybullet(st, start, ps) -> tuple[float, float]:
    """The same bodies and ball joints in PyBullet from the hit on: median ms per frame
    over the fall and from 5 s on."""
    import pybullet as pb

    from engine.physics.ragdoll_pose import constraints

    c = pb.connect(pb.DIRECT)
    pb.setGravity(0, -9.81, 0, physicsClientId=c)
    pb.setTimeStep(1 / 240, physicsClientId=c)
    floor = pb.createCollisionShape(pb.GEOM_PLANE, planeNormal=[0, 1, 0], physicsClientId=c)
    pb.changeDynamics(pb.createMultiBody(0, floor, physicsClientId=c), -1, lateralFriction=0.8, physicsClientId=c)
    z_to_y = quat.from_axis_angle(np.array([1.0, 0.0, 0.0]), -math.pi / 2)   # its capsules lie along z
    f = st.fit
    x, q, v, w = start
    ids = []
    for k in range(len(f.bones)):
        shape = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=float(f.radius[k]), height=float(f.height[k]),
                                        physicsClientId=c)
        body = pb.createMultiBody(float(f.mass[k]), shape, basePosition=x[k].tolist(),
                                  baseOrientation=quat.mul(q[k], z_to_y).tolist(), physicsClientId=c)
        pb.resetBaseVelocity(body, v[k].tolist(), w[k].tolist(), physicsClientId=c)
        pb.changeDynamics(body, -1, lateralFriction=0.8, physicsClientId=c)
        ids.append(body)
    specs, _, _ = constraints(f, st.bind, np.arange(len(f.bones)))
    to_z = quat.conj(z_to_y)
    for _, a, b, ra, rb, _, _ in specs:   # anchors in the bodies' frames, turned into PyBullet's
        pb.createConstraint(ids[a], -1, ids[b], -1, pb.JOINT_POINT2POINT, [0, 0, 0],
                            quat.rotate(to_z, ra).tolist(), quat.rotate(to_z, rb).tolist(), physicsClientId=c)
    for i in range(len(ids)):
        for j in range(i + 1, len(ids)):
            if (min(st.index[i], st.index[j]), max(st.index[i], st.index[j])) in ps.colliders.skip:
                pb.setCollisionFilterPair(ids[i], ids[j], -1, -1, 0, physicsClientId=c)

    def frame() -> float:
        t0 = time.perf_counter()
        for _ in range(4):
            pb.stepSimulation(physicsClientId=c)
        return time.perf_counter() - t0

    fall = [frame() for _ in range(FALL)]
    for _ in range(300 - st.limp_at - FALL):
        frame()
    rest = [frame() for _ in range(REST)]
    pb.disconnect(c)
    return float(np.median(fall)) * 1e3, float(np.median(rest)) * 1e3


def rows() -> list[tuple[str, float, str, str]]:
    from benchmarks import pybullet_chain

    fall, rest, hit = ours()
    out = [("ragdoll.yaml per frame (no render), falling", fall, "ms", "<= 2x PyBullet (issue 23)"),
           ("  lying still (from 5 s)", rest, "ms", "<= 2x PyBullet (issue 23)")]
    if pybullet_chain.available():
        pf, pr = pybullet(*hit)
        out += [("  PyBullet, same capsules, ball joints, no limits: falling", pf, "ms", f"ratio {fall / pf:.1f}x"),
                ("  PyBullet lying still", pr, "ms", f"ratio {rest / pr:.1f}x")]
    return out


bench(rows, "ragdoll")
