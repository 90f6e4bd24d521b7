"""Islands kept from step to step (engine.physics.islands): two piles merge when they touch,
split when they part (the one at rest sleeps while the other still slides), a sleeping
island wakes whole when a ball hits one of its boxes, and the labels are the same run to run."""

from __future__ import annotations

import numpy as np

from engine.physics import World
from engine.physics.islands import components, link, make, split

DT = 1 / 60


def _stack(w: World, x: float, vx: float = 0.0) -> list[int]:
    """Two 0.2 m boxes, one on the other, at x on the floor."""
    return [w.add_body("box", size=(0.2, 0.2, 0.2), position=(x, 0.1 + 0.2 * k, 0.0), velocity=(vx, 0.0, 0.0))
            for k in range(2)]


def _labels(w: World, ids: list[int]) -> list[int]:
    return [int(w.colliders.islands.label[w.index(k)]) for k in ids]


def test_link_merges_at_once_and_splits_only_when_asked():
    """Four bodies: links 0-1 and 2-3 make islands {0, 1} and {2, 3}; a link 1-2 merges
    them into island 0; losing 1-2 only marks it, and the split gives {0, 1} and {2, 3} back.
    Links between held (sleeping) bodies stay though no contact names them."""
    isl = make(4)
    moving = np.ones(4, dtype=bool)
    assert link(isl, np.array([0, 2, 3]), np.array([1, 3, -1]), moving).tolist() == [0, 0, 2, 2]
    assert link(isl, np.array([0, 2, 1]), np.array([1, 3, 2]), moving).tolist() == [0, 0, 0, 0]
    assert link(isl, np.array([0, 2, 1]), np.array([1, 3, 2]), moving).tolist() == [0, 0, 0, 0]   # again: no change
    assert not isl.split.any()
    assert link(isl, np.array([0, 2]), np.array([1, 3]), moving).tolist() == [0, 0, 0, 0]
    assert isl.split.tolist() == [True, False, False, False]
    split(isl, np.array([0]))
    assert isl.label.tolist() == [0, 0, 2, 2] and not isl.split.any()
    moving[:2] = False   # 0 and 1 asleep (held fixed): their link stays with no contact
    link(isl, np.array([2]), np.array([3]), moving)
    assert isl.links.tolist() == [[0, 1], [2, 3]] and not isl.split.any()


def test_keep_renumbers_and_marks_the_island_that_lost_a_body():
    """Removing body 0 of the chain 0-1-2 (island 0) leaves island {1, 2} renamed 0 (its
    smallest body now) and marked for a split; body 3 alone is renamed 2."""
    isl = make(4)
    link(isl, np.array([0, 1]), np.array([1, 2]), np.ones(4, dtype=bool))
    isl.keep(np.array([False, True, True, True]))
    assert isl.label.tolist() == [0, 0, 2]
    assert isl.split.tolist() == [True, False, False]
    assert isl.links.tolist() == [[0, 1]]


def test_components_match_union_find_by_hand():
    """This step's islands: contacts with the world (-1) or a fixed body do not join."""
    moving = np.array([True, True, False, True, True])
    got = components(np.array([1, 0, 2, 4]), np.array([0, -1, 3, 3]), moving, 5)
    assert got.tolist() == [0, 0, 2, 3, 3]


def test_two_piles_merge_when_they_touch_and_sleep_whole():
    """Stack B slides into stack A: apart they are two islands, after the hit one (id the
    smallest body's), and at rest all four boxes fall asleep in the same frame, in one group."""
    w = World(substeps=4)
    a, b = _stack(w, 0.0), _stack(w, 0.5, vx=-3.0)
    w.step(DT)
    assert _labels(w, a + b) == [0, 0, 2, 2]
    merged_at = slept_at = None
    for f in range(400):
        w.step(DT)
        if merged_at is None and len(set(_labels(w, a + b))) == 1:
            merged_at = f
        if w.sleep.asleep.any():
            slept_at = f
            break
    assert merged_at is not None and merged_at < 30
    assert slept_at is not None and w.sleep.asleep.all()
    assert len(set(w.sleep.group.tolist())) == 1 and _labels(w, a + b) == [0, 0, 0, 0]


def test_piles_that_part_split_and_the_one_at_rest_sleeps_alone():
    """Stacks placed touching are one island; B is then kicked away at 6 m/s and slides for
    over a second. A, at rest, falls asleep while B still slides: the island was split
    (a merged one could not sleep with B moving), and the two stacks' ids differ."""
    w = World(substeps=4)
    a, b = _stack(w, 0.0), _stack(w, 0.2)
    for _ in range(20):
        w.step(DT)
    assert len(set(_labels(w, a + b))) == 1
    for k in b:
        w.bodies.v[w.index(k), 0] = 6.0
    for _ in range(120):
        w.step(DT)
        if w.sleep.asleep[[w.index(k) for k in a]].all():
            break
    assert w.sleep.asleep[[w.index(k) for k in a]].all()
    assert not w.sleep.asleep[[w.index(k) for k in b]].any()
    assert np.linalg.norm(w.velocity(b[0])) > 0.5
    la, lb = _labels(w, a), _labels(w, b)
    assert la[0] == la[1] and lb[0] == lb[1] and la[0] != lb[0]


def test_a_sleeping_island_wakes_whole_when_a_ball_hits_one_box():
    """Two touching stacks asleep as one island; a 5 cm ball flies at the far box of B. In
    the frame the first box wakes every box of the island wakes, A's too, masses restored."""
    w = World(substeps=4)
    a, b = _stack(w, 0.0), _stack(w, 0.2)
    for _ in range(200):
        w.step(DT)
    boxes = [w.index(k) for k in a + b]
    assert w.sleep.asleep[boxes].all()
    ball = w.add_body("sphere", radius=0.05, mass=1.0, position=(1.5, 0.1, 0.0), velocity=(-8.0, 0.0, 0.0))
    woke = None
    for f in range(60):
        w.step(DT)
        awake = ~w.sleep.asleep[boxes]
        if awake.any():
            woke = f
            assert awake.all()
            assert np.all(w.bodies.inv_mass[boxes] == 1.0)
            break
    assert woke is not None
    for _ in range(5):
        w.step(DT)
    assert w.velocity(b[0])[0] < -0.05 or w.velocity(b[1])[0] < -0.05   # the hit moved B
    assert w.velocity(ball)[0] > -8.0


def _pile_labels(n: int = 40, frames: int = 150) -> np.ndarray:
    from benchmarks.pile import SIZE, layout

    w = World(substeps=4)
    x, q = layout(n)
    for k in range(n):
        w.add_body("box", size=(SIZE,) * 3, position=x[k], rotation=q[k])
    out = []
    for _ in range(frames):
        w.step(DT)
        out.append(w.colliders.islands.label.copy())
    return np.array(out)


def test_labels_are_identical_run_to_run_and_each_id_is_its_smallest_body():
    """A dropped pile of 40 boxes twice: the labels of every frame agree exactly, each id is
    the smallest body index in its island, and the pile ends in fewer islands than boxes."""
    one, two = _pile_labels(), _pile_labels()
    assert np.array_equal(one, two)
    for label in one:
        assert np.all(label <= np.arange(len(label))) and np.array_equal(label[label], label)
    assert len(np.unique(one[-1])) < 40


def test_world_names_a_body_island_and_keeps_islands_through_a_removal():
    """World.island lists the ids of a body's island (its own first) and World.awake says
    whether it sleeps; removing the top box of stack A keeps the islands consistent (each
    id its smallest body) and the rest still sleeps whole."""
    w = World(substeps=4)
    a, b = _stack(w, 0.0), _stack(w, 0.2)
    w.step(DT)
    assert w.island(b[1]) == [b[1], a[0], a[1], b[0]] and w.awake(a[0])
    w.remove(a[1])
    label = w.colliders.islands.label
    assert np.array_equal(label[label], label) and np.all(label <= np.arange(len(label)))
    for _ in range(200):
        w.step(DT)
    assert not any(w.awake(k) for k in [a[0]] + b)
    assert sorted(w.island(a[0])) == sorted([a[0]] + b)


def test_with_sleep_off_an_island_with_a_jointed_body_splits_once_apart():
    """Sleep off: box B slides into box A, pinned to the world by a ball joint at its
    centre, so they are one island (solved exactly, A being jointed); B is then sent back
    at 4 m/s and once apart the island is split within a frame, though nothing sleeps."""
    w = World(substeps=4, sleep=False)
    a = w.add_body("box", size=(0.2, 0.2, 0.2), position=(0.0, 0.1, 0.0))
    w.add_joint("ball", a, None, anchor_b=(0.0, 0.1, 0.0))
    b = w.add_body("box", size=(0.2, 0.2, 0.2), position=(0.4, 0.1, 0.0), velocity=(-2.0, 0.0, 0.0))
    for _ in range(10):
        w.step(DT)
    assert w.island(b) == [b, a]
    w.bodies.v[w.index(b)] = (4.0, 0.0, 0.0)
    for _ in range(5):
        w.step(DT)
    assert w.position(b)[0] > 0.25 and w.island(b) == [b] and w.island(a) == [a]


def test_with_sleep_off_piles_that_part_split_within_frames():
    """Sleep off: two pairs of touching stacks, 3 m apart, are two islands; in each pair
    one stack is kicked away at 6 m/s. Nothing sleeps, yet in the first frame that splits
    anything both islands split (every marked island, not one a frame) and the four
    stacks are four islands; with nothing marked, no split."""
    w = World(substeps=4, sleep=False)
    pairs = [(_stack(w, x), _stack(w, x + 0.2)) for x in (0.0, 3.0)]
    for _ in range(20):
        w.step(DT)
    stacks = [s for pair in pairs for s in pair]
    assert len({_labels(w, s)[0] for s in stacks}) == 2 and not w.colliders.islands.split.any()
    for _, moved in pairs:
        for k in moved:
            w.bodies.v[w.index(k), 0] = 6.0
    for _ in range(20):
        w.step(DT)
        if len({_labels(w, s)[0] for s in stacks}) > 2:
            break
    labels = [_labels(w, s) for s in stacks]
    assert all(la[0] == la[1] for la in labels) and len({la[0] for la in labels}) == 4
