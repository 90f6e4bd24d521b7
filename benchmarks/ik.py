"""hw3's inverse kinematics: CCD passes on the 7-joint chain, 1,000 chains together, the
three solvers on the same targets, the scene's update."""

from __future__ import annotations

import time

from benchmarks.registry import bench
from benchmarks.timing import ROOT, median_time, scene_update


@bench
def hw3_ik():
    """hw3: one CCD pass over the 7-joint priority list, at a target out of reach (every
    joint slerped back on every pass: the worst case) and averaged over the first 8 passes
    towards 200 reachable targets; 1,000 chains solved together for 10 passes; the three
    solvers on the same 1,000 reachable targets (share within 1 mm in 30 frames of 8
    passes, median passes); and games/hw3.yaml's update."""
    import numpy as np

    from engine.animation.ik import ccd_batch
    from engine.animation.ik.ccd import ccd_pass
    from engine.animation.ik.chain import distance
    from engine.animation.ik.solvers import SOLVERS
    from engine.animation.ik.testing import guy_chain, random_reachable
    from engine.assets import load_model
    from plugins.hw3 import SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY

    model = load_model(ROOT / "assets/lowpoly_guy.glb")
    chain = guy_chain(model, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
    chain.forward()
    far = (0.6, 1.3, 0.6)  # out of reach: every joint works, and is slerped back, on every pass
    one = median_time(lambda: ccd_pass(chain, far, 0.5), repeat=15, number=200)
    rng = np.random.default_rng(1)
    targets = [random_reachable(chain, rng) for _ in range(1000)]
    fresh = [guy_chain(model, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY) for _ in range(200)]

    def reaching():   # the first 8 passes from the rest pose towards 200 reachable targets
        for c, t in zip(fresh, targets, strict=False):
            c.rotations = list(c.rest)
            c.forward()
            for _ in range(8):
                ccd_pass(c, t, 0.5)

    reach_one = median_time(reaching, repeat=5) / (8 * len(fresh))
    b = len(targets)
    offsets, rest, limits = np.array(chain.offsets), np.array(chain.rest), np.array(chain.max_angle)
    bp, br = np.tile(chain.base_pos, (b, 1)), np.tile(chain.base_rot, (b, 1))
    tg = np.array(targets)

    def batch(dtype=np.float64):
        rot = np.tile(rest, (b, 1, 1))
        ccd_batch.solve(offsets, rest, limits, chain.priority, rot, bp, br, tg, 0.5, 10, dtype)

    rows = [("one CCD pass, 7 joints, target out of reach", one * 1e6, "us", "< 50 us"),
            ("one CCD pass, 7 joints, reachable targets", reach_one * 1e6, "us", "< 50 us"),
            ("1000 chains x 10 CCD passes, vectorised", median_time(batch, repeat=7) * 1e3, "ms", "< 20 ms"),
            ("  the same in float32", median_time(lambda: batch(np.float32), repeat=7) * 1e3, "ms", "")]
    damping = {"ccd": 0.5, "fabrik": 1.0, "dls": 0.05}
    for name, solve in SOLVERS.items():
        ok, used_all = 0, []
        t0 = time.perf_counter()
        for t in targets:
            c = guy_chain(model, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
            used = 0
            for _frame in range(30):
                used += solve(c, t, 8, damping[name], 1e-4)
                if distance(c.effector, t) < 1e-3:
                    ok += 1
                    used_all.append(used)
                    break
        per = (time.perf_counter() - t0) / len(targets)
        rows.append((f"  {name}: share within 1 mm", 100 * ok / len(targets), "%", ">= 95% (CCD), 99% (best)"))
        rows.append((f"  {name}: median passes / time per target", float(np.median(used_all)), "",
                     f"{per * 1e3:.2f} ms"))
    rows.append(("hw3.yaml update (no render), per frame", scene_update("games/hw3.yaml") * 1e3, "ms", "< 1 ms"))
    return rows
