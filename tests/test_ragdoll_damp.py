"""A limp ragdoll's joint damping (engine.physics.ragdoll_join.damp, compiled): each
joint's relative spin loses exactly its share, by equal and opposite angular impulses,
so the bodies' total angular momentum about their centres is kept and the rotational
energy only falls."""

from __future__ import annotations

import numpy as np

from engine.math import quat
from engine.physics.bodies import Bodies
from engine.physics.ragdoll_join import damp


def _bodies(n: int, seed: int) -> Bodies:
    rng = np.random.default_rng(seed)
    return Bodies([f"b{k}" for k in range(n)], rng.normal(size=(n, 3)), quat.normalize(rng.normal(size=(n, 4))),
                  np.zeros((n, 3)), rng.normal(scale=3.0, size=(n, 3)), rng.uniform(0.5, 2.0, n),
                  rng.uniform(0.02, 0.4, (n, 3)))


def _momentum(b: Bodies) -> np.ndarray:
    return np.einsum("kij,kj->i", b.inertia_world(), b.w)


def test_one_joint_loses_its_share_of_relative_spin_and_keeps_momentum():
    b = _bodies(2, 3)
    rel, momentum = b.w[0] - b.w[1], _momentum(b)
    damp(b, np.array([0]), np.array([1]), 0.3)
    np.testing.assert_allclose(b.w[0] - b.w[1], 0.7 * rel, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(_momentum(b), momentum, rtol=1e-12, atol=1e-12)


def test_a_tree_of_joints_damps_in_turn_and_only_takes_energy():
    """Joints one after the other (a child and its parent each): momentum kept to
    rounding, energy down; the last joint damped holds exactly its share of what it
    had just before its turn."""
    b = _bodies(6, 5)
    child, parent = np.array([1, 2, 3, 4, 5]), np.array([0, 0, 1, 2, 2])
    momentum = _momentum(b)
    energy = 0.5 * np.einsum("ki,kij,kj->", b.w, b.inertia_world(), b.w)
    ref = b.w.copy()
    inv = b.inv_inertia_world()
    for c, p in zip(child.tolist(), parent.tolist(), strict=True):   # the rule written out
        impulse = np.linalg.solve(inv[c] + inv[p], -0.5 * (ref[c] - ref[p]))
        ref[c] += inv[c] @ impulse
        ref[p] -= inv[p] @ impulse
    damp(b, child, parent, 0.5)
    np.testing.assert_allclose(b.w, ref, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(_momentum(b), momentum, rtol=1e-12, atol=1e-12)
    assert 0.5 * np.einsum("ki,kij,kj->", b.w, b.inertia_world(), b.w) < energy
