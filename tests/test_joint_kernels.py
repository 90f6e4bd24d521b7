"""The joints' compiled kernels against independent answers: each joint kind's Jacobian
blocks against central differences of its violation (a ball, a distance rod and a hinge,
on bodies and on the world), the sparse Cholesky (no fill on a tree, linear work) and
LU solves against numpy's dense solve of the same J W J^T, and RATTLE's compiled
sub-step bit-identical run to run."""

from __future__ import annotations

import numpy as np
import pytest

from engine.physics import constraints as cons
from engine.physics.bodies import Bodies
from engine.physics.integrators import rotate_by


def scene(seed: int = 0):
    """Four bodies turned at random: a hinge to the world, a ball, a rod, a hinge."""
    rng = np.random.default_rng(seed)
    n = 4
    x = rng.normal(size=(n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    rows = cons.joint_rows("hinge", 0, -1, [0.1, 0.2, 0.0], [0.0, 1.0, 0.0], [0, 0, 1], [0, 1, 1])
    rows += cons.joint_rows("ball", 1, 0, [0.0, 0.1, 0.0], [0.3, 0.0, -0.1])
    rows += cons.joint_rows("distance", 2, 1, [0.05, 0.0, 0.0], [0.0, -0.2, 0.1])
    rows += cons.joint_rows("hinge", 3, 2, [0.0, 0.1, 0.1], [0.1, 0.0, 0.0], [1, 0, 0], [0, 1, 0])
    j = cons.from_rows(rows, x, q)
    inertia = rng.uniform(0.01, 0.1, size=(n, 3))
    b = Bodies([str(i) for i in range(n)], x, q, rng.normal(size=(n, 3)), rng.normal(size=(n, 3)),
               rng.uniform(0.5, 2.0, size=n), inertia)
    return b, j


def test_blocks_are_the_violation_derivative():
    """J u = dC/dt along every generalised velocity direction, by central differences."""
    b, j = scene()
    jb = cons.blocks(j, b.x, b.q)
    body = cons.row_bodies(j)
    assert set(j.kind.tolist()) == {cons.BALL, cons.DISTANCE, cons.ALIGN}
    eps = 1e-6
    for k in range(len(b)):
        for e in range(6):
            u = np.zeros((len(b), 6))
            u[k, e] = 1.0
            x1, x2 = b.x + eps * u[:, :3], b.x - eps * u[:, :3]
            q1, q2 = rotate_by(b.q, eps * u[:, 3:]), rotate_by(b.q, -eps * u[:, 3:])
            numeric = (cons.violation(j, x1, q1) - cons.violation(j, x2, q2)) / (2 * eps)
            padded = np.vstack([u, np.zeros((1, 6))])
            analytic = np.einsum("rsk,rsk->r", jb, padded[body])
            assert np.abs(numeric - analytic).max() < 1e-8, (k, e)


def dense_system(b, j):
    """J W J^T by dense matrices, from the blocks."""
    jb = cons.blocks(j, b.x, b.q)
    body = cons.row_bodies(j)
    n = len(b)
    jac = np.zeros((len(jb), 6 * n))
    for r in range(len(jb)):
        for s in (0, 1):
            if body[r, s] >= 0:
                jac[r, 6 * body[r, s]:6 * body[r, s] + 6] += jb[r, s]
    w = np.zeros((6 * n, 6 * n))
    iw = b.inv_inertia_world()
    for k in range(n):
        w[6 * k:6 * k + 3, 6 * k:6 * k + 3] = b.inv_mass[k] * np.eye(3)
        w[6 * k + 3:6 * k + 6, 6 * k + 3:6 * k + 6] = iw[k]
    return jac, w


def test_sparse_solves_match_a_dense_solve():
    """The kept Cholesky factor and Newton's LU on its entries (J at a moved pose against the kept
    W J^T) solve what numpy's dense solve does."""
    from engine.physics import joint_kernels as jk
    from engine.physics.joint_solver import JointSolver

    b, j = scene(1)
    s = JointSolver(j, len(b))
    jb, wjb, solve = s.system(b)
    jac, w = dense_system(b, j)
    rhs = np.random.default_rng(2).normal(size=len(jb))
    exact = np.linalg.solve(jac @ w @ jac.T, rhs)
    assert np.abs(solve(rhs) - exact).max() < 1e-9 * np.abs(exact).max()
    moved = Bodies(b.names, b.x + 0.01, rotate_by(b.q, np.full((len(b), 3), 0.02)), b.v, b.w, b.inv_mass, b.inertia)
    jac2, _ = dense_system(moved, j)
    lu = np.empty(2 * s.pattern.factor.nnz)
    assert jk.lu_factor(s.pat, cons.blocks(j, moved.x, moved.q), wjb, lu)
    out = np.empty(len(jb))
    jk.lu_solve(s.pat, lu, rhs, out)
    exact = np.linalg.solve(jac2 @ w @ jac.T, rhs)
    assert np.abs(out - exact).max() < 1e-9 * np.abs(exact).max()


def _factor_matrix(s) -> np.ndarray:
    """The kept factor L as a dense matrix in factor order."""
    f = s.pattern.factor
    low = np.zeros((s.pattern.rows, s.pattern.rows))
    for col in range(s.pattern.rows):
        for p in range(f.colptr[col], f.colptr[col + 1]):
            low[f.rowidx[p], col] = s.kept[4][p]
    return low


def test_a_tree_factors_without_fill_as_a_dense_solve_does():
    """A tree of joints (three limbs of two links on a hinged trunk, a ragdoll's shape):
    its factor holds J W J^T's own nonzeros and no more (leaf first, nothing filled), L L^T
    is J W J^T, and the kept solve is numpy's dense one."""
    from engine.physics.joint_solver import JointSolver

    rng = np.random.default_rng(3)
    n = 7
    x, q = rng.normal(size=(n, 3)), rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    rows = cons.joint_rows("hinge", 0, -1, [0.1, 0.2, 0.0], [0.0, 1.0, 0.0], [0, 0, 1], [0, 1, 1])
    for child, parent in [(1, 0), (2, 0), (3, 0), (4, 1), (5, 2), (6, 3)]:
        rows += cons.joint_rows("ball", child, parent, rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.1)
    j = cons.from_rows(rows, x, q)
    b = Bodies([str(i) for i in range(n)], x, q, np.zeros((n, 3)), np.zeros((n, 3)), rng.uniform(0.5, 2.0, size=n),
               rng.uniform(0.01, 0.1, size=(n, 3)))
    s = JointSolver(j, n)
    jb, wjb, solve = s.system(b)
    jac, w = dense_system(b, j)
    order = np.argsort(s.pattern.factor.where)   # factor position -> row
    a = (jac @ w @ jac.T)[np.ix_(order, order)]
    low = _factor_matrix(s)
    assert s.pattern.factor.nnz == np.count_nonzero(np.tril(np.abs(a) > 0))
    assert np.abs(low @ low.T - a).max() < 1e-12 * np.abs(a).max()
    rhs = rng.normal(size=len(jb))
    exact = np.linalg.solve(jac @ w @ jac.T, rhs)
    assert np.abs(solve(rhs) - exact).max() < 1e-9 * np.abs(exact).max()


def _tree_rows(n: int, parent) -> np.ndarray:
    """Row bodies of ball joints (three rows each) from body k to parent(k), k = 1..n-1."""
    return np.array([(k, parent(k)) for k in range(1, n) for _ in range(3)])


def test_a_tree_of_joints_factors_in_linear_work():
    """Binary trees of 15 to 1023 bodies (where a band or envelope grows with the widest
    level): the factor fills nothing and its factorisation's multiply-adds per row stay
    the same as the tree grows (O(n), Baraff's linear-time multipliers); a loop of joints
    (a ring) fills, and its factor is still exact: L L^T = A for a random SPD matrix on
    that pattern."""
    from engine.physics import joint_pattern
    from engine.physics import sparse_factor as sc

    per_row = []
    for n in (15, 63, 255, 1023):
        body = _tree_rows(n, lambda k: (k - 1) // 2)
        p = joint_pattern.pattern(body, n)
        f = p.factor
        i, jj = f.where[p.pairs[0]], f.where[p.pairs[2]]
        assert f.nnz == len(set(zip(np.maximum(i, jj).tolist(), np.minimum(i, jj).tolist(), strict=True)))
        work = sum(int(f.colptr[k + 1] - pk) for k, pk in zip(f.rowcol, f.rowpos, strict=True))
        per_row.append(work / len(body))
    assert per_row[-1] < 1.05 * per_row[-2] and max(per_row) < 20.0, per_row   # 4x the bodies, the same per row
    ring = np.array([(k, (k + 1) % 12) for k in range(12) for _ in range(3)])
    p = joint_pattern.pattern(ring, 12)
    f = p.factor
    assert f.nnz > len(ring) * 3   # a loop must fill
    rng = np.random.default_rng(9)
    jb, wjb = rng.normal(size=(len(ring), 2, 6)), np.zeros((len(ring), 2, 6))
    wjb[:] = jb   # W = I: A = J J^T, positive definite on a ring of 12 bodies with 36 rows
    val = np.zeros(f.nnz)
    sc.assemble(*p.pairs, p.slot, f.where, jb, wjb, val, val, True)
    jac = np.zeros((len(ring), 6 * 12))
    for r in range(len(ring)):
        for side in (0, 1):
            jac[r, 6 * ring[r, side]:6 * ring[r, side] + 6] += jb[r, side]
    order = np.argsort(f.where)
    a = (jac @ jac.T)[np.ix_(order, order)]
    assert sc.factor(f.colptr, f.rowidx, f.rowptr, f.rowcol, f.rowpos, val, val, True)
    low = np.zeros_like(a)
    for col in range(len(ring)):
        for q in range(f.colptr[col], f.colptr[col + 1]):
            low[f.rowidx[q], col] = val[q]
    assert np.abs(low @ low.T - a).max() < 1e-12 * np.abs(a).max()


def test_projected_columns_match_the_dense_projection():
    """Impulse columns (N + 1, 6, C) projected onto the joints' tangent space (the motors'
    responses) are (I - W J^T (J W J^T)^-1 J) of them by dense matrices, the world's row
    untouched, the input left as it was; a projected column moves no joint (J u = 0)."""
    from engine.physics.joint_solver import JointSolver

    b, j = scene(4)
    n = len(b)
    cols = np.random.default_rng(5).normal(size=(n + 1, 6, 7))
    cols[n] = 0.0
    before = cols.copy()
    out = JointSolver(j, n).project_columns(b, cols)
    jac, w = dense_system(b, j)
    flat = cols[:n].reshape(6 * n, 7)
    exact = flat - w @ jac.T @ np.linalg.solve(jac @ w @ jac.T, jac @ flat)
    assert np.abs(out[:n].reshape(6 * n, 7) - exact).max() < 1e-10 * np.abs(exact).max()
    assert np.abs(jac @ out[:n].reshape(6 * n, 7)).max() < 1e-10 * np.abs(flat).max()
    assert np.array_equal(cols, before) and not out[n].any()


@pytest.mark.parametrize("rotation", ["splitting", "first_order"])
def test_compiled_step_holds_the_joints_and_repeats_bit_for_bit(rotation):
    """Projected onto the joints, 200 sub-steps keep every joint at round-off, and a
    second run gives the same bits."""
    from engine.physics.integrators import Params, project_positions, project_velocities, rattle

    def run():
        b, j = scene(3)
        p = Params(np.array([0.0, -9.81, 0.0]), rotation=rotation, max_iterations=100)
        project_positions(b, j, p)
        project_velocities(b, j)
        for _ in range(200):
            rattle(b, j, p, 1 / 240)
        return b, j

    b1, j1 = run()
    b2, _ = run()
    assert np.abs(cons.violation(j1, b1.x, b1.q)).max() < 1e-9
    for a, c in zip((b1.x, b1.q, b1.v, b1.w), (b2.x, b2.q, b2.v, b2.w), strict=True):
        assert np.array_equal(a, c)


def test_a_cold_cache_is_announced_before_the_long_compile(tmp_path):
    """With numba's cache empty (NUMBA_CACHE_DIR a fresh folder) the joint solver says, as
    it is built and before anything compiles, that its kernels are compiling, once a run
    however many sets of joints get a solver (a World's add_joint makes one for each);
    with the cache holding them (this run's, once a jointed step has run) it says nothing."""
    from helpers import python

    code = (f"import os, logging\nos.environ['NUMBA_CACHE_DIR'] = {str(tmp_path)!r}\n"
            "logging.basicConfig(level=logging.WARNING, format='%(message)s')\n"
            "import numpy as np\nfrom engine.physics import constraints as cons\n"
            "from engine.physics.joint_solver import JointSolver, kernels_cached\n"
            "x, q = np.array([[0.0, 1.0, 0.0]]), np.array([[0.0, 0.0, 0.0, 1.0]])\n"
            "j = cons.from_rows(cons.joint_rows('distance', 0, -1, (0, 0, 0), (0, 2, 0), (0, 0, 1), (0, 0, 1), 1.0),"
            " x, q)\nprint(kernels_cached())\nJointSolver(j, 1)\nJointSolver(cons.concat(j, j), 1)\n")
    out = python(code)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
    assert "compiling the joint solver's kernels" in out.stderr
    assert out.stderr.count("compiling the joint solver's kernels") == 1   # once a run, not once a set of joints
    from engine.physics import World
    from engine.physics.joint_solver import kernels_cached

    w = World(floor=False)
    a = w.add_body("sphere", radius=0.05, position=(0, 1, 0))
    w.add_joint("distance", a, None, anchor_b=(0, 2, 0))
    w.step(1 / 60)
    assert kernels_cached()


def test_kept_step_inputs_follow_every_change_of_loads_and_springs(monkeypatch):
    """The joint solver keeps the step's loads, springs and splitting in the kernels' form
    between calls; a world whose gravity is replaced and edited in place, whose damping
    changes, which gains a spring and loses it again and is pushed for a frame (the same
    force arrays every sub-step) ends bit for bit where the same world does with those
    inputs made afresh every sub-step; and with nothing changed the kept inputs are the
    very same objects."""
    from engine.physics import World
    from engine.physics.joint_solver import JointSolver

    def world():
        w = World(substeps=4, floor=False, sleep=False)
        prev = None
        for k in range(5):
            body = w.add_body("box", size=(0.05, 0.4, 0.05), position=(0.0, -0.2 - 0.4 * k, 0.0),
                              angular_velocity=(0.5, 0.2 * k, 0.0))
            w.add_joint("ball", body, prev, anchor_a=(0, 0.2, 0),
                        anchor_b=(0, -0.2, 0) if prev is not None else (0, 0, 0))
            prev = body
        return w, prev

    def run(fresh: bool):
        real = JointSolver.inputs
        if fresh:
            monkeypatch.setattr(JointSolver, "inputs", lambda s, p, split: (setattr(s, "_inputs", None),
                                                                              real(s, p, split))[1])
        w, tip = world()
        spring = None
        force, torque = np.zeros((len(w.bodies), 3)), np.zeros((len(w.bodies), 3))
        force[tip], torque[tip] = (0.0, 0.0, 5.0), (0.0, 0.3, 0.0)

        def push() -> None:
            w.params.extra_force, w.params.extra_torque = force, torque
        for frame in range(40):
            if frame == 5:
                w.params.gravity = np.array([1.0, -9.81, 0.0])
            elif frame == 10:
                w.params.gravity[2] = -3.0
            elif frame == 15:
                w.params.damping = 0.5
            elif frame == 20:
                spring = w.add_joint("spring", tip, None, anchor_b=(2.0, -1.0, 0.0), stiffness=40.0, damping=1.0)
            elif frame == 30:
                w.remove_joint(spring)
            w.step(1 / 60, push if frame == 25 else None)
        monkeypatch.setattr(JointSolver, "inputs", real)
        b = w.bodies
        return np.concatenate([b.x.ravel(), b.q.ravel(), b.v.ravel(), b.w.ravel()]), w

    kept, w = run(False)
    fresh, _ = run(True)
    assert np.array_equal(kept, fresh)
    s = JointSolver.of(w.joints, len(w.bodies))
    from engine.physics.integrators import split_of

    split = split_of(w.bodies, w.joints)
    first = s.inputs(w.params, split)
    assert all(a is b for a, b in zip(first, s.inputs(w.params, split), strict=True))


def test_a_swinging_tree_of_joints_holds_and_keeps_its_energy():
    """benchmarks/joint_tree.py's tree of 63 capsules on ball joints (no contacts, no
    damping), 1 s at 1/240 s: every joint holds to 1e-9 m and the energy, which RATTLE
    keeps, drifts under 1e-3 of its swing (kinetic at the end)."""
    import sys
    from pathlib import Path

    root = str(Path(__file__).resolve().parents[1])
    if root not in sys.path:   # benchmarks/ (the tree's layout) lives beside the package
        sys.path.insert(0, root)
    from benchmarks.joint_tree import LENGTH, layout, ours
    from engine.math.quat import rotate

    n = 63
    w = ours(n)
    parent = layout(n)[0]
    e0 = sum(w.energies())
    for _ in range(240):
        w.step(1 / 240)
    kinetic, potential = w.energies()
    x, q = np.array([w.position(k) for k in range(n)]), np.array([w.rotation(k) for k in range(n)])
    top = x + rotate(q, np.tile([0.0, LENGTH / 2, 0.0], (n, 1)))
    bottom = x + rotate(q, np.tile([0.0, -LENGTH / 2, 0.0], (n, 1)))
    gaps = np.linalg.norm(top[1:] - bottom[parent[1:]], axis=1)
    assert gaps.max() < 1e-9 and np.linalg.norm(top[0] - [0.0, 3.0, 0.0]) < 1e-9
    assert kinetic > 0.1 and abs(kinetic + potential - e0) < 1e-3 * kinetic


def _whip(redundant: bool):
    """Six capsules on ball joints from the world spun at 40 rad/s (a whip), 4 s of 1/60 s
    frames at one sub-step; `redundant`: a hinge laid over the fourth ball joint (its
    three ball rows twice, so J W J^T and Newton's matrix are singular)."""
    from engine.physics import World

    w = World(floor=False, sleep=False, substeps=1)
    ids = []
    for k in range(6):
        ids.append(w.add_body("capsule", radius=0.02, height=0.06, mass=0.1, position=(0.1 * k + 0.05, 2.0, 0.0),
                              rotation=(0.0, 0.0, -0.7071067811865476, 0.7071067811865476), group="whip",
                              angular_velocity=(0.0, 0.0, 40.0)))
    for k in range(6):
        b, anchor_b = (None, (0.0, 2.0, 0.0)) if k == 0 else (ids[k - 1], (0.0, -0.05, 0.0))
        w.add_joint("ball", ids[k], b, anchor_a=(0.0, 0.05, 0.0), anchor_b=anchor_b)
        if redundant and k == 3:
            w.add_joint("hinge", ids[k], b, anchor_a=(0.0, 0.05, 0.0), anchor_b=anchor_b, axis_a=(0, 0, 1),
                        axis_b=(0, 0, 1))
    w.step(1 / 60)
    e0 = sum(w.energies())
    for _ in range(239):
        w.step(1 / 60)
    return w, e0


def test_redundant_rows_do_not_split_the_step_deeper():
    """Where Newton's matrix cannot be factored (redundant rows), SHAKE goes on with the
    kept, regularised one instead of failing the sub-step: the redundant whip splits its
    step no deeper than the same whip without the hinge (it went four levels deeper when
    a singular factorisation failed SHAKE), holds its joints to 1e-9 m and keeps its
    energy within 2%."""
    from engine.physics import integrators

    plain, _ = _whip(False)
    w, e0 = _whip(True)
    assert integrators.split_level(w.joints) <= integrators.split_level(plain.joints)
    assert np.abs(cons.violation(w.joints, w.bodies.x, w.bodies.q)).max() < 1e-9
    assert abs(sum(w.energies()) - e0) < 0.02 * e0
