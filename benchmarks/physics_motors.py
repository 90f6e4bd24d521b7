"""Joint motors' cost: ms per frame (4 sub-steps of 1/240 s) of a 16-link hanging chain
of ball joints with and without a PD servo on every joint, in the same run, and the
first frame of a fresh process whose servo meets its torque limit (the motors' compiled
stage and the solver's Gauss-Seidel load from numba's cache: warm; `rm engine/physics/
__pycache__/{motor_kernel,solver_kernels}*` before a run for the cold figure). PyBullet's motors need a URDF
multibody, not built here, so there is no PyBullet column."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np

from benchmarks.timing import ROOT, median_time

LINKS = 16
SERVO = {"target": [0, 0, 0, 1], "stiffness": 5.0, "damping": 0.2, "max_torque": 3.0}
FIRST = """
import time
t0 = time.perf_counter()
from engine.physics import World
w = World(substeps=4, floor=False, sleep=False)
rod = w.add_body("box", size=(0.05, 1.0, 0.05), mass=1.0, position=(0, -0.5, 0))
w.add_joint("hinge", rod, None, anchor_a=(0, 0.5, 0), axis_a=(0, 0, 1), axis_b=(0, 0, 1),
            motor={"angle": 1.5, "stiffness": 1e4, "damping": 100.0, "max_torque": 2.0})
t1 = time.perf_counter()
w.step(1 / 60)
print(time.perf_counter() - t1)
"""


def chain(motors: bool):
    """The chain, swung 0.3 rad out; with motors each joint servos to the straight pose."""
    from engine.physics import World

    w = World(substeps=4, floor=False, sleep=False)
    prev, top = None, np.array([0.0, 2.0, 0.0])
    for i in range(LINKS):
        body = w.add_body("box", size=(0.04, 0.1, 0.04), mass=0.2, position=top - [0.0, 0.05 + 0.1 * i, 0.0])
        motor = {"motor": SERVO} if motors else {}
        if prev is None:
            w.add_joint("ball", body, None, anchor_a=(0, 0.05, 0), anchor_b=top, **motor)
        else:
            w.add_joint("ball", body, prev, anchor_a=(0, 0.05, 0), anchor_b=(0, -0.05, 0), **motor)
        prev = body
    w.bodies.v[:, 0] = np.linspace(0.1, 1.6, LINKS)
    return w


def rows() -> list[tuple[str, float, str, str]]:
    out = []
    for motors in (False, True):
        w = chain(motors)
        w.step(1 / 60)
        out.append((f"chain of {LINKS} ball joints per frame, {'a servo on every joint' if motors else 'no motors'}",
                    median_time(lambda w=w: w.step(1 / 60), 30) * 1e3, "ms", "(comparison)" if not motors else ""))
    t = time.perf_counter()
    first = float(subprocess.run([sys.executable, "-c", FIRST], cwd=ROOT, capture_output=True, text=True,
                                 check=True).stdout.strip())
    out.append(("first frame of a fresh process with a torque-limited servo (warm numba cache)", first * 1e3, "ms",
                f"(process {time.perf_counter() - t:.1f} s)"))
    return out
