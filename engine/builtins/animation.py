"""AnimationManager as a plugin: every `character` advances its playback each fixed step,
after the game plugins (which set clips and speeds) and before anything that reads the
pose. Plugins edit the sampled pose through the `edit_pose` hook (IK, say)."""

from __future__ import annotations

import numpy as np

from engine.animation import character as ch_mod
from engine.animation import foot_lock
from engine.animation.character import Character
from engine.animation.foot_lock import FootLock
from engine.animation.playback import advance
from engine.components import Transform
from engine.errors import EngineError
from engine.plugins import hookimpl


@hookimpl
def register_components(registry):
    registry.component("character", Character)
    registry.component("foot_lock", FootLock)


@hookimpl(tryfirst=True)
def scene_loaded(app):  # first, so game plugins find their characters loaded
    for entity, ch in app.world.query(Character):
        where = app.field(entity, "character")
        path = ch_mod.resolve_asset(ch.model, app.scene.path)
        try:
            ch_mod.attach(ch, path, app.scene.path)
        except EngineError as exc:
            field = "model" if exc.file in (None, str(path)) or not ch.clips else "clips"
            raise app.scene.lines.error(where + (field,), f"{ch.model if field == 'model' else 'clips'}: "
                                        f"{exc}") from None
        except KeyError as exc:
            raise app.scene.lines.error(where + ("clip",), f"character: {exc.args[0]}") from None
        if not app.world.has(entity, Transform):
            app.world.add(entity, Transform())
        lock = app.world.try_get(entity, FootLock)
        if lock is not None:
            try:
                walk = ch.asset.clip("walk") if any(c.name == "walk" for c in ch.asset.clips) else ch.asset.clips[0]
                foot_lock.setup(lock, ch.asset.skeleton,
                                foot_lock.ankle_floors(ch.asset.skeleton, walk, lock.legs))
            except (ValueError, IndexError) as exc:
                raise app.scene.lines.error(app.field(entity, "foot_lock"), f"foot_lock: {exc}") from None


@hookimpl(trylast=True)
def fixed_update(app, dt):
    for entity, ch in app.world.query(Character):
        advance(ch.playback, dt, ch.compiled)
        ch_mod.update_pose(ch)
        app.plugins.call("edit_pose", app=app, entity=entity, character=ch)
        lock = app.world.try_get(entity, FootLock)
        if lock is not None:
            foot_lock.apply(lock, ch.asset.skeleton, ch.pose, app.world.get(entity, Transform).matrix(), dt)
        ch_mod.finish_pose(ch)


@hookimpl
def dump_entity(app, entity, name):
    ch = app.world.try_get(entity, Character)
    if ch is None or ch.world is None:
        return None
    model = app.world.get(entity, Transform).matrix()
    world = model @ ch.world
    keys = ch.asset.skeleton.keys
    joints = {keys[i]: world[i].T.reshape(-1).tolist() for i in range(len(keys))}
    return {"joints": joints}


@hookimpl
def draw(app, renderer):
    from engine.graphics.skinned import draw_character

    for entity, ch in app.world.query(Character):
        draw_character(renderer, ch, app.world.get(entity, Transform).matrix())


def bone_segments(ch: Character, model: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions of every joint and (parent, child) index pairs for bone drawing."""
    pts = (model @ ch.world)[:, :3, 3]
    parents = ch.asset.skeleton.parents
    pairs = np.array([(p, i) for i, p in enumerate(parents) if p >= 0], dtype=np.int64).reshape(-1, 2)
    return pts, pairs
