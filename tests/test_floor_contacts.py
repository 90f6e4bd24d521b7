"""The floor's compiled contacts (engine.physics.floor_contacts, through collide.floor)
against the numpy form they replaced, kept here as the oracle: on random scenes of boxes,
spheres and capsules (some fixed, some shapeless, many touching or under the floor, some
just above it) the same contacts in the same order, indices and normals equal, points
and depths to 1e-12 m; and a box resting flat gives its four bottom corners at their
depth by hand."""

from __future__ import annotations

import numpy as np
import pytest

from engine.math import quat
from engine.physics.bodies import Bodies
from engine.physics.collide import Colliders, floor
from engine.physics.shapes import BOX, CAPSULE, MARGIN, SPHERE

CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


def numpy_floor(c: Colliders, b: Bodies, rot: np.ndarray):
    """The floor's contacts as numpy computed them: boxes' corners under MARGIN (box,
    then corner order), then round bodies' (end) sphere bottoms (body, then end order)."""
    up = np.array([0.0, 1.0, 0.0])
    moving = (c.kind >= 0) & (b.inv_mass > 0)
    out_a, out_p, out_d = [np.zeros(0, dtype=np.int64)], [np.zeros((0, 3))], [np.zeros(0)]
    boxes = np.flatnonzero(moving & (c.kind == BOX))
    low = b.x[boxes, 1] - np.einsum("kj,kj->k", np.abs(rot[boxes, 1, :]), c.half[boxes])
    boxes = boxes[low < MARGIN]
    pts = b.x[boxes, None, :] + np.einsum("kij,kcj->kci", rot[boxes], CORNERS[None] * c.half[boxes, None, :])
    k, corner = np.nonzero(pts[:, :, 1] < MARGIN)
    out_a.append(boxes[k])
    out_p.append(pts[k, corner])
    out_d.append(-pts[k, corner, 1])
    round_ = np.flatnonzero(moving & ((c.kind == SPHERE) | (c.kind == CAPSULE)))
    axis = rot[round_, :, 1] * (0.5 * np.where(c.kind[round_] == CAPSULE, c.height[round_], 0.0))[:, None]
    centers = np.stack([b.x[round_] - axis, b.x[round_] + axis], axis=1)
    depth = c.radius[round_, None] - centers[:, :, 1]
    k, end = np.nonzero((depth > -MARGIN) & ~((np.arange(2) == 1)[None, :] & (c.kind[round_] == SPHERE)[:, None]))
    out_a.append(round_[k])
    out_p.append(centers[k, end] - up * c.radius[round_[k], None])
    out_d.append(depth[k, end])
    a = np.concatenate(out_a).astype(np.int64)
    return a, np.full(len(a), -1), np.concatenate(out_p), np.tile(up, (len(a), 1)), np.concatenate(out_d)


def random_scene(seed: int, n: int = 200):
    rng = np.random.default_rng(seed)
    kind = rng.choice([-1, SPHERE, BOX, CAPSULE], size=n, p=[0.05, 0.25, 0.45, 0.25])
    half = rng.uniform(0.02, 0.4, size=(n, 3))
    radius = rng.uniform(0.01, 0.3, size=n)
    height = rng.uniform(0.0, 0.6, size=n)
    x = rng.uniform([-5, -0.3, -5], [5, 0.8, 5], size=(n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    q[: n // 10] = [0, 0, 0, 1]   # some flat, their corners exactly level
    inv_mass = np.where(rng.uniform(size=n) < 0.1, 0.0, rng.uniform(0.3, 2.0, size=n))   # a tenth fixed
    b = Bodies([str(i) for i in range(n)], x, q, np.zeros((n, 3)), np.zeros((n, 3)), inv_mass, np.ones((n, 3)))
    return Colliders(kind, half, radius, height), b


@pytest.mark.parametrize("seed", range(8))
def test_compiled_floor_contacts_match_the_numpy_form(seed):
    c, b = random_scene(seed)
    rot = quat.to_matrix(b.q)
    got, want = floor(c, b, rot), numpy_floor(c, b, rot)
    assert len(want[0]) > 50 and (b.inv_mass == 0).sum() > 5
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1]) and np.array_equal(got[3], want[3])
    assert np.abs(got[2] - want[2]).max() <= 1e-12 and np.abs(got[4] - want[4]).max() <= 1e-12
    assert got[0].dtype == np.int64 and got[2].shape == (len(got[0]), 3)


def test_a_flat_box_touches_at_its_four_bottom_corners():
    """A 0.4 x 0.2 x 0.6 box whose centre is 0.09 m up sinks 0.01 m: corners 0, 2, 4, 6
    (y sign -) in order, at (+-0.2, -0.01, +-0.3), depth 0.01; a sphere 0.5 m up gives none."""
    x = np.array([[1.0, 0.09, 2.0], [0.0, 0.5 + 0.1 + MARGIN, 0.0]])
    b = Bodies(["box", "ball"], x, np.array([[0, 0, 0, 1.0]] * 2), np.zeros((2, 3)), np.zeros((2, 3)),
               np.ones(2), np.ones((2, 3)))
    c = Colliders(np.array([BOX, SPHERE]), np.array([[0.2, 0.1, 0.3], [0, 0, 0]]), np.array([0.0, 0.1]),
                  np.zeros(2))
    a, other, point, normal, depth = floor(c, b, quat.to_matrix(b.q))
    assert a.tolist() == [0, 0, 0, 0] and other.tolist() == [-1] * 4
    assert point == pytest.approx(np.array([[0.8, -0.01, 1.7], [0.8, -0.01, 2.3], [1.2, -0.01, 1.7],
                                            [1.2, -0.01, 2.3]]), abs=1e-15)
    assert depth == pytest.approx([0.01] * 4, abs=1e-15) and normal.tolist() == [[0.0, 1.0, 0.0]] * 4


@pytest.mark.parametrize("seed", range(4))
def test_the_floor_and_round_pairs_in_one_call_are_the_two_calls(seed):
    """floor_contacts.with_round_pairs (a ragdoll's sub-step: the floor and the sphere and
    capsule pairs in one compiled call) gives exactly collide.floor's contacts followed by
    segments.round_pairs' in pair order; with a box in a pair, only the floor's, and says so."""
    from engine.physics.floor_contacts import with_round_pairs
    from engine.physics.segments import round_pairs

    c, b = random_scene(seed, 60)
    b.x[:, [0, 2]] *= 0.15   # crowded: many pairs touch
    rot = quat.to_matrix(b.q)
    kind = np.where(c.kind == BOX, SPHERE, c.kind)   # no boxes: every pair is round
    c = Colliders(kind, c.half, c.radius, c.height)
    pairs = c.candidates(b, rot, 0.3)
    assert len(pairs) > 20
    args = (kind.astype(np.int64), c.half, c.radius, c.height, b.inv_mass, b.x, rot, MARGIN)
    done, *got = with_round_pairs(True, pairs, *args)
    fl = floor(c, b, rot)
    r, p, n, d = round_pairs(pairs, kind, b.x, rot, c.radius, c.height, MARGIN, CAPSULE)
    want = (np.r_[fl[0], pairs[r, 0]], np.r_[fl[1], pairs[r, 1]], np.r_[fl[2], p], np.r_[fl[3], n], np.r_[fl[4], d])
    assert done and len(r) > 5 and len(fl[0]) > 5
    for g, w in zip(got, want, strict=True):
        assert np.array_equal(g, w)
    done, *got = with_round_pairs(False, pairs, *args)
    assert done and np.array_equal(got[0], pairs[r, 0]) and np.array_equal(got[4], d)
    kind[pairs[3, 0]] = BOX
    done, *got = with_round_pairs(True, pairs, *((kind.astype(np.int64),) + args[1:]))
    assert not done and len(got[0]) == len(floor(Colliders(kind, c.half, c.radius, c.height), b, rot)[0])
