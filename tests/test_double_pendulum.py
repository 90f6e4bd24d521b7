"""games/double_pendulum.yaml against its Lagrangian (issue 23, item 6): two rods on ball
joints, the first hung from a fixed pivot, released at rest, move in the vertical plane
they start in. With theta_i each rod's angle from straight down, c_i the distance from
its upper joint to its centre, L1 the distance between rod 1's joints, m_i the masses and
I_i the moments about the axis normal to the plane, the kinetic and potential energies are

    T = 1/2 (m1 c1^2 + I1 + m2 L1^2) w1^2 + 1/2 (m2 c2^2 + I2) w2^2 + m2 L1 c2 cos(t1 - t2) w1 w2
    V = -g ((m1 c1 + m2 L1) cos t1 + m2 c2 cos t2)

and Euler-Lagrange gives M(t) [a1, a2] = f(t, w) below. Every parameter is read from the
scene; scipy's solve_ivp (DOP853, rtol 1e-12) integrates it, and the joint between the
rods and the free tip must follow it to 1 mm over 3 s (the motion is chaotic: an error in
the step grows exponentially, so this checks the integrator and the joints together)."""

from __future__ import annotations

import json

import numpy as np
import yaml
from helpers import ROOT, engine
from scipy.integrate import solve_ivp

from engine.math.quat import rotate

SCENE = ROOT / "games/double_pendulum.yaml"
SECONDS = 3.0
DEFAULT_GRAVITY = 9.81   # the engine's default `physics.gravity` is (0, -9.81, 0)


def _parameters() -> dict:
    """Masses, moments, lengths, the pivot and the start angles as the scene gives them."""
    scene = yaml.safe_load(SCENE.read_text())
    ents = {e["name"]: e for e in scene["entities"]}
    j1, j2 = scene["joints"]
    assert (j1["a"], j1["b"], j2["a"], j2["b"]) == ("rod1", "world", "rod2", "rod1")
    assert j1["type"] == j2["type"] == "ball"
    gravity = np.asarray(scene.get("physics", {}).get("gravity", [0.0, -DEFAULT_GRAVITY, 0.0]), float)
    assert gravity[0] == gravity[2] == 0.0
    pivot = np.asarray(j1["anchor_b"], float)
    pose = {}
    for name in ("rod1", "rod2"):
        tr = ents[name]["transform"]
        pose[name] = np.asarray(tr["position"], float), np.asarray(tr["rotation"], float)
        body = ents[name]["rigid_body"]
        assert float(np.linalg.norm(np.asarray(body.get("linear_velocity", [0, 0, 0])))) == 0.0
    x1, q1 = pose["rod1"]
    x2, q2 = pose["rod2"]
    joint = x1 + rotate(q1, np.asarray(j2["anchor_b"], float))     # rod 1's lower joint, in the world
    assert np.allclose(joint, x2 + rotate(q2, np.asarray(j2["anchor_a"], float)), atol=1e-12)
    assert np.allclose(pivot, x1 + rotate(q1, np.asarray(j1["anchor_a"], float)), atol=1e-12)
    # the moment about world z (the plane's normal): each rod is turned about z only
    for q in (q1, q2):
        assert abs(q[0]) < 1e-12 and abs(q[1]) < 1e-12
    inertia = [float(ents[n]["rigid_body"]["inertia"][2]) for n in ("rod1", "rod2")]

    def angle(v: np.ndarray) -> float:   # from straight down (-Y), positive towards +X
        return float(np.arctan2(v[0], -v[1]))

    return {"g": -float(gravity[1]), "m1": float(ents["rod1"]["rigid_body"]["mass"]),
            "m2": float(ents["rod2"]["rigid_body"]["mass"]), "I1": inertia[0], "I2": inertia[1],
            "c1": float(np.linalg.norm(x1 - pivot)), "L1": float(np.linalg.norm(joint - pivot)),
            "c2": float(np.linalg.norm(x2 - joint)), "pivot": pivot,
            "t1": angle(joint - pivot), "t2": angle(x2 - joint)}


def _lagrangian_path(p: dict, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The joint's and the tip's (x, y) at times t, from the equations above."""
    a = p["m1"] * p["c1"] ** 2 + p["I1"] + p["m2"] * p["L1"] ** 2
    b = p["m2"] * p["L1"] * p["c2"]
    c = p["m2"] * p["c2"] ** 2 + p["I2"]
    k1, k2 = p["g"] * (p["m1"] * p["c1"] + p["m2"] * p["L1"]), p["g"] * p["m2"] * p["c2"]

    def rhs(_t, s):
        t1, t2, w1, w2 = s
        d = t1 - t2
        m = np.array([[a, b * np.cos(d)], [b * np.cos(d), c]])
        f = np.array([-b * np.sin(d) * w2 * w2 - k1 * np.sin(t1), b * np.sin(d) * w1 * w1 - k2 * np.sin(t2)])
        return [w1, w2, *np.linalg.solve(m, f)]

    sol = solve_ivp(rhs, (0.0, float(t[-1])), [p["t1"], p["t2"], 0.0, 0.0], method="DOP853", t_eval=t,
                    rtol=1e-12, atol=1e-12)
    assert sol.success
    t1, t2 = sol.y[0], sol.y[1]
    joint = p["pivot"][:2] + p["L1"] * np.stack([np.sin(t1), -np.cos(t1)], axis=1)
    tip = joint + 2 * p["c2"] * np.stack([np.sin(t2), -np.cos(t2)], axis=1)
    return joint, tip


def test_double_pendulum_follows_its_lagrangian(tmp_path):
    p = _parameters()
    assert np.isclose(p["t1"], np.pi / 2) and np.isclose(p["t2"], np.pi / 2)   # released horizontal
    out = tmp_path / "d.jsonl"
    proc = engine("run", str(SCENE), "--no-render", "--seconds", str(SECONDS), "--dump-state", str(out),
                  timeout=600)
    assert proc.returncode == 0, proc.stderr
    states = [json.loads(line) for line in out.read_text().splitlines()]
    t = np.array([s["t"] for s in states])
    assert t[-1] == SECONDS
    joint, tip = _lagrangian_path(p, t)
    ents = yaml.safe_load(SCENE.read_text())["joints"][1]
    below, top = np.asarray(ents["anchor_b"], float), np.asarray(ents["anchor_a"], float)
    got_joint, got_tip, depth = [], [], []
    for s in states:
        r1, r2 = s["entities"]["rod1"], s["entities"]["rod2"]
        x1, q1 = np.array(r1["position"]), np.array(r1["rotation"])
        x2, q2 = np.array(r2["position"]), np.array(r2["rotation"])
        got_joint.append((x1 + rotate(q1, below))[:2])
        end = x2 - rotate(q2, top)   # the free end: as far below the centre as the joint is above
        got_tip.append(end[:2])
        depth.append(max(abs(x1[2]), abs(x2[2]), abs(end[2])))
    err_joint = np.linalg.norm(np.array(got_joint) - joint, axis=1).max()
    err_tip = np.linalg.norm(np.array(got_tip) - tip, axis=1).max()
    travel = np.linalg.norm(np.diff(tip, axis=0), axis=1).sum()
    assert travel > 10.0   # the tip swings through metres: the comparison is not of a body at rest
    assert max(depth) < 1e-9   # it stays in its plane
    assert err_joint < 1e-3, err_joint
    assert err_tip < 1e-3, err_tip
    print(f"\n  double pendulum over {SECONDS:g} s: joint within {1e3 * err_joint:.3f} mm, "
          f"tip within {1e3 * err_tip:.3f} mm of the Lagrangian")
