"""hw2's paths: arc-length tables, distance look-ups, the scene's update."""

from __future__ import annotations

from benchmarks.registry import bench
from benchmarks.timing import median_time, scene_update


@bench
def hw2_path():
    """hw2: arc-length table of a 100-segment path; 100,000 distance-to-parameter look-ups
    together; and games/hw2.yaml's update with no rendering."""
    import numpy as np

    from engine.geom.arc_length import build
    from engine.geom.bezier import spline_through

    rng = np.random.default_rng(0)
    pts = np.cumsum(rng.normal(size=(101, 3)) * [1, 0, 1], axis=0)
    spline = spline_through(pts)
    table = build(spline)
    s = rng.uniform(0, table.total, 100_000)
    return [("arc-length table, 100 segments", median_time(lambda: build(spline)) * 1e3, "ms", "< 5 ms"),
            ("100,000 distance -> parameter look-ups", median_time(lambda: table.param_at(s)) * 1e3, "ms",
             "< 20 ms"),
            ("hw2.yaml update (no render), per frame", scene_update("games/hw2.yaml") * 1e3, "ms", "< 1 ms")]
