"""A tree of joints (a binary "chandelier" of capsules on ball joints, hung from the world)
at 15, 63 and 255 bodies: one World step of 1/240 s beside PyBullet's on the same tree
(maximal coordinates, a point-to-point constraint per joint), and the joints' Cholesky
factor's size and work per row, which stay flat as the tree grows (no fill: O(n))."""

from __future__ import annotations

import math

import numpy as np

from benchmarks.registry import bench
from benchmarks.timing import alternating, median_time

LENGTH, RADIUS, MASS = 0.1, 0.012, 0.1
ANCHOR = np.array([0.0, 3.0, 0.0])


def layout(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Body k's parent ((k - 1) // 2, -1 the world), its axis (unit, from its top end to its
    bottom) and its top end, for a binary tree of n capsules splaying out level by level."""
    parent = np.array([(k - 1) // 2 for k in range(n)])
    parent[0] = -1
    axis, top = np.zeros((n, 3)), np.zeros((n, 3))
    tilt = math.radians(30.0)
    axis[0] = (math.sin(tilt), -math.cos(tilt), 0.0)
    top[0] = ANCHOR
    for k in range(1, n):
        p = parent[k]
        level = int(math.log2(k + 1))
        side = np.array([1.0, 0.0, 0.0] if level % 2 else [0.0, 0.0, 1.0]) * (1.0 if k % 2 else -1.0)
        d = axis[p] + 0.4 * side
        axis[k] = d / np.linalg.norm(d)
        top[k] = top[p] + axis[p] * LENGTH
    return parent, axis, top


def turn(from_axis: np.ndarray, to_axis: np.ndarray) -> list[float]:
    """The shortest rotation (xyzw) taking from_axis onto to_axis."""
    c = np.cross(from_axis, to_axis)
    s, d = np.linalg.norm(c), float(np.dot(from_axis, to_axis))
    if s < 1e-12:
        return [0.0, 0.0, 0.0, 1.0] if d > 0 else [1.0, 0.0, 0.0, 0.0]
    half = math.atan2(s, d) / 2
    return [*(c / s * math.sin(half)), math.cos(half)]


def ours(n: int):
    """The tree in a World (no floor, no sleep, the capsules in one group: no contacts)."""
    from engine.physics import World

    w = World(substeps=1, floor=False, sleep=False)
    parent, axis, top = layout(n)
    ids, top_end, bottom_end = [], (0.0, LENGTH / 2, 0.0), (0.0, -LENGTH / 2, 0.0)
    for k in range(n):
        ids.append(w.add_body("capsule", radius=RADIUS, height=LENGTH - 2 * RADIUS, mass=MASS,
                              position=top[k] + axis[k] * LENGTH / 2,
                              rotation=turn(np.array([0.0, -1.0, 0.0]), axis[k]), group="tree"))
        if parent[k] < 0:
            w.add_joint("ball", ids[k], None, anchor_a=top_end, anchor_b=tuple(ANCHOR))
        else:
            w.add_joint("ball", ids[k], ids[parent[k]], anchor_a=top_end, anchor_b=bottom_end)
    return w


class PyBulletTree:
    """The same tree in PyBullet: capsules along their local z, no collisions or damping."""

    def __init__(self, n: int) -> None:
        import pybullet as pb

        self.pb, self.c = pb, pb.connect(pb.DIRECT)
        pb.setGravity(0, -9.81, 0, physicsClientId=self.c)
        pb.setTimeStep(1 / 240, physicsClientId=self.c)
        shape = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=RADIUS, height=LENGTH - 2 * RADIUS,
                                        physicsClientId=self.c)
        parent, axis, top = layout(n)
        bodies, half = [], LENGTH / 2
        for k in range(n):
            orn = turn(np.array([0.0, 0.0, 1.0]), -axis[k])   # local +z to the top end
            b = pb.createMultiBody(MASS, shape, -1, (top[k] + axis[k] * half).tolist(), orn, physicsClientId=self.c)
            pb.setCollisionFilterGroupMask(b, -1, 0, 0, physicsClientId=self.c)
            pb.changeDynamics(b, -1, linearDamping=0, angularDamping=0, physicsClientId=self.c)
            if parent[k] < 0:
                j = pb.createConstraint(b, -1, -1, -1, pb.JOINT_POINT2POINT, [0, 0, 0], [0, 0, half], ANCHOR.tolist(),
                                        physicsClientId=self.c)
            else:
                j = pb.createConstraint(bodies[parent[k]], -1, b, -1, pb.JOINT_POINT2POINT, [0, 0, 0], [0, 0, -half],
                                        [0, 0, half], physicsClientId=self.c)
            pb.changeConstraint(j, maxForce=1e9, physicsClientId=self.c)
            bodies.append(b)

    def step(self) -> None:
        self.pb.stepSimulation(physicsClientId=self.c)

    def close(self) -> None:
        self.pb.disconnect(physicsClientId=self.c)


def factor_work(w) -> tuple[int, float]:
    """The joints' factor's entries and its factorisation's multiply-adds per row."""
    from engine.physics.joint_solver import JointSolver

    f = JointSolver.of(w.joints, len(w.bodies)).pattern.factor
    work = sum(int(f.colptr[k + 1] - p) for k, p in zip(f.rowcol, f.rowpos, strict=True))
    return f.nnz, work / max(len(f.where), 1)


@bench
def joint_tree():
    """One step of binary trees of 15, 63 and 255 bodies, ours and PyBullet's taking turns
    (after 1 s of swinging), and the factor's work per row."""
    from benchmarks import pybullet_chain

    rows, t_ours = [], {}
    for n in (15, 63, 255):
        w = ours(n)
        for _ in range(240):
            w.step(1 / 240)
        fns = {"ours": lambda w=w: w.step(1 / 240)}
        pb = PyBulletTree(n) if pybullet_chain.available() else None
        if pb is not None:
            for _ in range(240):
                pb.step()
            fns["pybullet"] = pb.step
        t = {k: v * 1e3 for k, v in alternating(fns).items()}
        t_ours[n] = t["ours"]
        nnz, per_row = factor_work(w)
        rows.append((f"joint tree step, {n} bodies (dt 1/240 s)", t["ours"], "ms", "<= 2x PyBullet"))
        rows.append(("  its factor: entries / multiply-adds per row", per_row, "", f"{nnz} entries, no fill"))
        if pb is not None:
            pb.close()
            rows.append(("  PyBullet, same tree / ratio ours:theirs", t["pybullet"], "ms",
                         f"{t['ours'] / t['pybullet']:.1f}x"))
    if not pybullet_chain.available():
        rows.append(("  PyBullet: not installed (pip install pybullet)", float("nan"), "", ""))
    rows.append(("  tree cost 63 -> 255 bodies (4x)", t_ours[255] / t_ours[63], "x", "<= 4.5x (O(n))"))
    rows += set_up(255)
    return rows


def set_up(n: int) -> list[tuple]:
    """Building the n-body tree body by body and joint by joint, up to its first step
    (where the joints' one velocity projection runs), median of three, beside PyBullet's
    build of the same tree (its disconnect included)."""
    from benchmarks import pybullet_chain

    secs = median_time(lambda: ours(n).step(1 / 240), repeat=3)
    rows = [(f"joint tree set-up, {n} bodies added one by one, first step included", secs, "s",
             "(comparison; 2.5 s when each add_joint projected at once)")]
    if pybullet_chain.available():
        def theirs() -> None:
            pb = PyBulletTree(n)
            pb.step()
            pb.close()

        pb_secs = median_time(theirs, repeat=3)
        rows.append(("  PyBullet, same tree built and stepped once / ratio ours:theirs", pb_secs, "s",
                     f"{secs / pb_secs:.1f}x"))
    return rows
