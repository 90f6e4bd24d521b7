"""The physics world's benchmarks (issue 23): the piles' first 5 s after the drop and the
fault corpus, each beside PyBullet in the same run."""

from __future__ import annotations

from benchmarks.registry import bench


@bench
def physics_piles():
    """issue 23: piles of 100 and 300 boxes, mean and p95 ms per frame over the first 5 s
    after the drop, beside PyBullet (benchmarks/pile.py; sizes: BENCH_PILES=100)."""
    import os

    from benchmarks.pile import impact_rows

    return impact_rows([int(s) for s in os.environ.get("BENCH_PILES", "100,300").split(",")])


@bench
def physics_faults():
    """issue 23: the fault corpus (creep, slide, overlaps, fast ball, mass ratio), the
    World beside PyBullet on the same bodies (benchmarks/physics_faults.py)."""
    from benchmarks.physics_faults import rows

    return rows()


@bench
def physics_motors():
    """issue 23: joint motors' cost per frame (a 16-link chain with and without a servo on
    every joint) and a fresh process's first frame (benchmarks/physics_motors.py)."""
    from benchmarks.physics_motors import rows

    return rows()
