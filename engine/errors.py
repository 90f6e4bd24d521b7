"""The engine's one error type for bad input: it carries a file and line so the CLI can
print `error: FILE:LINE: what is wrong` and exit 2 with no traceback."""

from __future__ import annotations


class EngineError(Exception):
    """Bad input a user can fix: a broken scene, asset, replay or argument.

    >>> str(EngineError("scene: unknown key 'foo'", "games/a.yaml", 3))
    "games/a.yaml:3: scene: unknown key 'foo'"
    """

    def __init__(self, message: str, file: str | None = None, line: int | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line

    def __str__(self) -> str:
        where = self.file or "<input>"
        if self.line is not None:
            where = f"{where}:{self.line}"
        text = f"{where}: {self.message}"  # one line, whatever a file's bytes put into the message
        return text.replace("\r", "\\r").replace("\n", "\\n")


class PluginError(Exception):
    """A plugin raised inside a hook; the message names the plugin, the hook and `where`
    (` at frame 7`, `, entity 'box'`: what the hook was working on).

    >>> str(PluginError("boom.py", "fixed_update", RuntimeError("boom"), "boom.py", 5, " at frame 7"))
    "boom.py:5: plugin 'boom.py' raised RuntimeError in hook 'fixed_update' at frame 7: boom"
    """

    def __init__(self, plugin: str, hook: str, exc: BaseException, file: str, line: int, where: str = ""):
        self.plugin, self.hook, self.original = plugin, hook, exc
        self.file, self.line, self.where = file, line, where
        super().__init__(
            f"{file}:{line}: plugin '{plugin}' raised {type(exc).__name__} in hook "
            f"'{hook}'{where}: {exc}"
        )


class StateError(Exception):
    """The simulation's state went bad (NaN or infinity in a component field or a metric):
    one line naming the entity, field and frame; the CLI exits 1."""

    def __init__(self, message: str, file: str | None = None):
        super().__init__(message)
        self.message, self.file = message, file

    def __str__(self) -> str:
        return f"{self.file}: {self.message}" if self.file else self.message
