"""engine.physics.ragdoll_kernels.unit_quats (a ragdoll's matrices to quaternions,
compiled) against quat.normalize(quat.from_matrix(...)), the numpy form it stands in for:
bit for bit on random rotations, on ones near each of Shepperd's four cases' ties, and on
slightly non-orthogonal ones."""

from __future__ import annotations

import numpy as np

from engine.math import quat
from engine.physics.ragdoll_kernels import unit_quats


def test_unit_quats_are_numpys_bit_for_bit():
    rng = np.random.default_rng(3)
    q = rng.normal(size=(4000, 4))
    q[:1000, rng.integers(4)] *= 1e-4                      # one component near 0
    q[1000:1500, :2] = q[1000:1500, 2:]                    # two components tied
    q[1500:1600] = [[0, 0, 0, 1], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]] * 25   # exact ties
    m = quat.to_matrix(quat.normalize(q))
    m[2000:] += rng.normal(scale=1e-8, size=m[2000:].shape)
    got = np.empty((len(m), 4))
    unit_quats(np.ascontiguousarray(m), got)
    want = quat.normalize(quat.from_matrix(m))
    assert np.array_equal(got, want)
    assert np.allclose(np.abs(np.sum(got[:2000] * quat.normalize(q[:2000]), axis=1)), 1.0, atol=1e-9)
