"""App: builds the world from a scene, owns the plugins, and runs fixed steps.

    app = App.load("games/empty.yaml")
    app.step()             # one fixed step of app.dt
    app.world, app.camera  # the ObjectManager and the camera component
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from engine import plugins as plugin_mod
from engine.components import Camera
from engine.core.objects import Registry, World
from engine.core.resources import Resources
from engine.core.system import Counters, log
from engine.errors import EngineError
from engine.plugins import Plugins
from engine.run.input import Event, InputState, Recorder, Replay
from engine.scene import load as scene_mod
from engine.schedule import Schedule


class App:
    """The running engine: world, input, camera, settings, plugin sections and clock."""

    def __init__(self, scene: scene_mod.Scene, plugins: Plugins, registry: Registry):
        import numpy as np

        self.scene = scene
        self.plugins = plugins
        self.registry = registry
        self.settings = scene.settings
        self.sections: dict[str, Any] = scene.sections
        self.dt: float = scene.settings.dt
        self.frame = 0
        self.world = World()
        self.input = InputState(width=int(self.settings.window[0]),
                                height=int(self.settings.window[1]))
        self.rng = np.random.default_rng(self.settings.seed)
        self.resources = Resources()
        self.counters = Counters()
        self.recorder: Recorder | None = None
        self.renderer = None
        self.camera_entity = -1
        self.camera: Camera | None = None
        self.state_check = None
        self.check_steps = False
        self.schedule = Schedule(plugins)

    @property
    def time(self) -> float:
        """Simulated seconds since the start: frame * dt, exact, never a wall clock."""
        return self.frame * self.dt

    @classmethod
    def load(cls, path: str, overrides: list[str] = (), dt: float | None = None) -> App:
        """Parse and check the scene, load its plugins, build the world, run scene_loaded."""
        data, lines = scene_mod.parse(path, list(overrides))
        return cls.from_data(path, data, lines, dt)

    @classmethod
    def from_data(cls, path: str, data: dict, lines, dt: float | None = None) -> App:
        """Build from already parsed scene data (`engine view` makes its scene this way)."""
        if dt is not None:
            data.setdefault("settings", {})
            if not isinstance(data["settings"], dict):
                raise lines.error(("settings",), "settings: expected a mapping")
            data["settings"]["dt"] = dt
        plugins = Plugins()
        for module, name in zip(plugin_mod.BUILTINS, plugin_mod.BUILTIN_NAMES, strict=True):
            plugins.register(plugin_mod.load_module(module), name)
        base = Path(path).resolve().parent
        for i, spec in enumerate(data.get("plugins", [])):
            try:
                module = plugin_mod.load_module(spec, base)
            except EngineError as exc:
                if exc.file is not None:  # the plugin's own file and line (an import failure)
                    raise
                raise lines.error(("plugins", i), exc.message) from None
            plugins.register(module, spec)
        registry = Registry()
        plugins.register_components(registry)
        scene = scene_mod.check(path, data, lines, registry)
        app = cls(scene, plugins, registry)
        app._build_world()
        plugins.call("scene_loaded", app=app)
        from engine.run.state_check import StateCheck

        app.state_check = StateCheck(registry, plugins, set(plugin_mod.BUILTIN_NAMES))
        app.state_check(app, "after scene_loaded")
        app.check_steps = app.state_check.active
        return app

    def _build_world(self) -> None:
        for spec in self.scene.entities:
            self.world.create(spec.name, *spec.components.values())
        for entity, cam in self.world.query(Camera):
            self.camera_entity, self.camera = entity, cam
            break
        else:
            self.camera = Camera()
            name = "camera" if self.world.find("camera") is None else None
            self.camera_entity = self.world.create(name, self.camera)

    def field(self, entity: int, *keys) -> tuple:
        """The scene path of an entity's component field, for error lines:
        `raise app.scene.lines.error(app.field(e, "reach", "chain"), "...")`."""
        name = self.world.name_of(entity)
        return ("entities", name if name is not None else entity, *keys)

    def deliver(self, event: Event) -> None:
        """Apply one input event: input state, then plugins (last registered first)."""
        event.frame = self.frame
        self.input.apply(event)
        if self.recorder is not None:
            self.recorder.add(event)
        self.plugins.call("input_event", app=self, event=event)

    def step(self) -> None:
        """One fixed step of dt for every plugin, then the frame counter moves on."""
        t0 = time.perf_counter()
        self.schedule.run(self, self.dt)
        self.frame += 1
        if self.check_steps:  # NaN caught at the step it appears (engine/run/state_check.py)
            self.state_check(self)
        self.counters.update_ms = (time.perf_counter() - t0) * 1e3
        self.counters.frame = self.frame

    def shutdown(self) -> None:
        try:
            self.plugins.call("shutdown", app=self)
        except Exception as exc:  # shutting down must not hide the first error
            log.warning("during shutdown: %s", exc)


class ReplayFeed:
    """Hands out a replay's events frame by frame, scaled to the window size."""

    def __init__(self, replay: Replay, width: int, height: int):
        sx = float(width / replay.window[0])
        sy = float(height / replay.window[1])
        self.events = [e.scaled(sx, sy) for e in replay.events]
        self.index = 0

    def apply(self, app: App, deliver=None) -> None:
        """Deliver the events due before the app's next step (through `deliver`, default
        app.deliver)."""
        for e in self.due(app.frame):
            (deliver or app.deliver)(e)

    def due(self, frame: int) -> list[Event]:
        out = []
        while self.index < len(self.events) and self.events[self.index].frame <= frame:
            out.append(self.events[self.index])
            self.index += 1
        return out


def replay_feed(app: App, path: str, scene: str, shown: str | None = None) -> tuple[Replay, ReplayFeed]:
    """A replay file read and checked against the app's scene (errors name `shown`, else
    `path`), and its feed at the scene's window size: what plot, export, scene tests and
    batch jobs do with a replay before running."""
    from engine.run.input import check_replay, load_replay

    replay = load_replay(path)
    check_replay(replay, shown or path, scene, app.dt)
    return replay, ReplayFeed(replay, int(app.settings.window[0]), int(app.settings.window[1]))
