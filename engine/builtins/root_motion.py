"""Root motion as a plugin: after the pools sample (`animate`, last), every character
with `root_motion: true` has its entity moved by its root's travel and its root put back
over the entity (engine/animation/root_motion.py)."""

from __future__ import annotations

from engine.animation import root_motion as rm
from engine.builtins.animation import pools
from engine.components import Transform
from engine.schedule import step


@step("animate", trylast=True)
def move_roots(app, dt):
    """Each root-motion member's entity on by its root's travel this step."""
    for pool in pools(app):
        members = [i for i, ch in enumerate(pool.characters) if ch.root_motion]
        if not members:
            continue
        res = pool.resources.get("root_motion")
        if res is None:
            track = rm.root_track(pool.asset, pool.clips)
            res = pool.resources["root_motion"] = _Resource(track, {i: rm.RootState() for i in members})
        if res.track is None:
            continue
        durations = [c.duration for c in pool.clips]
        for i in members:
            ch = pool.characters[i]
            tr = app.world.get(int(pool.entities[i]), Transform)
            rm.step(res.track, res.states[i], ch.playback, durations, pool.T[res.track.node, i], tr)


class _Resource:
    """A pool's root track and its members' states (pool resources are released together)."""

    def __init__(self, track, states) -> None:
        self.track, self.states = track, states

    def release(self) -> None:
        """Nothing on the GPU."""
