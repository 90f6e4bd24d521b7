"""Drawing the character pools (the `draw` of the animation builtin, on graphics' side):
skin through engine.graphics.skinned, bones as debug lines."""

from __future__ import annotations

from engine.animation.bones import bone_segments
from engine.components import Transform
from engine.graphics import skinned

BONE_COLOR = (1.0, 0.85, 0.1)
JOINT_COLOR = (0.9, 0.2, 0.1)


def draw_pools(renderer, app, pools) -> None:
    """Every pool's members in their render modes."""
    for pool in pools:
        for entity, ch in zip(pool.entities.tolist(), pool.characters, strict=True):
            model = app.world.get(entity, Transform).matrix()
            if ch.render in ("skin", "skin+bones"):
                skinned.draw_character(renderer, pool, ch, model)
            if ch.render in ("bones", "skin+bones"):
                pts, pairs = bone_segments(ch, model)
                for p, c in pairs:
                    renderer.debug.line(pts[p], pts[c], BONE_COLOR, on_top=True)
                for p in pts:
                    renderer.debug.point(p, JOINT_COLOR)
