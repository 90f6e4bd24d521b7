"""Core plugin: the engine's own component and section names, and the renderer's metrics."""

from engine.components import register_core
from engine.plugins import hookimpl


@hookimpl
def register_components(registry):
    register_core(registry)


RENDERER_METRICS = ("draw_calls", "instances_drawn")  # the only keys a rendered run's dump adds


@hookimpl
def dump_metrics(app):
    """`draw_calls`: the last rendered frame's count (rendered runs only); with
    characters, `instances_drawn`: the pooled members it drew instanced (not culled)."""
    if app.renderer is None:
        return None
    out = {"draw_calls": app.renderer.draw_calls}
    from engine.animation.pool import Pools

    if app.resources.get(Pools) and hasattr(app.renderer, "instances"):
        out["instances_drawn"] = app.renderer.instances
    return out
