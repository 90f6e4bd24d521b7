"""Running the `engine` command line (and plain scripts) the way a user does, in a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def engine(*args: str, cwd: Path | str = ROOT, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run `python -m engine.cli ARGS` and capture its output."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("DISPLAY", None)
    return subprocess.run([sys.executable, "-m", "engine.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def python(code: str, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run `python -c CODE ARGS` in a fresh interpreter from the project root (what a
    script sees on import) and capture its output."""
    return subprocess.run([sys.executable, "-c", code, *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def assert_one_line_error(proc: subprocess.CompletedProcess, *needles: str, code: int = 2) -> str:
    """Bad input: the given exit code, one `error: ` line on stderr, no traceback."""
    assert proc.returncode == code, (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("error: "), lines[0]
    assert "Traceback" not in proc.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


def skin_once(palette, positions, joints, weights, method: str = "linear", label: str = "mesh"):
    """(V, 3) positions from the CPU skinning job for one palette: the mesh prepared and its
    output made here, as a caller that skins once would (engine/animation/skinning.py)."""
    import numpy as np

    from engine.animation import dqs
    from engine.animation.skinning import output, prepare

    mesh = prepare(positions, joints, weights, np.result_type(palette, positions))
    return dqs.skin(method, palette, mesh, output(mesh), label)


def random_bodies(n: int, rng):
    """n bodies at seeded random positions and orientations, at rest, with random masses
    (0.5 to 2 kg) and principal moments (0.05 to 0.2): engine.physics.bodies.Bodies."""
    import numpy as np

    from engine.physics.bodies import Bodies

    x = rng.normal(size=(n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    return Bodies([str(i) for i in range(n)], x, q, np.zeros((n, 3)), np.zeros((n, 3)),
                  rng.uniform(0.5, 2.0, size=n), rng.uniform(0.05, 0.2, size=(n, 3)))
