"""Running the `engine` command line (and plain scripts) the way a user does, in a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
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


def limp_guy(after: int = 10):
    """games/ragdoll.yaml stepped until the ball makes him limp, then `after` frames more:
    (app, its physics, his ragdoll state)."""
    from engine.run.app import App

    app = App.load(str(ROOT / "games" / "ragdoll.yaml"))
    st = app.resources.ragdolls[0]
    while st.limp_at is None:
        app.step()
        assert app.frame < 150, "the ball never hit him"
    for _ in range(after):
        app.step()
    return app, app.resources.physics, st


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


def dense_gauss_seidel(k, rhs, lam, m: int, mu, passes: int, tol: float = 0.0):
    """An independent reference in plain numpy: projected Gauss-Seidel on a dense
    K lambda = rhs for m contacts in threes (normal >= 0 first, then both tangents from
    the same impulses scaled into the disc of radius mu[c] times the normal) and free
    rows after them; improves `lam` in place, `passes` times or until no impulse changes
    by tol or more. Returns the passes run."""
    import numpy as np

    for it in range(passes):
        biggest = 0.0
        for c in range(m):
            i = 3 * c
            old = lam[i:i + 3].copy()
            if k[i, i] > 1e-300:
                lam[i] = max(lam[i] + (rhs[i] - k[i] @ lam) / k[i, i], 0.0)
            t = lam[i + 1:i + 3] + (rhs[i + 1:i + 3] - k[i + 1:i + 3] @ lam) / np.diag(k)[i + 1:i + 3]
            size = np.hypot(*t)
            if size > mu[c] * lam[i]:
                t *= mu[c] * lam[i] / size
            lam[i + 1:i + 3] = t
            biggest = max(biggest, float(np.abs(lam[i:i + 3] - old).max()))
        for r in range(3 * m, len(rhs)):
            delta = (rhs[r] - k[r] @ lam) / k[r, r]
            lam[r] += delta
            biggest = max(biggest, abs(delta))
        if biggest < tol:
            return it + 1
    return passes


@dataclass
class Island:
    """An island's rows in the compiled kernels' sides form (body, J's and W J^T's part on
    each side) and their K = J W J^T: m contacts' and limits' triples, then the joints'
    rows, over `bodies` bodies (the world padded last)."""

    body: object   # (R, 2) numpy arrays, as the kernels take them
    jac: object    # (R, 2, 6)
    wjt: object    # (R, 2, 6)
    k: object      # (R, R)
    m: int
    bodies: int


def island_rows(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m, inv_i, n_b: int, joint_rows=None) -> Island:
    """The contacts' rows (as engine.physics.pgs.prepare gives them) with the joints'
    (`joint_rows`: blocks (R, 2, 6) and bodies (R, 2), -1 the world; None: none) after
    them, over n_b bodies and the world padded as body n_b."""
    import numpy as np

    from engine.physics import island_kernel as ik

    jb, body = joint_rows if joint_rows is not None else (np.zeros((0, 2, 6)), np.zeros((0, 2), dtype=np.int64))
    side = np.where(body < 0, n_b, body).astype(np.int64)
    rows = ik.sides(ia.astype(np.int64), ib.astype(np.int64), lin, ang_a, ang_b, resp_a, resp_b, inv_m,
                    np.ascontiguousarray(jb), side, np.ascontiguousarray(inv_i))
    return Island(*rows, ik.delassus(*rows), len(ia), n_b + 1)


def spy(monkeypatch, owner, name: str, keep=lambda out: out) -> list:
    """owner.name replaced (through `monkeypatch`) by a wrapper that calls the real one and
    appends keep(its result) to the list returned: what a stage was asked or answered."""
    real = getattr(owner, name)
    seen: list = []

    def wrapped(*args, **kwargs):
        out = real(*args, **kwargs)
        seen.append(keep(out))
        return out

    monkeypatch.setattr(owner, name, wrapped)
    return seen


def a_call_a_sub_step(monkeypatch) -> None:
    """engine.physics.step's ragdoll call (step._many_calls) made a sub-step at a time, as
    where a force comes between sub-steps, through `monkeypatch`."""
    from engine.physics import step

    real = step._many_calls
    monkeypatch.setattr(step, "_many_calls", lambda w, h, live, frame, count: real(w, h, live, frame, 1))


def no_sub_step_calls(monkeypatch) -> None:
    """engine.physics.step with neither compiled sub-step call (step._many_calls, _one_call),
    through `monkeypatch`: every sub-step runs the stages."""
    from engine.physics import step

    monkeypatch.setattr(step, "_many_calls", lambda *a: None)
    monkeypatch.setattr(step, "_one_call", lambda *a: False)


def the_stages_apart(monkeypatch) -> None:
    """engine.physics.step with every stage on its own (`no_sub_step_calls`) and the
    contacts' compiled front off too (contacts._front), through `monkeypatch`."""
    from engine.physics import contacts

    no_sub_step_calls(monkeypatch)
    monkeypatch.setattr(contacts, "_front", lambda *a: None)


def world_state(w):
    """A World's state as one vector: the bodies' x, q, v, w and the motors' last torques
    (for bit-for-bit comparisons of two runs)."""
    import numpy as np

    b = w.bodies
    return np.concatenate([b.x.ravel(), b.q.ravel(), b.v.ravel(), b.w.ravel(), w.motors.torque.ravel()])
