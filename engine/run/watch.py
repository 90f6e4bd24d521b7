"""`engine run SCENE --watch`: hot reload. Before each fixed step the watcher looks at the
modification stamps of the scene file, its plugins' modules and the shaders:

- an edited scene file builds the world again (the camera's view is kept);
- an edited plugin module is imported again and the world rebuilt;
- an edited shader is compiled again; one that fails keeps its last good program.

A broken edit never ends the run: its error is shown as one `error: FILE:LINE: ...` line,
the last good world (or program) goes on, and the next good save recovers. A step or
frame that raises pauses the simulation the same way until the next save.

    watcher = Watcher(app, load=lambda: App.load("games/hw4.yaml"))
    watcher.step(app.step)        # polls, then steps unless paused by an error
"""

from __future__ import annotations

import importlib
import os
import sys
import traceback
from collections.abc import Callable
from pathlib import Path

from engine.core.plugin_checks import short as _short
from engine.errors import EngineError, PluginError

CAMERA_VIEW = ("target", "distance", "yaw", "pitch")  # what a reload keeps of the camera


class Watcher:
    """Polls the files a running App came from and reloads what changed, in place."""

    def __init__(self, app, load: Callable[[], object]):
        self.app = app
        self.load = load
        self.paused = False  # a step raised: no more steps until a reload succeeds
        self.reloads = 0
        self._shown: set[str] = set()
        self._kinds = self._files()
        self._stamps = {p: _stamp(p) for p in self._kinds}

    # -- what is watched --------------------------------------------------------------
    def _files(self) -> dict[str, str]:
        from engine.graphics.shaders import SHADER_DIR

        files = {str(Path(self.app.scene.path).resolve()): "scene"}
        for spec in self.app.scene.plugins:
            module = self.app.plugins.pm.get_plugin(spec)
            path = getattr(module, "__file__", None)
            if path:
                files[str(Path(path).resolve())] = "plugin"
        for path in sorted(SHADER_DIR.glob("*.vert")) + sorted(SHADER_DIR.glob("*.frag")):
            files[str(path)] = "shader"
        return files

    def poll(self) -> bool:
        """Reload what changed since the last poll; True if anything was reloaded."""
        stamps = {p: _stamp(p) for p in self._kinds}
        changed = {p for p, s in stamps.items() if s != self._stamps.get(p)}
        self._stamps = stamps
        if not changed:
            return False
        kinds = {self._kinds[p] for p in changed}
        done = False
        if "plugin" in kinds and not self._reimport([p for p in changed if self._kinds[p] == "plugin"]):
            return False
        if kinds & {"scene", "plugin"}:
            done = self._reload()
        if "shader" in kinds:
            done = self._shaders() or done
        return done

    # -- reloading --------------------------------------------------------------------
    def _reimport(self, paths: list[str]) -> bool:
        """Import the changed plugin modules again (a .py file plugin is re-run by the
        scene load itself)."""
        for module in list(sys.modules.values()):
            file = getattr(module, "__file__", None)
            if not file or str(Path(file).resolve()) not in paths:
                continue
            if module.__name__.startswith("engine_local_plugin_"):
                continue
            try:
                importlib.reload(module)
            except Exception as exc:
                self.show(exc)
                return False
        return True

    def _reload(self) -> bool:
        try:
            new = self.load()
        except Exception as exc:
            self.show(exc)
            return False
        _swap(self.app, new)
        self._kinds = self._files()
        self._stamps = {p: _stamp(p) for p in self._kinds}
        self.paused = False
        self._shown.clear()
        self.reloads += 1
        if self.app.renderer is not None:
            self._new_renderer()
            self._caption(self.app.settings.title)
        print(f"watch: reloaded {self.app.scene.path}", file=sys.stderr)
        return True

    def _shaders(self) -> bool:
        if self.app.renderer is None:  # nothing built yet: the first frame reads the files
            return False
        from engine.graphics.shaders import rebuild

        errors = rebuild()
        for exc in errors:
            self.show(exc)
        self._new_renderer()
        if not errors:
            self._shown.clear()
            self._caption(self.app.settings.title)
            print("watch: shaders rebuilt", file=sys.stderr)
        return not errors

    def _new_renderer(self) -> None:
        """A renderer for the current settings and programs, in the same GL target."""
        from engine.graphics.renderer import Renderer

        old = self.app.renderer
        self.app.renderer = Renderer(old.window, self.app.settings)
        self.app.renderer.show_overlay = old.show_overlay

    # -- running ----------------------------------------------------------------------
    def step(self, fn: Callable[[], None]) -> None:
        """Poll the files, then run one step unless an error paused the world."""
        self.poll()
        if self.paused:
            return
        try:
            fn()
        except Exception as exc:
            self.paused = True
            self.show(exc, "(paused until the next save)")

    def frame(self, fn: Callable[[], None]) -> None:
        """Draw one frame; an error is shown (once) instead of ending the run."""
        try:
            fn()
        except Exception as exc:
            self.show(exc)

    def show(self, exc: BaseException, note: str = "") -> None:
        """One `error: ...` line on stderr, each distinct one once until the next reload."""
        line = f"error: {describe(exc)}" + (f" {note}" if note else "")
        if line not in self._shown:
            self._shown.add(line)
            print(line, file=sys.stderr)
            self._caption(line)

    def _caption(self, text: str) -> None:
        """In a window, the title bar shows the error too (and the title again once fixed)."""
        window = getattr(self.app.renderer, "window", None)
        if hasattr(window, "set_caption"):
            window.set_caption(text[:300])


def describe(exc: BaseException) -> str:
    """An exception as `FILE:LINE: what` in one line."""
    if isinstance(exc, EngineError | PluginError):
        return " ".join(str(exc).split())
    if isinstance(exc, SyntaxError):
        return f"{_short(exc.filename or '<input>')}:{exc.lineno}: SyntaxError: {exc.msg}"
    frames = traceback.extract_tb(exc.__traceback__)
    where = f"{_short(frames[-1].filename)}:{frames[-1].lineno}: " if frames else ""
    return " ".join(f"{where}{type(exc).__name__}: {exc}".split())


def _swap(app, new) -> None:
    """Put `new`'s world, plugins and settings into the running `app`, keeping its
    renderer, recorder and camera view; the old world's plugins are shut down."""
    view = {k: getattr(app.camera, k) for k in CAMERA_VIEW} if app.camera is not None else {}
    keep = {"renderer": app.renderer, "recorder": app.recorder}
    new.settings.window[:] = app.settings.window  # the window (or --size) stays as it is
    new.input.width, new.input.height = app.input.width, app.input.height
    app.shutdown()
    vars(app).update(vars(new))
    vars(app).update(keep)
    if app.camera is not None:
        for k, v in view.items():
            setattr(app.camera, k, v)


def _stamp(path: str) -> tuple | None:
    try:
        st = os.stat(path)
    except OSError:
        return None  # gone for now (an editor mid-save): a change, recovered on its return
    return st.st_mtime_ns, st.st_size, st.st_ino

