"""hw1's pose jobs: sampling, local-to-world and palette for one character and for
1,000, and CPU skinning of 100,000 vertices."""

from __future__ import annotations

import statistics

from benchmarks.registry import bench
from benchmarks.timing import ROOT, median_time


@bench
def pose_eval():
    """hw1: sample every channel, local-to-world and palette for the 22-joint guy; one
    character, and 1,000 characters at 1,000 distinct clip times evaluated together."""
    import numpy as np

    from engine.animation.local_to_world import world_affine_soa, world_matrices
    from engine.animation.palette import palette, palette_soa
    from engine.animation.sampling import compile_clip, sample
    from engine.assets import load_model

    model = load_model(ROOT / "assets/lowpoly_guy.glb")
    sk, skin = model.skeleton, model.skins[0]
    clip = compile_clip(model.clip("walk"))
    state = {"t": 0.0}

    def one():
        state["t"] = (state["t"] + 0.0137) % 1.0
        T, R, S = sample(clip, sk, state["t"])
        return palette(world_matrices(sk, T, R, S), skin)

    times = np.linspace(0.0, clip.duration, 1000)
    clip32 = compile_clip(model.clip("walk"), np.float32)

    def crowd(c):
        T, R, S = sample(c, sk, times)
        return palette_soa(*world_affine_soa(sk, T, R, S), skin)

    t1 = median_time(one, repeat=7, number=500)
    t2 = median_time(lambda: crowd(clip32), repeat=7, number=3)
    t3 = median_time(lambda: crowd(clip), repeat=7, number=3)
    return [("pose eval, 1 character", t1 * 1e6, "us", "< 150 us"),
            ("pose eval, 1000 characters, per character (float32)", t2 / 1000 * 1e6, "us", "< 10 us"),
            ("  the same in float64", t3 / 1000 * 1e6, "us", "")]


@bench
def cpu_skinning():
    """hw1: CPU skinning of 100,000 vertices with 4 influences (the per-frame job on a
    mesh prepared once), float32 and float64; linear blend and dual quaternions timed in
    turn, run by run, so both see the same load."""
    import numpy as np

    from engine.animation import dqs
    from engine.animation.skinning import prepare, skin
    from engine.math import quat

    rng = np.random.default_rng(0)
    v, j = 100_000, 22
    pal = np.tile(np.eye(4), (j, 1, 1))
    pal[:, :3, :3] = quat.to_matrix(quat.normalize(rng.normal(size=(j, 4))))  # rigid, as DQS needs
    pal[:, :3, 3] = rng.normal(size=(j, 3))
    pos = rng.normal(size=(v, 3))
    joints = rng.integers(0, j, size=(v, 4))
    w = rng.uniform(size=(v, 4))
    w /= w.sum(1, keepdims=True)
    rows = []
    for dtype, name in ((np.float32, "float32"), (np.float64, "float64")):
        mesh = prepare(pos, joints, w, dtype)
        lin, dq = [], []
        for _ in range(7):
            lin.append(median_time(lambda m=mesh: skin(pal, m), repeat=1))
            dq.append(median_time(lambda m=mesh: dqs.skin("dqs", pal, m), repeat=1))
        lin_ms, dq_ms = statistics.median(lin) * 1e3, statistics.median(dq) * 1e3
        rows.append((f"CPU skinning 100k vertices, {name}", lin_ms, "ms", "< 10 ms"))
        rows.append((f"  dual quaternions, {name} / ratio to linear blend", dq_ms, "ms",
                     f"{dq_ms / lin_ms:.2f}x (target <= 2x)"))
    return rows
