"""Plugin mistakes caught when a plugin is loaded, each as one EngineError naming the
plugin's file and line: a hook implementation no hook specification has (with the
closest hook name suggested), arguments a hook does not pass, a function named like a
hook but not marked `@hookimpl`, and a module that fails to import."""

from __future__ import annotations

import difflib
import inspect
import types
from functools import cache
from pathlib import Path

from engine.errors import EngineError


@cache
def spec_arguments(hooks: type) -> dict[str, tuple[str, ...]]:
    """Hook name -> the argument names it passes, from the specification class (read once:
    every plugin of every App.load is checked against it). Treat the result as read-only."""
    out = {}
    for name, fn in vars(hooks).items():
        if callable(fn) and not name.startswith("_"):
            out[name] = tuple(p for p in inspect.signature(fn).parameters if p != "self")
    return out


def short(file: str) -> str:
    """A path relative to the working folder where it lies inside it (for error lines)."""
    try:
        return str(Path(file).resolve().relative_to(Path.cwd()))
    except ValueError:
        return file


def _where(fn) -> tuple[str, int | None]:
    """The file and the line of the function's `def` (past any decorators above it)."""
    code = getattr(inspect.unwrap(fn), "__code__", None)
    if code is None:
        return "<plugin>", None
    line = code.co_firstlineno
    try:
        source, start = inspect.getsourcelines(inspect.unwrap(fn))
    except (OSError, TypeError):
        return short(code.co_filename), line
    for offset, text in enumerate(source):
        if text.lstrip().startswith(("def ", "async def ")):
            return short(code.co_filename), start + offset
    return short(code.co_filename), line


def check_module(module: types.ModuleType, name: str, specs: dict[str, tuple[str, ...]],
                 project: str) -> None:
    """Raise an EngineError for the first hook mistake in `module`."""
    marker = project + "_impl"
    for attr, fn in vars(module).items():
        if not callable(fn) or isinstance(fn, type):
            continue
        opts = getattr(fn, marker, None)
        if opts is None:
            if attr in specs and inspect.isfunction(fn) and fn.__module__ == module.__name__:
                file, line = _where(fn)
                raise EngineError(f"plugin '{name}': '{attr}' is named like a hook but is not marked "
                                  f"@hookimpl, so it would never run", file, line)
            continue
        hook = (opts or {}).get("specname") or attr
        if hook not in specs:  # _where reads the source: only once something is wrong
            close = difflib.get_close_matches(hook, list(specs), n=1, cutoff=0.5)
            hint = f"did you mean '{close[0]}'?" if close else f"hooks: {', '.join(specs)}"
            raise EngineError(f"plugin '{name}': hook implementation '{hook}' matches no hook ({hint})",
                              *_where(fn))
        params = [p for p in inspect.signature(fn).parameters]
        extra = [p for p in params if p not in specs[hook]]
        if extra:
            raise EngineError(f"plugin '{name}': hook '{hook}' takes '{extra[0]}', which the hook does not "
                              f"pass (it passes: {', '.join(specs[hook]) or 'nothing'})", *_where(fn))


def import_failure(spec: str, exc: BaseException) -> EngineError:
    """The one-line error for a plugin that failed to import, at the line that failed."""
    if isinstance(exc, SyntaxError) and exc.filename:
        err = EngineError(f"plugin '{spec}' cannot be imported: SyntaxError: {exc.msg}",
                          short(exc.filename), exc.lineno)
    else:
        file, line = None, None
        tb = exc.__traceback__
        while tb is not None:
            if not tb.tb_frame.f_code.co_filename.startswith("<"):
                file, line = tb.tb_frame.f_code.co_filename, tb.tb_lineno
            tb = tb.tb_next
        err = EngineError(f"plugin '{spec}' cannot be imported: {type(exc).__name__}: {exc}",
                          short(file) if file else None, line)
    err.__cause__ = exc
    return err
