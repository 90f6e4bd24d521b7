"""Torque-free rotation in the RATTLE step (issue 19), games/tumble.yaml: the 0.1 x 0.2 x
0.4 m box of 2 kg spun at (0.01, 6, 0.01) rad/s about its intermediate axis keeps |L| to
round-off and its energy to O(h^2) over 20 s, flips when Euler's equations say it does
(Jacobi elliptic functions), and the symmetric top precesses at |L| / I_transverse."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import engine
from scipy.special import ellipk

from engine.math import quat
from engine.physics.bodies import shape_inertia

BOX = shape_inertia("box", 2.0, (0.1, 0.2, 0.4))   # (1/30, 0.17/6, 0.05/6): y is the middle axis
TOP = shape_inertia("box", 1.0, (0.2, 0.4, 0.2))   # symmetric about y
ISSUE_W = (0.01, 6.0, 0.01)


def run(tmp_path, dt: float, box_w=ISSUE_W, seconds: float = 20.0) -> dict[str, dict[str, np.ndarray]]:
    """games/tumble.yaml at step dt: per body, t, q, world w, body-frame w, world L, energy."""
    out = tmp_path / f"d{dt:.6f}_{box_w[0]}_{box_w[2]}.jsonl"
    proc = engine("run", "games/tumble.yaml", "--no-render", "--seconds", str(seconds), "--dt", repr(dt),
                  "--dump-state", str(out), "--set", f"entities.1.rigid_body.angular_velocity={list(box_w)}",
                  timeout=600)
    assert proc.returncode == 0, proc.stderr
    states = [json.loads(line) for line in out.read_text().splitlines()]
    res = {}
    for name, inertia in (("box", BOX), ("top", TOP)):
        q = np.array([s["entities"][name]["rotation"] for s in states])
        w = np.array([s["entities"][name]["angular_velocity"] for s in states])
        r = quat.to_matrix(q)
        wb = np.einsum("nji,nj->ni", r, w)
        res[name] = {"t": np.array([s["t"] for s in states]), "q": q, "w": w, "wb": wb,
                     "L": np.einsum("nij,nj->ni", r, inertia * wb), "E": 0.5 * np.sum(inertia * wb * wb, axis=1)}
    return res


@pytest.fixture(scope="module")
def issue_box(tmp_path_factory):
    d = tmp_path_factory.mktemp("tumble")
    return {dt: run(d, dt) for dt in (1 / 60, 1 / 240)}


def invariants(inertia: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    """2E and |L|^2 of body-frame angular velocity w."""
    return float(np.sum(inertia * w * w)), float(np.sum((inertia * w) ** 2))


def elliptic(inertia: np.ndarray, w) -> tuple[float, float, float]:
    """Landau & Lifshitz section 37, moments I1 < I2 < I3: the rate lambda with tau =
    lambda t, the modulus k^2, and the amplitude of the middle axis' component (sn tau)."""
    i1, i2, i3 = np.sort(inertia)
    e2, m2 = invariants(inertia, np.asarray(w, dtype=float))
    if m2 < e2 * i2:   # about the smallest axis: the formulas with 1 and 3 exchanged
        i1, i3 = i3, i1
    lam = np.sqrt((i3 - i2) * (m2 - e2 * i1) / (i1 * i2 * i3))
    k2 = (i2 - i1) * (e2 * i3 - m2) / ((i3 - i2) * (m2 - e2 * i1))
    return lam, k2, np.sqrt((e2 * i3 - m2) / (i2 * (i3 - i2)))


def sign_changes(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The times y passes through zero (linear between frames)."""
    i = np.flatnonzero(np.sign(y[:-1]) != np.sign(y[1:]))
    return t[i] + (t[i + 1] - t[i]) * y[i] / (y[i] - y[i + 1])


@pytest.mark.parametrize("dt", [1 / 60, 1 / 240])
def test_free_box_keeps_its_angular_momentum(issue_box, dt):
    box = issue_box[dt]["box"]
    l0 = np.linalg.norm(BOX * np.array(ISSUE_W))
    size = np.linalg.norm(box["L"], axis=1)
    assert np.abs(size - l0).max() / l0 < 1e-9
    assert np.abs(box["L"] - box["L"][0]).max() / l0 < 1e-9   # the vector too, not only its length


def test_free_box_energy_is_second_order(issue_box):
    e0 = 0.5 * invariants(BOX, np.array(ISSUE_W))[0]
    err = {dt: np.abs(r["box"]["E"] - e0).max() / e0 for dt, r in issue_box.items()}
    assert err[1 / 60] < 1e-3 and err[1 / 240] < 1e-4, err
    order = np.log(err[1 / 60] / err[1 / 240]) / np.log(4.0)
    assert abs(order - 2.0) < 0.2, (order, err)


def test_issue_box_flips_when_the_separatrix_says(issue_box):
    """(0.01, 6, 0.01) lies on the separatrix (|L|^2 = 2 E I_mid to round-off): the exact
    motion leaves the middle axis once, w_y = A tanh(lambda (t* - t)), with k = 1."""
    e2, m2 = invariants(BOX, np.array(ISSUE_W))
    assert abs(m2 - e2 * BOX[1]) < 1e-12 * m2
    lam, _, amp = elliptic(BOX, ISSUE_W)
    # Euler: I_y dw_y/dt = (I_z - I_x) w_z w_x < 0 here, so w_y falls from 6 towards -amp
    exact = np.arctanh(ISSUE_W[1] / amp) / lam
    for dt, r in issue_box.items():
        first = sign_changes(r["box"]["t"], r["box"]["wb"][:, 1])[0]
        assert abs(first - exact) / exact < 1e-3, (dt, first, exact)


@pytest.mark.parametrize("box_w", [(0.5, 6.0, 0.0), (0.0, 6.0, 0.5)])
def test_box_flips_at_the_elliptic_period(tmp_path, box_w):
    """Off the separatrix (turning about the largest axis, then the smallest) w_y is
    A sn(lambda t + c, k): it passes through 0 every 2 K(k) / lambda."""
    r = run(tmp_path, 1 / 60, box_w)["box"]
    lam, k2, _ = elliptic(BOX, box_w)
    exact = 2.0 * ellipk(k2) / lam
    flips = sign_changes(r["t"], r["wb"][:, 1])
    assert len(flips) >= 8
    assert np.abs(np.diff(flips) - exact).max() / exact < 1e-3, (np.diff(flips), exact)


@pytest.mark.parametrize("dt", [1 / 60, 1 / 240])
def test_symmetric_top_precesses_at_the_analytic_rate(issue_box, dt):
    """A body with I_x = I_z: its axis y turns about L at |L| / I_x."""
    top = issue_box[dt]["top"]
    lm = top["L"][0]
    lhat = lm / np.linalg.norm(lm)
    u = np.cross(lhat, [0.0, 0.0, 1.0])
    u /= np.linalg.norm(u)
    v = np.cross(lhat, u)
    axis = quat.rotate(top["q"], np.array([0.0, 1.0, 0.0]))
    angle = np.unwrap(np.arctan2(axis @ v, axis @ u))
    rate = np.polyfit(top["t"], angle, 1)[0]
    exact = np.linalg.norm(lm) / TOP[0]
    assert abs(rate - exact) / exact < 1e-4, (rate, exact)
    assert np.ptp(axis @ lhat) < 1e-9   # at a fixed angle to L (the nutation cone)


def test_one_step_has_third_order_local_error_for_every_axis_order():
    """free_rotation.turn against a tight ODE solution of q' = (w q) / 2, w = R I^-1 R^T L:
    the one-step error falls as h^3 whichever body axes hold the lowest and highest
    moment (all six orders, so both handednesses of the split frame)."""
    from itertools import permutations

    from scipy.integrate import solve_ivp

    from engine.physics import free_rotation as fr

    moments = [np.array(p) for p in permutations((0.01, 0.025, 0.04))]
    n = len(moments)
    inertia = np.array(moments)
    rng = np.random.default_rng(3)
    q0 = rng.normal(size=(n, 4))
    q0 /= np.linalg.norm(q0, axis=1, keepdims=True)
    lm = rng.normal(size=(n, 3)) * 0.1
    split = fr.Split(inertia)

    def exact(k: int, h: float) -> np.ndarray:
        def rhs(_t, y):
            q = y / np.linalg.norm(y)
            w = fr.velocity(quat.to_matrix(q[None]), lm[k][None], 1.0 / inertia[k][None])[0]
            return 0.5 * quat.mul(np.append(w, 0.0), q)
        y = solve_ivp(rhs, (0, h), q0[k], rtol=1e-13, atol=1e-14, method="DOP853").y[:, -1]
        return y / np.linalg.norm(y)

    errors = []
    for h in (0.02, 0.01):
        got = fr.turn(q0, np.einsum("nji,nj->ni", quat.to_matrix(q0), lm), lm, split, h)
        ref = np.array([exact(k, h) for k in range(n)])
        errors.append(2 * np.arccos(np.clip(np.abs(np.sum(got * ref, axis=1)), 0, 1)))
    assert np.all(errors[1] > 1e-9), errors   # the splitting is not exact for these bodies...
    order = np.log2(errors[0] / errors[1])
    assert np.all(np.abs(order - 3.0) < 0.3), order   # ...but its error is third order per step


PIVOT, ARM, TOP_MASS, G = np.array([0.0, 1.0, 0.0]), 0.1, 1.0, 9.81
HEAVY = shape_inertia("box", TOP_MASS, (0.3, 2 * ARM, 0.3))


def run_top(tmp_path, dt: float, seconds: float) -> dict[str, np.ndarray]:
    """games/top.yaml at step dt: t, q, w, v, position, total energy, largest joint gap."""
    out = tmp_path / f"top{round(1 / dt)}_{seconds}.jsonl"
    proc = engine("run", "games/top.yaml", "--no-render", "--seconds", str(seconds), "--dt", repr(dt),
                  "--dump-state", str(out), timeout=600)
    assert proc.returncode == 0, proc.stderr
    states = [json.loads(line) for line in out.read_text().splitlines()]
    top = [s["entities"]["top"] for s in states]
    return {"t": np.array([s["t"] for s in states]),
            **{k: np.array([e[name] for e in top]) for k, name in
               (("q", "rotation"), ("w", "angular_velocity"), ("v", "linear_velocity"), ("x", "position"))},
            "E": np.array([s["metrics"]["kinetic_energy"] + s["metrics"]["potential_energy"] for s in states]),
            "gap": max(s["metrics"]["constraint_error"] for s in states)}


@pytest.fixture(scope="module")
def heavy_top(tmp_path_factory):
    """games/top.yaml for 10 s at 1/60 and 1/240 s."""
    d = tmp_path_factory.mktemp("top")
    return {dt: run_top(d, dt, 10.0) for dt in (1 / 60, 1 / 240)}


def test_heavy_top_tracks_the_ode(heavy_top, tmp_path):
    """The top on its ball joint against a tight solution of L' = r x m g, q' = (w q) / 2
    about the pivot (the joint's impulses go into L as torques): its top face's centre
    within 1 cm at 1/60 s (0.83 rad of spin per step) and 1 mm at 1/240 s over 2 s, the
    error falling at second order from 1/240 to 1/480 s."""
    from scipy.integrate import solve_ivp

    from engine.run.app import App

    moments = HEAVY + TOP_MASS * ARM ** 2 * np.array([1.0, 0.0, 1.0])   # about the pivot

    def rhs(_t, y):
        q = y[:4] / np.linalg.norm(y[:4])
        r = quat.to_matrix(q)
        w = r @ ((r.T @ y[4:]) / moments)
        return np.concatenate([0.5 * quat.mul(np.append(w, 0.0), q), np.cross(ARM * r[:, 1], [0, -TOP_MASS * G, 0])])

    b = App.load("games/top.yaml").resources.physics.bodies
    r0 = quat.to_matrix(b.q[0])
    y0 = np.concatenate([b.q[0], r0 @ (moments * (r0.T @ b.w[0]))])
    sol = solve_ivp(rhs, (0, 2.0), y0, dense_output=True, rtol=1e-12, atol=1e-12, method="DOP853")
    face = np.array([0.0, 2 * ARM, 0.0])
    err = {}
    for dt, r in {**heavy_top, 1 / 480: run_top(tmp_path, 1 / 480, 2.0)}.items():
        k = r["t"] <= 2.0 + 1e-9
        y = sol.sol(r["t"][k])
        exact = quat.rotate((y[:4] / np.linalg.norm(y[:4], axis=0)).T, face)
        err[dt] = np.linalg.norm(quat.rotate(r["q"][k], face) - exact, axis=1).max()
        assert r["gap"] < 1e-9
    assert err[1 / 60] < 1e-2 and err[1 / 240] < 1e-3, err
    assert abs(np.log2(err[1 / 240] / err[1 / 480]) - 2.0) < 0.3, err
    print(f"\n  heavy top: within {1e3 * err[1 / 60]:.2f} / {1e3 * err[1 / 240]:.3f} / {1e3 * err[1 / 480]:.4f} mm")


def test_heavy_top_keeps_its_invariants(heavy_top):
    """Over 10 s: the angular momentum about the pivot's vertical to 1e-9 (gravity's torque
    about the pivot is horizontal); the energy (against the spin's kinetic energy) and the
    spin about its axis, a Lagrange top's constants, within 1e-3 at 1/60 s and 5e-5 at
    1/240 s, the energy error falling at second order or faster; it nods between 20 and
    about 21.7 degrees and does not fall."""
    err = {}
    for dt, r in heavy_top.items():
        rot = quat.to_matrix(r["q"])
        wb = np.einsum("nji,nj->ni", rot, r["w"])
        lw = np.einsum("nij,nj->ni", rot, HEAVY * wb) + TOP_MASS * np.cross(r["x"] - PIVOT, r["v"])
        spin = wb[:, 1]
        err[dt] = (np.ptp(r["E"]) / (0.5 * HEAVY[1] * spin[0] ** 2), np.ptp(spin) / abs(spin[0]))
        assert np.ptp(lw[:, 1]) / abs(lw[0, 1]) < 1e-9
        tilt = np.degrees(np.arccos((r["x"][:, 1] - PIVOT[1]) / ARM))
        assert tilt.min() > 19.9 and tilt.max() < 23.0, (tilt.min(), tilt.max())
    assert err[1 / 60][0] < 1e-3 and err[1 / 60][1] < 1e-3, err
    assert err[1 / 240][0] < 5e-5 and err[1 / 240][1] < 5e-5, err
    assert err[1 / 60][0] / err[1 / 240][0] > 12, err
