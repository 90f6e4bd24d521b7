"""Hook specifications (the one place that documents them) and the plugin manager.

A plugin is a module with functions marked `@hookimpl`, named like the specs below. It
is found through the `engine.plugins` entry-point group or named in a scene by module
path (or by a `.py` file path relative to the scene)::

    from engine.plugins import hookimpl

    @hookimpl
    def fixed_update(app, dt):
        ...

Every hook gets the running `App` (world, input, camera, settings, scene sections).
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

import pluggy

from engine.core.plugin_checks import check_module, import_failure, short, spec_arguments
from engine.errors import EngineError, PluginError, StateError

PROJECT = "engine"
GROUP = "engine.plugins"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


class Hooks:
    """The hook specifications, in the order a run calls them."""

    @hookspec
    def register_components(self, registry):
        """Register component types (`registry.component(name, cls)`) and top-level scene
        sections (`registry.section(name, cls)`), so scene files can name them."""

    @hookspec
    def scene_loaded(self, app):
        """The world is built from the scene: set up resources, look up entities, and
        check cross-entity references (raise EngineError for bad input)."""

    @hookspec(firstresult=True)
    def input_event(self, app, event):
        """An input event before the fixed step of its frame. Return True to consume it,
        so hooks registered earlier (the camera controls, say) do not see it."""

    @hookspec
    def fixed_update(self, app, dt):
        """Advance the simulation by one fixed step of `dt` seconds (deterministic: read
        time from `app.time` and input from `app.input`, never from a wall clock). Runs in
        the schedule's `update` stage, or the one `engine.schedule.step(stage)` declares."""

    @hookspec
    def edit_pose(self, app, pool):
        """Change the sampled local poses of a character pool before its world matrices are
        built (`pool.T`, `pool.R`, `pool.S`: (joints, members, 3 / 4 / 3); edit in place;
        one member: `pool.characters[i].pose`, or `pool.pose_of(i)`, views). IK lives here."""

    @hookspec
    def draw(self, app, renderer):
        """Draw this plugin's things with the renderer (only when rendering)."""

    @hookspec
    def debug_draw(self, app, lines):
        """Add debug lines and points: `lines.line(a, b, color)`, `lines.point(p, color)`."""

    @hookspec
    def dump_entity(self, app, entity, name):
        """Extra fields for entity `name` in `--dump-state` (a dict), or None."""

    @hookspec
    def dump_metrics(self, app):
        """Metrics for `--dump-state` (a dict of name to number), or None."""

    @hookspec(firstresult=True)
    def suggested_seconds(self, app):
        """How long a run of this scene is worth watching (seconds), for `engine plot`."""

    @hookspec
    def plot(self, app, history, figure):
        """Add this plugin's panels to a matplotlib `figure` for `engine plot`; `history`
        is the list of dumped states, frame by frame. Return True if it drew anything."""

    @hookspec
    def shutdown(self, app):
        """The run ends (normally or not): release what the plugin holds."""


BUILTINS = ("engine.builtins.core", "engine.builtins.camera_control", "engine.builtins.picking",
            "engine.builtins.physics", "engine.builtins.animation", "engine.builtins.morphs",
            "engine.builtins.graph", "engine.builtins.root_motion")
BUILTIN_NAMES = tuple(module.rsplit(".", 1)[-1] for module in BUILTINS)   # the names a run registers them by


@cache
def installed() -> dict[str, metadata.EntryPoint]:
    """Entry-point plugins by name (read once per process)."""
    return {ep.name: ep for ep in metadata.entry_points(group=GROUP)}


def load_module(spec: str, base_dir: Path | None = None) -> types.ModuleType:
    """Import a plugin named by entry point, module path, or `.py` file path."""
    eps = installed()
    if spec in eps:
        return _import(eps[spec].value, spec, eps)
    if spec.endswith(".py"):
        path = (base_dir or Path.cwd()) / spec
        if not path.is_file():
            raise EngineError(f"plugin file '{spec}' not found (looked at {path})")
        name = f"engine_local_plugin_{path.stem}"
        mod_spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(mod_spec)
        sys.modules[name] = module
        try:
            mod_spec.loader.exec_module(module)
        except Exception as exc:  # a syntax error, a missing module: one line at its place
            sys.modules.pop(name, None)
            raise import_failure(spec, exc) from exc
        return module
    return _import(spec, spec, eps)


def _import(modname: str, spec: str, eps: dict) -> types.ModuleType:
    try:
        return importlib.import_module(modname)
    except ModuleNotFoundError as exc:
        if exc.name and modname.startswith(exc.name):
            known = ", ".join(sorted(eps)) or "none"
            raise EngineError(f"unknown plugin '{spec}' (installed: {known}; or give a module "
                              f"path or a .py file)") from None
        raise import_failure(spec, exc) from exc
    except Exception as exc:
        raise import_failure(spec, exc) from exc


class Plugins:
    """The pluggy manager plus error reporting that names the plugin and hook."""

    def __init__(self) -> None:
        self.pm = pluggy.PluginManager(PROJECT)
        self.pm.add_hookspecs(Hooks)

    def register(self, module: Any, name: str) -> None:
        """Add a plugin module; a hook mistake in it is an EngineError at its line."""
        if self.pm.get_plugin(name) is not None or self.pm.is_registered(module):
            return
        check_module(module, name, spec_arguments(Hooks), PROJECT)
        try:
            self.pm.register(module, name=name)
        except pluggy.PluginValidationError as exc:
            raise EngineError(f"plugin '{name}': {exc}") from None

    def names(self) -> list[str]:
        return [name for name, _ in self.pm.list_name_plugin()]

    def call(self, hook: str, **kwargs: Any) -> Any:
        """Call a hook; an exception inside a plugin becomes a PluginError that names it,
        the frame and the entity the hook was given (if one)."""
        with self.blaming(hook, kwargs.get("app"), kwargs.get("name") if "entity" in kwargs else None):
            return getattr(self.pm.hook, hook)(**kwargs)

    def register_components(self, registry: Any) -> None:
        """Call each plugin's `register_components` with the registry told who is calling,
        so a name registered twice names both plugins."""
        for impl in self.pm.hook.register_components.get_hookimpls():  # in registration order
            registry.current = impl.plugin_name
            with self.blaming("register_components"):
                impl.function(**{a: registry for a in impl.argnames})
        registry.current = "engine"

    def blaming(self, hook: str, app: Any = None, entity: str | None = None) -> Blaming:
        """A `with` block in which a plugin's exception becomes a PluginError that names
        the plugin, the hook and the line in the plugin, and with `app` the frame (and the
        entity, when given); engine errors pass through."""
        return Blaming(self, hook, app, entity)

    def _blame(self, hook: str, exc: Exception, where: str = "") -> Exception:
        impls = {impl.function.__code__: impl for impl in getattr(self.pm.hook, hook).get_hookimpls()}
        frames = []
        tb = exc.__traceback__
        while tb is not None:
            frames.append(tb)
            tb = tb.tb_next
        for i, f in enumerate(frames):
            impl = impls.get(f.tb_frame.f_code)
            if impl is None:
                continue
            file = f.tb_frame.f_code.co_filename
            line = f.tb_lineno
            for g in frames[i:]:
                if g.tb_frame.f_code.co_filename == file:
                    line = g.tb_lineno
            return PluginError(impl.plugin_name, hook, exc, short(file), line, where)
        return exc


STEP_HOOKS = ("fixed_update", "edit_pose")  # run inside a step, which makes frame app.frame + 1


class Blaming:
    """The context manager behind `Plugins.blaming` (a class: it guards every step)."""

    __slots__ = ("plugins", "hook", "app", "entity")

    def __init__(self, plugins: Plugins, hook: str, app: Any = None, entity: str | None = None) -> None:
        self.plugins, self.hook, self.app, self.entity = plugins, hook, app, entity

    def __enter__(self) -> Blaming:
        return self

    def __exit__(self, kind, exc, tb) -> bool:
        if exc is None or not isinstance(exc, Exception) or isinstance(exc, (EngineError, PluginError, StateError)):
            return False
        raise self.plugins._blame(self.hook, exc, self.where()) from exc

    def where(self) -> str:
        """` at frame N[, entity 'NAME']`: N counts steps as `--dump-state` and `--frames`
        do, so a step hook failing at frame 7 ran in the 7th step (`--frames 6` runs clean)."""
        if self.app is None:
            return ""
        frame = getattr(self.app, "frame", None)
        if not isinstance(frame, int):
            return ""
        text = f" at frame {frame + 1 if self.hook in STEP_HOOKS else frame}"
        return text if self.entity is None else f"{text}, entity '{self.entity}'"


def describe(plugins: Plugins) -> list[tuple[str, list[str]]]:
    """(plugin name, hooks it implements) for `engine plugins`."""
    out = []
    for name, plugin in plugins.pm.list_name_plugin():
        hooks = sorted(h.name for h in plugins.pm.get_hookcallers(plugin) or [])
        out.append((name, hooks))
    return out
