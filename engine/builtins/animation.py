"""AnimationManager as a plugin: characters sharing a model form one `Pool`, posed
together each fixed step in two stages of the schedule (engine/schedule.py): `animate`
(clocks, sampling, cross-fades) after the game plugins set clips and speeds, then
`edit_pose` (the plugins' `edit_pose` hooks, given each pool, then foot locking, then
local-to-world and palettes), before physics."""

from __future__ import annotations

from engine.animation import character as ch_mod
from engine.animation import foot_lock
from engine.animation.character import Character
from engine.animation.foot_lock import FootLock
from engine.animation.pool import Pool, Pools
from engine.assets import character_models
from engine.components import Transform
from engine.core import find_file
from engine.errors import EngineError
from engine.plugins import hookimpl
from engine.schedule import step


@hookimpl
def register_components(registry):
    registry.component("character", Character)
    registry.component("foot_lock", FootLock)


def pools(app) -> list[Pool]:
    """The app's character pools (one per model), built at scene load."""
    return app.resources.get(Pools, [])


@hookimpl(tryfirst=True)
def scene_loaded(app):  # first, so game plugins find their characters loaded
    groups: dict[str, list] = {}
    for entity, ch in app.world.query(Character):
        where = app.field(entity, "character")
        path = ch_mod.resolve_asset(ch.model, app.scene.path)
        _check_files(app, where, ch, path)
        try:
            character_models.attach(ch, path, app.scene.path, pose=False)
        except EngineError as exc:
            field = "model" if exc.file in (None, str(path)) or not ch.clips else "clips"
            raise app.scene.lines.error(where + (field,), f"{ch.model if field == 'model' else 'clips'}: "
                                        f"{exc}") from None
        except KeyError as exc:
            raise app.scene.lines.error(where + ("clip",), f"character: {exc.args[0]}") from None
        if not app.world.has(entity, Transform):
            app.world.add(entity, Transform())
        # one pool per model as played: the file, its retargeted clips, the precision
        key = (str(path), character_models.clip_sources(ch, path, app.scene.path), ch.precision)
        groups.setdefault(key, []).append((entity, ch))
    app.resources.insert(Pools(Pool(path, members) for (path, _, _), members in groups.items()))
    for pool in pools(app):
        for i, entity in enumerate(pool.entities.tolist()):
            lock = app.world.try_get(entity, FootLock)
            if lock is not None:
                _setup_lock(app, entity, pool, lock)
                pool.foot_locks.append((i, entity, lock))


def _check_files(app, where: tuple, ch: Character, path) -> None:
    """A character's model and its clips' motion and map files exist, or one error line at
    the field that names the missing one, saying where it looked."""
    scene = app.scene.path
    missing = [(("model",), "model", ch.model)] if not path.exists() else []
    for name, spec in ch.clips.items():
        for key, what in (("from", "motion file"), ("map", "joint map")):
            if spec.get(key) and not ch_mod.resolve_asset(spec[key], scene).exists():
                missing.append((("clips", name, key), what, spec[key]))
    if missing:
        keys, what, name = missing[0]
        raise app.scene.lines.error(where + keys, f"character: {find_file.not_found(what, name, scene)}")


def _setup_lock(app, entity: int, pool: Pool, lock: FootLock) -> None:
    asset = pool.asset
    try:
        walk = asset.clip("walk") if any(c.name == "walk" for c in asset.clips) else asset.clips[0]
        foot_lock.setup(lock, asset.skeleton, foot_lock.ankle_floors(asset.skeleton, walk, lock.legs))
    except (ValueError, IndexError) as exc:
        raise app.scene.lines.error(app.field(entity, "foot_lock"), f"foot_lock: {exc}") from None


@step("animate")
def animate(app, dt):
    """Every pool's clocks advance and its clips are sampled (and cross-faded)."""
    for pool in pools(app):
        pool.animate(dt)


@step("edit_pose", trylast=True)
def edit_and_finish(app, dt):
    """The `edit_pose` hooks (IK) on each pool, foot locking, then world and palettes
    (the hooks called only where a plugin has one)."""
    hooked = bool(app.plugins.pm.hook.edit_pose.get_hookimpls())
    for pool in pools(app):
        if hooked:
            app.plugins.call("edit_pose", app=app, pool=pool)
        for i, entity, lock in pool.foot_locks:
            foot_lock.apply(lock, pool.skeleton, pool.pose_of(i), app.world.get(entity, Transform).matrix(), dt)
        pool.finish()


@hookimpl
def dump_entity(app, entity, name):
    ch = app.world.try_get(entity, Character)
    if ch is None or ch.world is None or not ch.dump_joints:
        return None
    world = app.world.get(entity, Transform).matrix() @ ch.world
    keys = ch.asset.skeleton.keys
    return {"joints": {keys[i]: world[i].T.reshape(-1).tolist() for i in range(len(keys))}}


@hookimpl
def draw(app, renderer):
    from engine.graphics.characters import draw_pools

    draw_pools(renderer, app, pools(app))


@hookimpl
def shutdown(app):
    for pool in pools(app):
        pool.release()
