"""The motors' compiled stage (engine.physics.motor_kernel) against the numpy forms it
replaced, kept here as the oracle: on a random world of hinge and ball motors (position
and velocity, rigid and soft, on the world and between bodies, turned at random) the
same rows in the same order (owners equal; axes, targets, compliances and bounds to
1e-12), the same responses W J^T, the same Delassus matrix (and any block of it), the targets less
the loads' half kick over the drift, and the motors' torques bit for bit."""

from __future__ import annotations

import numpy as np

from engine.math import quat
from engine.physics import World
from engine.physics import rows as rw
from engine.physics.bodies import pad_q
from engine.physics.motor_step import rows_of, table
from engine.physics.motors import hinge_angle


def _log(q):
    q = np.where(q[:, 3:] < 0.0, -q, q)
    s = np.linalg.norm(q[:, :3], axis=1)
    angle = 2.0 * np.arctan2(s, q[:, 3])
    return q[:, :3] * np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 2.0)[:, None]


def numpy_rows(m, q, h):
    """The motors' rows as numpy built them: owner, axes, target, soft, hi."""
    t = table(m)
    qp = pad_q(q)
    qa, qb = qp[m.a], qp[m.b]
    rel = quat.mul(quat.conj(qb), qa)
    hinge, ball = np.flatnonzero(m.hinge), np.flatnonzero(~m.hinge)
    owner = np.concatenate([hinge, np.repeat(ball, 3)])
    axes = np.concatenate([quat.rotate(qb[hinge], m.axis_b[hinge]), np.tile(np.eye(3), (len(ball), 1))])
    err = np.concatenate([
        np.angle(np.exp(1j * (hinge_angle(m.axis_b[hinge], m.rest[hinge], rel[hinge]) - t.angle[hinge]))),
        quat.rotate(qb[ball], _log(quat.mul(rel[ball], quat.conj(t.goal_q[ball])))).reshape(-1)])
    spin_w = quat.rotate(qb, t.spin)
    spin = np.concatenate([np.einsum("ik,ik->i", spin_w[hinge], axes[:len(hinge)]), spin_w[ball].reshape(-1)])
    k, c, pos = t.k[owner], t.c[owner], t.pos[owner]
    rigid = np.isnan(c)
    denom = np.where(pos, h * k + c, 1.0)
    target = np.where(pos, -err * k / denom, spin)
    soft = np.where(pos, 1.0 / (h * denom), np.where(rigid, 0.0, 1.0 / (h * np.where(rigid, 1.0, c))))
    return owner, axes, target, soft, t.limit[owner] * h


def numpy_responses(r, inv_mass, inv_inertia):
    """W J^T per body (N + 1, 6, R) from the rows' sides by numpy."""
    out = np.zeros((len(inv_mass) + 1, 6, len(r)))
    col = np.arange(len(r))
    for s in range(2):
        body = r.body[:, s]
        on = body >= 0
        k, c = body[on], col[on]
        out[k, :3, c] += inv_mass[k, None] * r.jac[on, s, :3]
        out[k, 3:, c] += np.einsum("rij,rj->ri", inv_inertia[k], r.jac[on, s, 3:])
    return out


def motor_world(seed: int):
    rng = np.random.default_rng(seed)
    w = World(substeps=1, floor=False, sleep=False)
    bodies = []
    for _ in range(6):
        q = rng.normal(size=4)
        bodies.append(w.add_body("box", size=rng.uniform(0.1, 0.5, size=3), position=rng.normal(size=3),
                                 rotation=q / np.linalg.norm(q), angular_velocity=rng.normal(size=3)))
    specs = [("hinge", {"angle": 0.7, "stiffness": 30.0, "damping": 2.0, "max_torque": 5.0}),
             ("ball", {"target": list(quat.from_axis_angle(np.array([0.6, 0.0, 0.8]), 2.5)), "stiffness": 8.0,
                       "damping": 0.5}),
             ("hinge", {"velocity": -3.0, "max_torque": 1.0}),
             ("ball", {"velocity": [1.0, -2.0, 0.5], "damping": 0.3, "max_torque": 2.0}),
             ("ball", {"velocity": [0.0, 0.4, 0.0]}),
             ("hinge", {"angle": -2.9, "stiffness": 1e5, "damping": 1e3})]
    for k, (kind, motor) in enumerate(specs):
        other = None if k % 3 == 0 else bodies[k - 1]
        axis = {"axis_b": list(rng.normal(size=3))} if kind == "hinge" else {}
        w.add_motor(bodies[k], other, **axis, **motor)
    for k in range(6):   # turned away from the poses the motors were made in
        w.bodies.q[k] = quat.normalize(quat.mul(quat.from_axis_angle(np.array([0.0, 1.0, 0.0]), 0.9 * k),
                                                w.bodies.q[k][None])[0])
    return w


def test_compiled_motor_stage_matches_the_numpy_form():
    from engine.physics.motor_kernel import delassus, fold, responses, torques

    h = 1 / 240
    for seed in range(4):
        w = motor_world(seed)
        b, m = w.bodies, w.motors
        r, owner = rows_of(m, b.q, h)
        want = numpy_rows(m, b.q, h)
        assert np.array_equal(owner, want[0]) and len(owner) == 3 + 3 * 3
        a, o, ang_a, ang_b = r.body[:, 0], r.body[:, 1], r.jac[:, 0, 3:], r.jac[:, 1, 3:]
        assert np.abs(ang_a - want[1]).max() < 1e-12 and np.array_equal(ang_b, -ang_a)
        assert not r.jac[:, :, :3].any()   # angular rows only
        for got, exp in ((r.target, want[2]), (r.soft, want[3]), (r.hi, want[4]), (-r.lo, want[4])):
            assert np.allclose(got, exp, rtol=1e-12, atol=1e-12)
        assert np.array_equal(a, m.a[owner]) and np.array_equal(o, m.b[owner]) and (r.kind == rw.MOTOR).all()
        cols = responses(r.body, r.jac, r.wjt, b.q, b.inertia, b.inv_mass)
        assert np.abs(cols - numpy_responses(r, b.inv_mass, b.inv_inertia_world())).max() < 1e-12
        for s in range(2):   # the rows' own W J^T sides, filled on the way
            on = r.body[:, s] >= 0
            np.testing.assert_array_equal(r.wjt[on, s], cols[r.body[on, s], :, np.flatnonzero(on)])
            assert not r.wjt[~on, s].any()
        force = np.random.default_rng(seed).normal(size=(len(b) + 1, 6))
        force[-1] = 0.0
        matrix = delassus(r.body, r.jac, cols, np.arange(len(owner)))
        ga, gb = cols[a], cols[o]
        exact = np.einsum("rk,rkc->rc", ang_a, ga[:, 3:]) + np.einsum("rk,rkc->rc", ang_b, gb[:, 3:])
        assert np.abs(matrix - exact).max() < 1e-12 * np.abs(exact).max()
        some = np.array([len(owner) - 1, 0, 2])   # a few rows, in any order: their block of the same matrix
        np.testing.assert_array_equal(delassus(r.body, r.jac, cols, some), matrix[np.ix_(some, some)])
        folded = fold(r.target, cols, force, h)   # the target less the loads' half kick over the drift
        assert np.abs(folded - (r.target - 0.5 * h * np.einsum("nkr,nk->r", cols, force))).max() < 1e-12
        lam = np.random.default_rng(seed + 1).normal(size=len(owner))
        torque = np.zeros((len(m), 3))
        np.add.at(torque, owner, lam[:, None] * ang_a / h)
        assert np.array_equal(torques(owner, lam, r.jac, h, len(m)), torque)
