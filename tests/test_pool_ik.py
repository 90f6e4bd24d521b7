"""hw3's reach on a pool: two guys of one model reaching at once are solved together by
ccd.solve_many (one call a frame), and reach their targets as well as each alone does."""

from __future__ import annotations

import numpy as np

from engine.animation.character import Character
from engine.run.app import App

TWO = """name: two
plugins: [hw3]
entities:
  - name: guy
    transform: {position: [0, 0, 0]}
    character: {model: assets/lowpoly_guy.glb, clip: idle}
    foot_lock: {}
    reach: {target: t1}
  - name: guy2
    transform: {position: [3, 0, 0], rotation: [0, 0.3826834, 0, 0.9238795]}
    character: {model: assets/lowpoly_guy.glb, clip: idle}
    reach: {target: t2}
  - {name: t1, transform: {position: [-0.45, 1.15, 0.35]}}
  - {name: t2, transform: {position: [2.75, 1.2, 0.5]}}
"""


def _errors(app: App) -> list[float]:
    out = []
    for guy, target in (("guy", "t1"), ("guy2", "t2")):
        e = app.world.find(guy)
        if e is None:
            continue
        ch = app.world.get(e, Character)
        from engine.components import Transform

        hand = (app.world.get(e, Transform).matrix() @ ch.world[ch.asset.skeleton.index("Bone09")])[:3, 3]
        out.append(float(np.linalg.norm(hand - app.world.get(app.world.by_name(target), Transform).position)))
    return out


def test_two_reaching_guys_in_one_pool_are_solved_together(tmp_path, monkeypatch):
    from engine.animation.ik import ccd

    calls = []
    real = ccd.solve_many
    monkeypatch.setattr(ccd, "solve_many", lambda *a, **k: calls.append(a[4].shape) or real(*a, **k))
    scene = tmp_path / "two.yaml"
    scene.write_text(TWO)
    app = App.load(str(scene))
    assert len(app.resources.pools) == 1 and app.resources.pools[0].count == 2
    for _ in range(120):
        app.step()
    assert len(calls) >= 90 and all(shape == (2, 7, 4) for shape in calls)
    both = _errors(app)
    assert max(both) < 1e-3, both
    # each alone (the single-chain solver, early stop at the tolerance) gets as close
    for keep in ("guy", "guy2"):
        drop = "guy2" if keep == "guy" else "guy"
        lines = TWO.split("\n  - ")
        alone = tmp_path / f"{keep}.yaml"
        alone.write_text("\n  - ".join(x for x in lines if not x.startswith(f"name: {drop}\n")))
        one = App.load(str(alone))
        for _ in range(120):
            one.step()
        assert _errors(one)[0] < 1e-3
    assert len(calls) < 125   # the single scenes did not call the batch
