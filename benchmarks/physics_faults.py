"""Issue 23's fault corpus, the engine's World beside PyBullet on the same bodies in the
same run (`python -m benchmarks.run physics_faults`): dt 1/240 s, 4 steps per 1/60 s
frame, sleep off, friction 0.5 per contact (PyBullet multiplies its bodies' frictions:
the ramp gets 1.0 and the box 0.5 there). The rows are figures, not times."""

from __future__ import annotations

import numpy as np

G = 9.81
FRAMES_5S = 300


class Engine:
    """The engine's side: an engine.physics.World with the scene's defaults."""

    def __init__(self, floor: bool = True, gravity: float = G) -> None:
        from engine.physics import World

        self.w = World(gravity=(0, -gravity, 0), substeps=4, sleep=False, floor=floor, friction=0.5)

    def box(self, size, pos, q=(0, 0, 0, 1), mass=1.0, fixed=False, v=(0, 0, 0)) -> int:
        return self.w.add_body("box", size=size, position=pos, rotation=q, mass=mass, fixed=fixed, velocity=v)

    def ball(self, r, pos, v, mass=1.0) -> int:
        return self.w.add_body("sphere", radius=r, position=pos, velocity=v, mass=mass)

    def frame(self) -> None:
        self.w.step(1 / 60)

    def state(self, k) -> tuple[np.ndarray, np.ndarray]:
        return self.w.position(k), self.w.velocity(k)


class Bullet:
    """PyBullet's side (Y up: gravity along -Y, a plane with normal +Y)."""

    def __init__(self, floor: bool = True, gravity: float = G) -> None:
        import pybullet as pb

        self.pb = pb
        self.c = pb.connect(pb.DIRECT)
        pb.setGravity(0, -gravity, 0, physicsClientId=self.c)
        pb.setTimeStep(1 / 240, physicsClientId=self.c)
        if floor:
            plane = pb.createCollisionShape(pb.GEOM_PLANE, planeNormal=[0, 1, 0], physicsClientId=self.c)
            ground = pb.createMultiBody(0, plane, physicsClientId=self.c)
            pb.changeDynamics(ground, -1, lateralFriction=1.0, physicsClientId=self.c)

    def _body(self, shape, mass, pos, q, v, friction) -> int:
        pb = self.pb
        k = pb.createMultiBody(mass, shape, -1, list(pos), list(q), physicsClientId=self.c)
        pb.changeDynamics(k, -1, lateralFriction=friction, restitution=0.0, linearDamping=0.0, angularDamping=0.0,
                          physicsClientId=self.c)
        pb.resetBaseVelocity(k, list(v), [0, 0, 0], physicsClientId=self.c)
        return k

    def box(self, size, pos, q=(0, 0, 0, 1), mass=1.0, fixed=False, v=(0, 0, 0)) -> int:
        shape = self.pb.createCollisionShape(self.pb.GEOM_BOX, halfExtents=[s / 2 for s in size],
                                             physicsClientId=self.c)
        return self._body(shape, 0.0 if fixed else mass, pos, q, v, 1.0 if fixed else 0.5)

    def ball(self, r, pos, v, mass=1.0) -> int:
        shape = self.pb.createCollisionShape(self.pb.GEOM_SPHERE, radius=r, physicsClientId=self.c)
        return self._body(shape, mass, pos, (0, 0, 0, 1), v, 0.5)

    def frame(self) -> None:
        for _ in range(4):
            self.pb.stepSimulation(physicsClientId=self.c)

    def state(self, k) -> tuple[np.ndarray, np.ndarray]:
        x = self.pb.getBasePositionAndOrientation(k, physicsClientId=self.c)[0]
        return np.array(x), np.array(self.pb.getBaseVelocity(k, physicsClientId=self.c)[0])


def _ramp(sim, deg: float, length: float):
    """A fixed 0.2 m thick ramp turned `deg` about z, a 0.2 m box on it near its top end;
    the box and the ramp's local +x (uphill)."""
    from engine.math import quat

    q = quat.from_axis_angle([0.0, 0.0, 1.0], np.radians(deg))
    r = quat.to_matrix(q[None])[0]
    sim.box((length, 0.2, 1.0), (0, 1, 0), q, fixed=True)
    return sim.box((0.2, 0.2, 0.2), np.array([0, 1, 0]) + r @ [length / 2 - 0.3, 0.2, 0], q), r[:, 0]


def creep(sim) -> tuple[float, float]:
    """20 degrees, friction 0.5: metres crept over 5 s after 0.5 s, and the largest
    |dx/dt - v| (m/s) over those frames."""
    box, up = _ramp(sim, 20, 4.0)
    xs, vs = [], []
    for _ in range(330):
        sim.frame()
        x, v = sim.state(box)
        xs.append(x)
        vs.append(v)
    xs, vs = np.array(xs), np.array(vs)
    return abs(float((xs[-1] - xs[30]) @ up)), float(np.abs(np.diff(xs[30:], axis=0) * 60 - vs[31:]).max())


def slide(sim) -> float:
    """30 degrees, friction 0.5, 3 s: metres ahead of a t^2 / 2."""
    box, up = _ramp(sim, 30, 8.0)
    x0 = sim.state(box)[0]
    for _ in range(180):
        sim.frame()
    a = G * (np.sin(np.radians(30)) - 0.5 * np.cos(np.radians(30)))
    return float(-(sim.state(box)[0] - x0) @ up - 0.5 * a * 9.0)


def overlap(sim) -> tuple[float, float]:
    """20 boxes spawned inside each other: the largest jump in a frame (m) and the
    largest reported speed (m/s) over 2 s."""
    rng = np.random.default_rng(1)
    ids = [sim.box((0.2, 0.2, 0.2), (rng.uniform(-0.1, 0.1), 0.1 + 0.05 * k, rng.uniform(-0.1, 0.1)))
           for k in range(20)]
    prev = np.array([sim.state(k)[0] for k in ids])
    jump = fastest = 0.0
    for _ in range(120):
        sim.frame()
        x = np.array([sim.state(k)[0] for k in ids])
        fastest = max(fastest, max(float(np.linalg.norm(sim.state(k)[1])) for k in ids))
        jump = max(jump, float(np.linalg.norm(x - prev, axis=1).max()))
        prev = x
    return jump, fastest


def wall(sim, speed: float) -> bool:
    """A 10 cm ball at `speed` against a fixed 5 cm wall 1 m away: whether it passed."""
    sim.box((0.05, 2, 2), (1, 0, 0), fixed=True)
    ball = sim.ball(0.05, (0, 0, 0), (speed, 0, 0))
    for _ in range(30):
        sim.frame()
    return bool(sim.state(ball)[0][0] > 1.0)


def ratio(sim, heavy: float = 100.0, light: float = 0.1) -> float:
    """100 kg on 0.1 kg: seconds until the top box is 1 mm off its start (10: it stood)."""
    lo = sim.box((0.2, 0.2, 0.2), (0, 0.1, 0), mass=light)
    hi = sim.box((0.2, 0.2, 0.2), (0, 0.3, 0), mass=heavy)
    del lo
    for f in range(600):
        sim.frame()
        if np.abs(sim.state(hi)[0] - [0, 0.3, 0]).max() > 1e-3:
            return f / 60
    return 10.0


def rows() -> list[tuple[str, float, str, str]]:
    from benchmarks.pile import available

    sides = [("engine", Engine)] + ([("PyBullet", Bullet)] if available() else [])
    out = []
    for name, sim in sides:
        c, truth = creep(sim(floor=False))
        out.append((f"{name}: 20 deg, mu 0.5, creep over 5 s", c * 1e3, "mm", "<= 0.1 mm" if name == "engine" else ""))
        out.append((f"{name}:   largest |dx/dt - v|", truth * 1e3, "mm/s", "<= 1 mm/s" if name == "engine" else ""))
        out.append((f"{name}: 30 deg slide, ahead of a t^2/2 after 3 s", slide(sim(floor=False)) * 1e3, "mm",
                    "|.| <= 1 mm" if name == "engine" else ""))
        jump, fastest = overlap(sim())
        out.append((f"{name}: 20 overlapping boxes, largest jump a frame", jump * 1e3, "mm",
                    f"fastest reported {fastest:.2f} m/s"))
        for speed in (200.0, 1000.0):
            out.append((f"{name}: 10 cm ball at {speed:.0f} m/s passes a fixed 5 cm wall",
                        float(wall(sim(floor=False, gravity=0.0), speed)), "", "0 (never)" if name == "engine" else ""))
        out.append((f"{name}: 100 kg on 0.1 kg, sleep off, stands for", ratio(sim()), "s",
                    ">= 10 s" if name == "engine" else ""))
    return out
