"""The animation graph as a plugin: the `graph` component on a character (states,
blend spaces, transitions, layers, parameters; docs/graph.md) and `circle_walk` (moves
an entity round a circle at a graph parameter's speed, facing along it). Each step, in
`animate` before the pools sample, parameters follow their curves, each graph takes its
transitions and advances, and its blend is set on its pool (engine/animation/pool_blend.py);
morph weights follow their parameters. Key bindings change parameters on key presses
(from a window, a replay or `Sim.send`); plugins set `app.resources.graphs[entity].params`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from engine.animation.character import Character
from engine.builtins.animation import pools
from engine.components import Transform
from engine.math import quat
from engine.plugins import hookimpl
from engine.schedule import step

if TYPE_CHECKING:   # the graph's modules load only for scenes that have one (start-up)
    from engine.animation.graph import GraphRuntime


@dataclass
class AnimGraph:
    """A character's animation graph (docs/graph.md)."""

    states: dict[str, Any] = field(default_factory=dict)
    parameters: dict[str, Any] = field(default_factory=dict)
    start: str = ""
    transitions: list[Any] = field(default_factory=list)
    layers: dict[str, Any] = field(default_factory=dict)
    morphs: dict[str, Any] = field(default_factory=dict)
    curves: dict[str, Any] = field(default_factory=dict)
    keys: dict[str, Any] = field(default_factory=dict)
    feet: list[str] = field(default_factory=list)   # the foot joints, left first ([]: found by name)


@dataclass
class CircleWalk:
    """Walk round a circle of `radius` metres about `center`, facing along it
    (counter-clockwise seen from above), at the graph blend's ground speed (`speed:
    stride`: its planted feet stay still) or at a graph parameter's value (m/s)."""

    radius: float = 4.0
    center: tuple[float, float, float] = (0.0, 0.0, 0.0)
    speed: str = "stride"
    stance: Any = field(default=None, init=False, repr=False)   # circle_walk.Stance: its planted foot

    def __post_init__(self) -> None:
        if not self.radius > 0:
            raise ValueError("radius must be more than 0")


@hookimpl
def register_components(registry):
    registry.component("graph", AnimGraph)
    registry.component("circle_walk", CircleWalk)


class Graphs(dict):
    """The scene's graph runtimes by entity: the resource `app.resources[Graphs]`
    (`.graphs`); a plugin sets `app.resources.graphs[entity].params`."""

    resource_name = "graphs"


def graphs(app) -> dict[int, GraphRuntime]:
    return app.resources.get(Graphs, {})


@hookimpl
def scene_loaded(app):
    runtimes = {}
    if next(app.world.query(AnimGraph), None) is None and next(app.world.query(CircleWalk), None) is None:
        app.resources.insert(Graphs(runtimes))
        return
    from engine.animation.graph import GraphRuntime
    from engine.animation.graph_build import build_graph
    from engine.animation.pool_blend import BlendSlot, PoolBlend

    gaits: dict[tuple, dict] = {}   # per model (by identity: characters share loaded models) and feet
    for entity, g in app.world.query(AnimGraph):
        ch = app.world.try_get(entity, Character)
        where = app.field(entity, "graph")
        if ch is None:
            raise app.scene.lines.error(where, "graph: the entity has no character")
        try:
            shared = gaits.setdefault((id(ch.asset), tuple(g.feet)), {})
            runtimes[entity] = GraphRuntime(build_graph(g, ch.asset), ch.asset, shared)
        except ValueError as exc:
            raise app.scene.lines.error(where, f"graph: {exc}") from None
    for entity, walk in app.world.query(CircleWalk):
        if entity not in runtimes or (walk.speed != "stride" and walk.speed not in runtimes[entity].params):
            raise app.scene.lines.error(app.field(entity, "circle_walk", "speed"),
                                        f"circle_walk: speed: 'stride' or a graph parameter of this entity, "
                                        f"got '{walk.speed}'")
    app.resources.insert(Graphs(runtimes))
    for pool in pools(app):
        members = [runtimes.get(int(e)) for e in pool.entities]
        if not any(members):
            continue
        if not all(members) or any(m.slots() != members[0].slots() for m in members):
            raise app.scene.lines.error(app.field(int(pool.entities[0]), "graph"),
                                        "graph: characters sharing a model share one graph layout")
        slots = [BlendSlot(c, np.zeros(pool.count), mode, roots, np.zeros(pool.count))
                 for c, mode, roots in members[0].slots()]
        pool.blend = PoolBlend(pool, slots)
        _apply(app, pool, members)
        pool.sample()


def _apply(app, pool, members: list[GraphRuntime]) -> None:
    """The members' graph weights and times into their pool's blend slots; morphs."""
    for i, rt in enumerate(members):
        w, t = rt.weights_times()
        for s, slot in enumerate(pool.blend.slots):
            slot.weights[i], slot.times[i] = w[s], t[s]
        ch = pool.characters[i]
        for target, weight in rt.spec.morphs.items():
            ch.morphs[target] = float(weight.value(rt.params))


@step("animate", tryfirst=True)
def run_graphs(app, dt):
    """Parameters from their curves, every graph's transitions and clocks, the blends set
    on the pools (nothing without graphs)."""
    runtimes = graphs(app)
    if not runtimes:
        return
    for rt in runtimes.values():
        for p, keys in rt.spec.curves.items():
            rt.params[p] = float(np.interp(app.time + dt, keys[:, 0], keys[:, 1]))
        rt.step(dt)
    for pool in pools(app):
        if pool.blend is not None and int(pool.entities[0]) in runtimes:
            _apply(app, pool, [runtimes[int(e)] for e in pool.entities])


@step("post")
def circle_walks(app, dt):
    """Each circle walker on by speed * dt along its circle, turned about its planted foot
    (engine/animation/circle_walk.py): after the pose of this step is built."""
    if not app.world.store(CircleWalk):
        return
    from engine.animation import circle_walk as cw

    for entity, walk in app.world.query(CircleWalk):
        rt = graphs(app)[entity]
        tr = app.world.get(entity, Transform)
        scale = float(np.mean(tr.scale))
        speed = rt.ground_speed() * scale if walk.speed == "stride" else rt.params[walk.speed]
        if walk.stance is None:
            walk.stance = cw.Stance()
        world = app.world.get(entity, Character).world
        down = cw.planted(world, rt.feet, rt.contact)
        tr.position, yaw = cw.step(np.asarray(tr.position, dtype=float), np.asarray(tr.rotation, dtype=float), scale,
                                   np.asarray(walk.center, dtype=float), walk.radius, speed, dt, walk.stance, world,
                                   *down)
        tr.rotation = quat.about_y(yaw)


@hookimpl
def input_event(app, event):
    if event.type != "key_press":
        return None
    used = False
    for rt in graphs(app).values():
        for p, delta in rt.spec.keys.get(event.key, {}).items():
            rt.params[p] += delta
            used = True
    return True if used else None


@hookimpl
def dump_entity(app, entity, name):
    rt = graphs(app).get(entity)
    return None if rt is None else {"graph": rt.report()}
