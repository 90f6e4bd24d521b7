"""Root motion as a plugin: after the pools sample (`animate`, last), every character
with `root_motion: true` has its entity moved and turned by its root's travel and yaw,
and its root put back over the entity (engine/animation/root_motion.py)."""

from __future__ import annotations

from engine.animation import root_motion as rm
from engine.builtins.animation import pools
from engine.components import Transform
from engine.plugins import hookimpl
from engine.schedule import step


@hookimpl(trylast=True)
def scene_loaded(app):
    """Each root-motion member's root state from the pose sampled at load (so the first
    step's travel counts), its root put over the entity."""
    move_roots(app, 0.0)
    for pool in pools(app):
        if _Resource in pool.resources:
            pool.finish()


@step("animate", trylast=True)
def move_roots(app, dt):
    """Each root-motion member's entity on and round by its root's travel this step."""
    for pool in pools(app):
        members = [i for i, ch in enumerate(pool.characters) if ch.root_motion]
        if not members:
            continue
        res = pool.resources.get(_Resource)
        if res is None:
            track = rm.root_track(pool.asset, pool.clips)
            res = pool.resources.insert(_Resource(track, {i: rm.RootState() for i in members}))
        if res.track is None:
            continue
        durations = [c.duration for c in pool.clips]
        for i in members:
            ch = pool.characters[i]
            tr = app.world.get(int(pool.entities[i]), Transform)
            rm.step(res.track, res.states[i], ch.playback, durations, pool.T[res.track.node, i],
                    pool.R[res.track.node, i], tr)


class _Resource:
    """A pool's root track and its members' states (pool resources are released together)."""

    def __init__(self, track, states) -> None:
        self.track, self.states = track, states

    def release(self) -> None:
        """Nothing on the GPU."""
