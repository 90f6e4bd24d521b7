"""Drawing the character pools (the animation builtin's `draw`, on graphics' side): the
opaque members of a pool instanced (engine/graphics/instanced.py), transparent ones
(skin+bones) one by one (engine/graphics/skinned.py), bones as debug lines."""

from __future__ import annotations

import numpy as np

from engine.animation.bones import bone_segments
from engine.animation.bounds import model_matrices
from engine.components import Transform
from engine.graphics import skinned
from engine.graphics.instanced import draw_instanced

BONE_COLOR = (1.0, 0.85, 0.1)
JOINT_COLOR = (0.9, 0.2, 0.1)


def pool_models(app, pool) -> np.ndarray:
    """(B, 4, 4) model matrices of the pool's members, from their transforms."""
    trs = [app.world.get(e, Transform) for e in pool.entities.tolist()]
    return model_matrices(np.array([t.position for t in trs], dtype=float),
                          np.array([t.rotation for t in trs], dtype=float),
                          np.array([t.scale for t in trs], dtype=float))


def draw_pools(renderer, app, pools) -> None:
    """Every pool's members in their render modes; `renderer.instances` counts the
    instanced members drawn (those inside the view)."""
    renderer.instances = 0
    for pool in pools:
        models = pool_models(app, pool)
        # the instanced shader blends 4 influences linearly: members skinned with dual
        # quaternions, models with 8 influences, rigid parts or morph targets are drawn one by one
        single = (any(p.skin is None or p.morph_positions is not None for p in pool.asset.primitives)
                  or skinned.gpu_model(pool).eight_influences)
        alone = [ch.render == "skin+bones" or (ch.render == "skin" and (single or ch.skinning != "linear"))
                 for ch in pool.characters]
        opaque = np.array([i for i, ch in enumerate(pool.characters) if ch.render == "skin" and not alone[i]],
                          dtype=np.int64)
        if len(opaque):
            tints = np.array([ch.tint if ch.tint is not None else (1.0, 1.0, 1.0) for ch in pool.characters],
                             dtype=float)
            renderer.instances += draw_instanced(renderer, pool, opaque, models, tints)
        for i, ch in enumerate(pool.characters):
            if alone[i]:
                skinned.draw_character(renderer, pool, ch, models[i])
            if ch.render in ("bones", "skin+bones"):
                pts, pairs = bone_segments(ch, models[i])
                for p, c in pairs:
                    renderer.debug.line(pts[p], pts[c], BONE_COLOR, on_top=True)
                for p in pts:
                    renderer.debug.point(p, JOINT_COLOR)
