"""Issue 14's ragdoll row: ms per frame of games/ragdoll.yaml (update, no render) while
the guy falls and once he lies still, beside PyBullet stepping the same 17 capsules
(masses, inertias from its own capsule shapes, the same start poses and velocities at
the hit, point-to-point joints at the same anchors, a floor, friction 0.8, 4 steps of
1/240 s per frame). PyBullet's constraints there are ball joints without the hinges'
axes and without any limit (createConstraint has no cone or twist limits; a limited
ragdoll needs a URDF multibody, not built here), so its figure is a lower bound on the
work. The two take turns ten frames at a time (ours, then PyBullet's), so a change in
the machine's speed while it runs (a shared VM's drifts by up to 2x within minutes)
reaches both alike and their ratio holds."""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from benchmarks.registry import bench
from engine.math import quat

ROOT = Path(__file__).resolve().parents[1]
FALL, REST = 60, 60   # frames timed after the hit, and from 5 s on
BLOCK = 10            # frames each takes in turn: both warm, both through the same stretch of the machine's speed


def _at_hit():
    """The app stepped to the hit, and the guy's bodies' state there (for PyBullet)."""
    from engine.run.app import App

    app = App.load(str(ROOT / "games/ragdoll.yaml"))
    st = app.resources.ragdolls[0]
    while st.limp_at is None:
        app.step()
    ps = app.resources.physics
    start = (ps.bodies.x[st.index].copy(), ps.bodies.q[st.index].copy(), ps.bodies.v[st.index].copy(),
             ps.bodies.w[st.index].copy())
    return app, (st, start, ps)


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def pybullet(st, start, ps):
    """The same bodies and ball joints in PyBullet from the hit on: (a frame's four
    steps, the disconnect)."""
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

    def frame() -> None:
        for _ in range(4):
            pb.stepSimulation(physicsClientId=c)

    return frame, lambda: pb.disconnect(c)


def rows() -> list[tuple[str, float, str, str]]:
    """Median ms per frame over the fall and from 5 s on, ours and (where installed)
    PyBullet's, frame for frame in turn."""
    from benchmarks import pybullet_chain

    app, state = _at_hit()
    theirs, close = pybullet(*state) if pybullet_chain.available() else (None, None)
    times: dict[str, list[float]] = {"fall": [], "fall_pb": [], "rest": [], "rest_pb": []}
    hit = app.frame
    frames = list(range(hit, 300 + REST))   # the fall's FALL frames from the hit, the rest's REST from 300
    for k in range(0, len(frames), BLOCK):   # BLOCK frames of ours, then as many of PyBullet's
        block = frames[k:k + BLOCK]
        ours = [_timed(app.step) for _ in block]
        pb = [_timed(theirs) if theirs is not None else 0.0 for _ in block]
        for frame, t, u in zip(block, ours, pb, strict=True):
            phase = "fall" if frame < hit + FALL else ("rest" if frame >= 300 else None)
            if phase:
                times[phase].append(t)
                times[phase + "_pb"].append(u)
    if close is not None:
        close()
    fall, rest = (float(np.median(times[k])) * 1e3 for k in ("fall", "rest"))
    out = [("ragdoll.yaml per frame (no render), falling", fall, "ms", "<= 2x PyBullet (issue 23)"),
           ("  lying still (from 5 s)", rest, "ms", "<= 2x PyBullet (issue 23)")]
    if theirs is not None:
        pf, pr = (float(np.median(times[k])) * 1e3 for k in ("fall_pb", "rest_pb"))
        out += [("  PyBullet, same capsules, ball joints, no limits: falling", pf, "ms", f"ratio {fall / pf:.1f}x"),
                ("  PyBullet lying still", pr, "ms", f"ratio {rest / pr:.1f}x")]
    return out


bench(rows, "ragdoll")
