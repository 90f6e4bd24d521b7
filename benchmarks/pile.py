"""Piles of 0.2 m boxes for the contacts benchmark, built the same way in the engine and in
PyBullet: `n` boxes (1 kg, friction 0.5, no bounce) in a loose grid of columns 0.3 m
apart, layers 0.3 m apart, each turned by a seeded random yaw and a small tilt, dropped
on the floor; dt 1/240 s, 4 steps per 1/60 s frame. Measured: ms per frame, the share at
rest (under 0.05 m/s) after 8 s, the deepest penetration into the floor or another box."""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

import numpy as np

SIZE = 0.2
SPACING = 0.3
REST_SPEED = 0.05


def layout(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Centres (n, 3) and orientations (n, 4) [x, y, z, w] of the pile's boxes."""
    side = max(1, math.ceil(math.sqrt(n / 4)))
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    layer, cell = divmod(k, side * side)
    row, col = divmod(cell, side)
    x = (col - (side - 1) / 2) * SPACING + rng.uniform(-0.03, 0.03, n)
    z = (row - (side - 1) / 2) * SPACING + rng.uniform(-0.03, 0.03, n)
    y = 0.15 + layer * SPACING
    axis = rng.normal(size=(n, 3)) * [0.15, 1.0, 0.15]
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = rng.uniform(-math.pi, math.pi, n)
    q = np.concatenate([axis * np.sin(angle / 2)[:, None], np.cos(angle / 2)[:, None]], axis=1)
    return np.stack([x, y, z], axis=1), q


def scene_text(n: int, sleep: bool = True, seed: int = 0) -> str:
    """The engine's YAML scene for the pile."""
    x, q = layout(n, seed)
    lines = ["name: pile", "settings: {dt: 0.016666666666666666}",
             f"physics: {{integrator: rattle, substeps: 4, friction: 0.5, sleep: {str(sleep).lower()}}}", "entities:"]
    for k in range(n):
        lines += [f"  - name: box{k}",
                  f"    transform: {{position: [{float(x[k, 0])!r}, {float(x[k, 1])!r}, {float(x[k, 2])!r}], "
                  f"rotation: [{float(q[k, 0])!r}, {float(q[k, 1])!r}, {float(q[k, 2])!r}, {float(q[k, 3])!r}]}}",
                  f"    shape: {{kind: box, size: [{SIZE}, {SIZE}, {SIZE}]}}",
                  "    rigid_body: {mass: 1.0}"]
    return "\n".join(lines) + "\n"


def stack_text(n: int) -> str:
    """n boxes stacked exactly on each other (sleep off: the solver alone holds them)."""
    lines = ["name: stack", "physics: {integrator: rattle, substeps: 4, friction: 0.5, sleep: false}", "entities:"]
    for k in range(n):
        lines += [f"  - name: box{k}", f"    transform: {{position: [0.0, {0.1 + 0.2 * k!r}, 0.0]}}",
                  "    shape: {kind: box, size: [0.2, 0.2, 0.2]}", "    rigid_body: {mass: 1.0}"]
    return "\n".join(lines) + "\n"


def load_engine(text: str):
    """An App for the scene text (written to a temporary file)."""
    from engine.run.app import App

    path = Path(tempfile.mkdtemp()) / "pile.yaml"
    path.write_text(text)
    return App.load(str(path))


def _penetration_engine(app) -> float:
    """The deepest overlap now: box into floor, box into box (the engine's own narrow phase)."""
    from engine.physics import collide

    ps = app.resources.physics
    saved = ps.bodies.inv_mass.copy()
    ps.bodies.inv_mass[:] = 1.0   # count sleeping bodies too
    con = collide.find(ps.colliders, ps.bodies)
    ps.bodies.inv_mass[:] = saved
    return float(con.depth.max()) if len(con) else 0.0


def run_engine(n: int, seconds: float = 8.0, sleep: bool = True) -> dict:
    """Frame times (s), share at rest, deepest penetration (m) sampled every 10 frames, lowest centre."""
    app = load_engine(scene_text(n, sleep))
    ps = app.resources.physics
    times, deepest, lowest = [], 0.0, np.inf
    for f in range(round(seconds * 60)):
        t0 = time.perf_counter()
        app.step()
        times.append(time.perf_counter() - t0)
        if f % 10 == 9:
            deepest = max(deepest, _penetration_engine(app))
            lowest = min(lowest, float(ps.bodies.x[:, 1].min()))
    speed = np.linalg.norm(ps.bodies.v, axis=1)
    return {"frame": times, "rest": float(np.mean(speed < REST_SPEED)), "depth": deepest, "lowest": lowest}


def available() -> bool:
    try:
        import pybullet  # noqa: F401
    except ImportError:
        return False
    return True


def run_pybullet(n: int, seconds: float = 8.0) -> dict:
    """The same pile in PyBullet (Y up: gravity along -Y, a plane with normal +Y)."""
    import pybullet as pb

    c = pb.connect(pb.DIRECT)
    pb.setGravity(0, -9.81, 0, physicsClientId=c)
    pb.setTimeStep(1 / 240, physicsClientId=c)
    plane = pb.createCollisionShape(pb.GEOM_PLANE, planeNormal=[0, 1, 0], physicsClientId=c)
    floor = pb.createMultiBody(0, plane, physicsClientId=c)
    pb.changeDynamics(floor, -1, lateralFriction=0.5, restitution=0.0, physicsClientId=c)
    box = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[SIZE / 2] * 3, physicsClientId=c)
    x, q = layout(n)
    ids = []
    for k in range(n):
        body = pb.createMultiBody(1.0, box, -1, x[k].tolist(), q[k].tolist(), physicsClientId=c)
        pb.changeDynamics(body, -1, lateralFriction=0.5, restitution=0.0, linearDamping=0.0, angularDamping=0.0,
                          physicsClientId=c)
        ids.append(body)
    times, deepest, lowest = [], 0.0, np.inf
    for f in range(round(seconds * 60)):
        t0 = time.perf_counter()
        for _ in range(4):
            pb.stepSimulation(physicsClientId=c)
        times.append(time.perf_counter() - t0)
        if f % 10 == 9:
            pts = pb.getContactPoints(physicsClientId=c)
            if pts:
                deepest = max(deepest, -min(p[8] for p in pts))
            lowest = min(lowest, min(pb.getBasePositionAndOrientation(b, physicsClientId=c)[0][1] for b in ids))
    speed = np.array([np.linalg.norm(pb.getBaseVelocity(b, physicsClientId=c)[0]) for b in ids])
    pb.disconnect(physicsClientId=c)
    return {"frame": times, "rest": float(np.mean(speed < REST_SPEED)), "depth": deepest, "lowest": lowest}


def run_stack(n: int = 40, seconds: float = 10.0) -> dict:
    """The n-box stack with sleep off: the largest drift (m), tilt (degrees) and sink (m)."""
    app = load_engine(stack_text(n))
    b = app.resources.physics.bodies
    start = 0.1 + 0.2 * np.arange(n)
    drift = tilt = sink = 0.0
    for _ in range(round(seconds * 60)):
        app.step()
        drift = max(drift, float(np.linalg.norm(b.x[:, [0, 2]], axis=1).max()))
        tilt = max(tilt, float(2 * np.degrees(np.arccos(np.clip(np.abs(b.q[:, 3]), 0, 1))).max()))
        sink = max(sink, float((start - b.x[:, 1]).max()))
    return {"drift": drift, "tilt": tilt, "sink": sink}


def impact_rows(sizes=(100, 300), frames: int = 300) -> list[tuple[str, float, str, str]]:
    """Issue 23's pile rows: ms per frame over frames 2 to `frames` after the drop (the
    impact and the settling, the frames that matter), mean and p95, the engine (sleep on,
    as scenes run) beside PyBullet in the same run; targets mean <= 1.0x, p95 <= 2x."""
    out = []
    for n in sizes:
        ours = np.array(run_engine(n, frames / 60)["frame"][1:]) * 1e3
        out.append((f"pile of {n}, frames 2-{frames}: mean / p95", float(ours.mean()), "ms",
                    f"p95 {np.percentile(ours, 95):.1f} ms"))
        if available():
            theirs = np.array(run_pybullet(n, frames / 60)["frame"][1:]) * 1e3
            out.append(("  PyBullet, same pile: mean / p95", float(theirs.mean()), "ms",
                        f"p95 {np.percentile(theirs, 95):.1f} ms"))
            out.append(("  ratio mean / p95", ours.mean() / theirs.mean(), "x",
                        f"{np.percentile(ours, 95) / np.percentile(theirs, 95):.1f}x (targets <= 1.0x / <= 2x)"))
    return out
