"""Issue 19's drift table: the 0.1 x 0.2 x 0.4 m box of 2 kg, no gravity, spun at
(0.01, 6, 0.01) rad/s for 20 s, in games/tumble.yaml with either rotation update, and in
PyBullet (optional: pip install pybullet) built the same way. Each gives the largest
relative change of |L| and of the kinetic energy over the run."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from engine.math import quat

ROOT = Path(__file__).resolve().parents[1]
SIZE, MASS, SPIN, SECONDS = (0.1, 0.2, 0.4), 2.0, (0.01, 6.0, 0.01), 20.0


def drift(q: np.ndarray, w: np.ndarray, inertia: np.ndarray) -> tuple[float, float]:
    """Largest relative changes of |L| and energy along orientations q (T, 4) and world
    angular velocities w (T, 3), from the first."""
    r = quat.to_matrix(q)
    wb = np.einsum("nji,nj->ni", r, w)
    size = np.linalg.norm(inertia * wb, axis=1)
    e = 0.5 * np.sum(inertia * wb * wb, axis=1)
    return float(np.abs(size / size[0] - 1).max()), float(np.abs(e / e[0] - 1).max())


def ours(dt: float, rotation: str) -> tuple[float, float]:
    """The box in games/tumble.yaml with `rotation` ("splitting" or "first_order")."""
    from engine.run.app import App

    app = App.load(str(ROOT / "games/tumble.yaml"), dt=dt)
    ps = app.resources.physics
    ps.params.rotation = rotation
    b, k = ps.bodies, ps.bodies.names.index("box")
    q, w = [b.q[k].copy()], [b.w[k].copy()]
    for _ in range(round(SECONDS / dt)):
        app.step()
        q.append(b.q[k].copy())
        w.append(b.w[k].copy())
    return drift(np.array(q), np.array(w), b.inertia[k])


def pybullet(dt: float) -> tuple[float, float]:
    """The same box as one PyBullet body (its own box inertia, no damping, no gravity)."""
    import pybullet as pb

    from engine.physics.bodies import shape_inertia

    c = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(0, 0, 0, physicsClientId=c)
        pb.setTimeStep(dt, physicsClientId=c)
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[s / 2 for s in SIZE], physicsClientId=c)
        body = pb.createMultiBody(MASS, shape, -1, [0, 0, 0], [0, 0, 0, 1], physicsClientId=c)
        pb.changeDynamics(body, -1, linearDamping=0, angularDamping=0, physicsClientId=c)
        pb.resetBaseVelocity(body, [0, 0, 0], list(SPIN), physicsClientId=c)
        q, w = [], []
        for i in range(round(SECONDS / dt) + 1):
            if i:
                pb.stepSimulation(physicsClientId=c)
            q.append(pb.getBasePositionAndOrientation(body, physicsClientId=c)[1])
            w.append(pb.getBaseVelocity(body, physicsClientId=c)[1])
    finally:
        pb.disconnect(physicsClientId=c)
    return drift(np.array(q), np.array(w), shape_inertia("box", MASS, SIZE))
