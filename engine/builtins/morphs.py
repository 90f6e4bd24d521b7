"""Morph targets as a plugin: each character's `morphs` field is checked against its
model's target names at load, and each step (in `edit_pose`, after the game plugins set
clips and weights) every pool's per-member weights are sampled for the renderer
(engine/animation/morph_pool.py)."""

from __future__ import annotations

from engine.animation import morph_pool
from engine.animation.character import Character
from engine.builtins.animation import pools
from engine.plugins import hookimpl
from engine.schedule import step


@hookimpl
def scene_loaded(app):
    for entity, ch in app.world.query(Character):
        if ch.morphs:
            try:
                morph_pool.check_names(ch.asset, ch.morphs)
            except (KeyError, ValueError) as exc:
                raise app.scene.lines.error(app.field(entity, "character") + ("morphs",),
                                            f"character: morphs: {exc.args[0]}") from None
    for pool in pools(app):
        morph_pool.update(pool)


@step("edit_pose")
def sample_morphs(app, dt):
    """Every pool's morph weights for this step."""
    for pool in pools(app):
        morph_pool.update(pool)
