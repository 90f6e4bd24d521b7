"""hw3's inverse kinematics: CCD passes on the 7-joint chain, 1,000 chains together, the
three solvers on the same targets, the scene's update."""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from benchmarks.registry import bench
from benchmarks.timing import ROOT, median_time, scene_update

ROUNDS = 5   # ours and three.js's, taking turns
FAR = (0.6, 1.3, 0.6)   # out of reach: every joint works, and is slerped back, on every pass


def ccd_rows(model, chain, targets) -> list:
    """One CCD pass on caller-owned buffers (`ccd.CCDChains` of one chain) at the target
    out of reach and over the first 8 passes towards 200 reachable targets, beside three.js
    r187's CCDIKSolver (one iteration per update, the same chain as a SkinnedMesh, the links
    in the same order, each limited to its rest Euler angles +- twice its half-angle limit:
    three.js limits per axis, not by a cone), rounds taking turns; and the same pass
    through the Chain API (lists of tuples converted in and out on every call)."""
    import json
    import tempfile

    import numpy as np

    from benchmarks import threejs
    from engine.animation.ik import ccd

    buffers = ccd.of_chain(chain, FAR)
    reach = [ccd.of_chain(chain, t) for t in targets[:200]]
    rest = np.array(chain.rest)

    def reaching():   # the first 8 passes from the rest pose, one call each
        for one in reach:
            one.state[0, :, 0:4] = rest
            one.solve(1, 0.5)   # re-posed from the rest pose, then its first pass
            for _ in range(7):
                one.one_pass(0.5)

    why = threejs.unavailable()
    spec = {"base_pos": list(chain.base_pos), "base_rot": list(chain.base_rot), "offsets": chain.offsets,
            "rest": chain.rest, "limits": chain.max_angle, "priority": chain.priority, "far": list(FAR),
            "targets": targets[:200]}
    ours_far, ours_reach, their_far, their_reach = [], [], [], []
    with tempfile.NamedTemporaryFile("w", suffix=".json") as f:
        json.dump(spec, f)
        f.flush()
        for _ in range(ROUNDS):
            ours_far.append(median_time(lambda: buffers.one_pass(0.5), repeat=15, number=200) * 1e6)
            ours_reach.append(median_time(reaching, repeat=5) / (8 * len(reach)) * 1e6)
            if why is None:
                js = threejs.ccd(Path(f.name))
                their_far.append(js["far_us"])
                their_reach.append(js["reach_us"])
    via_chain = median_time(lambda: ccd.ccd_pass(chain, FAR, 0.5), repeat=15, number=200) * 1e6
    med = statistics.median
    rows = [("one CCD pass, 7 joints, target out of reach", med(ours_far), "us", "< 50 us"),
            ("one CCD pass, 7 joints, reachable targets (first 8)", med(ours_reach), "us", "< 50 us")]
    if why is not None:
        return rows + [(f"  three.js comparison skipped: {why}", float("nan"), "", ""),
                       ("  through the Chain API (lists converted each call)", via_chain, "us", "")]
    far_ratio = med(a / b for a, b in zip(ours_far, their_far, strict=True))
    reach_ratio = med(a / b for a, b in zip(ours_reach, their_reach, strict=True))
    return rows + [("  three.js r187 CCDIKSolver, 1 iteration, out of reach", med(their_far), "us",
                    f"ours {far_ratio:.2f}x (<= 1.0x; median of {ROUNDS} rounds' ratios)"),
                   ("  three.js, reachable targets (first 8)", med(their_reach), "us", f"ours {reach_ratio:.2f}x"),
                   ("  ours through the Chain API (lists converted each call)", via_chain, "us", "")]


@bench
def hw3_ik():
    """hw3: one CCD pass over the 7-joint priority list beside three.js (`ccd_rows`);
    1,000 chains solved together for 10 passes; the three solvers on the same 1,000
    reachable targets (share within 1 mm in 30 frames of 8 passes, median passes); and
    games/hw3.yaml's update."""
    import numpy as np

    from engine.animation.ik import ccd
    from engine.animation.ik.chain import distance
    from engine.animation.ik.solvers import SOLVERS
    from engine.animation.ik.testing import guy_chain, random_reachable
    from engine.assets import load_model
    from plugins.hw3 import SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY

    model = load_model(ROOT / "assets/lowpoly_guy.glb")
    chain = guy_chain(model, SEED_CHAIN, SEED_LIMITS, SEED_PRIORITY)
    chain.forward()
    rng = np.random.default_rng(1)
    targets = [random_reachable(chain, rng) for _ in range(1000)]
    b = len(targets)
    offsets, rest, limits = np.array(chain.offsets), np.array(chain.rest), np.array(chain.max_angle)
    bp, br = np.tile(chain.base_pos, (b, 1)), np.tile(chain.base_rot, (b, 1))
    tg = np.array(targets)

    def batch():
        rot = np.tile(rest, (b, 1, 1))
        ccd.solve_many(offsets, rest, limits, chain.priority, rot, bp, br, tg, 0.5, 10)

    rows = ccd_rows(model, chain, targets)
    rows.append(("1000 chains x 10 CCD passes (one compiled call)", median_time(batch, repeat=7) * 1e3, "ms",
                 "< 20 ms"))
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
