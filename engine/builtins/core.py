"""Core plugin: the engine's own component and section names."""

from engine.components import register_core
from engine.plugins import hookimpl


@hookimpl
def register_components(registry):
    register_core(registry)
