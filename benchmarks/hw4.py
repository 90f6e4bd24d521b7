"""hw4's chains and rotation update, beside PyBullet on the same chain and free box."""

from __future__ import annotations

import statistics

from benchmarks.registry import bench
from benchmarks.timing import ROOT, alternating, median_time, scene_update


@bench
def hw4_chain():
    """hw4: one step (dt = 1/240 s) of the hanging chain at 10, 50 and 200 links after 1 s
    of swinging, beside PyBullet's on the same chain (optional: pip install pybullet), and
    games/hw4.yaml's update per frame. Ours is timed twice: the app's whole frame, and the
    World's step alone (what PyBullet's stepSimulation does); the three take turns, ten
    steps at a time, so a drift in the machine's speed reaches them alike."""
    from benchmarks import pybullet_chain
    from engine.run.app import App

    rows, ours = [], {}
    for links in (10, 50, 200):
        app = App.load(str(ROOT / "games/chain.yaml"), [f"chain.links={links}", "physics.substeps=1"], dt=1 / 240)
        for _ in range(240):
            app.step()
        ps = app.resources.physics   # the World's step alone, as PyBullet's stepSimulation is timed
        fns = {"frame": app.step, "world": lambda ps=ps: ps.step(1 / 240)}
        pb = pybullet_chain.Chain(links) if pybullet_chain.available() else None
        if pb is not None:
            for _ in range(240):
                pb.step()
            fns["pybullet"] = pb.step
        t = {k: v * 1e3 for k, v in alternating(fns).items()}   # ours and PyBullet's in turn, ten steps each
        ours[links] = t["frame"]
        rows.append((f"chain step, {links} links (dt 1/240 s)", ours[links], "ms", "<= 2x PyBullet (issue 23)"))
        rows.append(("  of which the World's step alone", t["world"], "ms", ""))
        if pb is not None:
            pb.close()
            rows.append(("  PyBullet, same chain / ratio ours:theirs (frame; World step)", t["pybullet"], "ms",
                         f"{ours[links] / t['pybullet']:.1f}x; {t['world'] / t['pybullet']:.1f}x"))
    if not pybullet_chain.available():
        rows.append(("  PyBullet: not installed (pip install pybullet)", float("nan"), "", ""))
    rows.append(("  chain cost 50 -> 200 links", ours[200] / ours[50], "x", "<= 6x"))
    rows.append(("hw4.yaml update (no render), per frame", scene_update("games/hw4.yaml") * 1e3, "ms", "< 4 ms"))
    return rows


@bench
def hw4_rotation():
    """Issue 19: a step with the splitting rotation update beside one with the old
    first-order update (Params.rotation), on the 200-link chain (dt 1/240 s) and
    games/hw4.yaml: one run of each scene, the two updates taking turns at ten steps each
    (so both are timed on the same states, with the same bodies asleep); and the drift of
    |L| and energy of the free box over 20 s, ours before / after and PyBullet's."""
    from benchmarks import pybullet_chain, tumble
    from engine.run.app import App

    scenes = {"200-link chain step (dt 1/240 s)": ("games/chain.yaml", ["chain.links=200", "physics.substeps=1"],
                                                   1 / 240),
              "hw4.yaml update (no render), per frame": ("games/hw4.yaml", [], None)}
    rows = []
    for label, (scene, sets, dt) in scenes.items():
        app = App.load(str(ROOT / scene), sets, dt=dt)
        params = app.resources.physics.params
        for _ in range(240):
            app.step()
        times = {"first_order": [], "splitting": []}
        for _ in range(25):
            for rotation, ts in times.items():
                params.rotation = rotation
                ts.append(median_time(app.step, repeat=1, number=10))
        old, new = (statistics.median(times[r]) * 1e3 for r in ("first_order", "splitting"))
        rows.append((f"{label}, first-order rotation", old, "ms", ""))
        rows.append(("  the same, splitting rotation / ratio", new, "ms", f"{new / old:.3f}x (<= 1.10x)"))
    for dt, name in ((1 / 60, "1/60"), (1 / 240, "1/240"), (1 / 960, "1/960")):
        for rotation, what in (("first_order", "first order (before)"), ("splitting", "splitting (after)")):
            dl, de = tumble.ours(dt, rotation)
            rows.append((f"free box 20 s at {name} s, {what}: energy drift", 1e6 * de, "ppm",
                         f"|L| drift {dl:.2g}, energy {de:.2g} (relative)"))
    if pybullet_chain.available():
        dl, de = tumble.pybullet(1 / 240)
        rows.append(("free box 20 s at 1/240 s, PyBullet: energy drift", 1e6 * de, "ppm",
                     f"|L| drift {dl:.2g}, energy {de:.2g} (relative)"))
    else:
        rows.append(("  PyBullet: not installed (pip install pybullet)", float("nan"), "", ""))
    return rows
