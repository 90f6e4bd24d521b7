"""Issue 13's capture: reading a BVH file and retargeting it onto the guy."""

from __future__ import annotations

from benchmarks.registry import bench
from benchmarks.timing import ROOT, median_time


@bench
def mocap():
    """Issue 13: reading the CMU capture 01_01.bvh (2,752 frames, 31 joints) beside numpy's
    loadtxt of its motion numbers alone (the floor for the parse), and retargeting it onto
    the guy, feet free and locked. Without the conformance file, the committed synthetic
    walk (121 frames) stands in."""
    import numpy as np

    from engine.animation import joint_maps
    from engine.animation.retarget import retarget
    from engine.assets import load_model
    from engine.assets.bvh import load_bvh

    path = ROOT.parent / "shared" / "conformance" / "bvh" / "01_01.bvh"
    label = "01_01.bvh"
    if not path.exists():
        path, label = ROOT / "assets" / "mocap" / "synthetic_walk.bvh", "synthetic_walk.bvh (01_01.bvh absent)"
    text = path.read_text()
    body = text[text.index("Frame Time"):].split("\n", 1)[1]
    guy = load_model(ROOT / "assets/lowpoly_guy.glb")
    src = load_bvh(path)
    jmap = joint_maps.choose(src.skeleton.names, str(path))
    read = median_time(lambda: load_bvh(path), repeat=7)
    floor = median_time(lambda: np.loadtxt(body.splitlines()), repeat=5)
    free = median_time(lambda: retarget(src, src.clips[0], guy, jmap, "r"), repeat=7)
    lock = median_time(lambda: retarget(src, src.clips[0], guy, jmap, "r", "lock"), repeat=5)
    return [(f"read {label}", read * 1e3, "ms", "< 500 ms"),
            ("  numpy.loadtxt of its motion numbers alone", floor * 1e3, "ms", "(comparison)"),
            (f"retarget {label} onto the guy", free * 1e3, "ms", "< 1000 ms"),
            ("  with --feet lock", lock * 1e3, "ms", "")]
