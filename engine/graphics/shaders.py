"""GLSL programs loaded from the `shaders/` folder of the project (NAME.vert + NAME.frag).

Programs are built once per process (the engine uses one GL context); `rebuild()` builds
them again after a shader file changed (`engine run --watch`), keeping the last good
build of any that fails."""

from __future__ import annotations

import re
from pathlib import Path

from engine.errors import EngineError

SHADER_DIR = Path(__file__).resolve().parents[2] / "shaders"
_programs: dict[tuple, object] = {}
_GLSL_LINE = re.compile(r"^\s*\d+:(\d+)\(\d+\):\s*(.*)$")


def program(name: str, frag: str | None = None, defines: tuple[str, ...] = ()):
    """Compile and link `shaders/NAME.vert` and `shaders/FRAG.frag` (FRAG defaults to
    NAME) once per process."""
    key = (name, frag, tuple(defines))
    if key not in _programs:
        _programs[key] = build(*key)
    return _programs[key]


def rebuild() -> list[EngineError]:
    """Build every program made so far again from its files; one that fails keeps its
    last good build. The errors, one a failing program."""
    errors = []
    for key in list(_programs):
        try:
            _programs[key] = build(*key)
        except EngineError as exc:
            errors.append(exc)
    return errors


def build(name: str, frag: str | None = None, defines: tuple[str, ...] = ()):
    """A new program from the files (uncached); a compile error names the file and line."""
    from pyglet.graphics.shader import Shader, ShaderException, ShaderProgram

    shaders = []
    for stem, ext, kind in ((name, "vert", "vertex"), (frag or name, "frag", "fragment")):
        path = SHADER_DIR / f"{stem}.{ext}"
        text, shift = source(path, kind, defines)
        try:
            shaders.append(Shader(text, kind))
        except ShaderException as exc:
            raise _compile_error(str(exc), path, shift) from None
    try:
        return ShaderProgram(*shaders)
    except ShaderException as exc:
        first = [ln.strip() for ln in str(exc).strip().splitlines() if ln.strip()]
        raise EngineError(f"shader '{name}' failed to link: {' '.join(first[-2:])}",
                          str(SHADER_DIR / name)) from None


def source(path: Path, kind: str, defines: tuple[str, ...] = ()) -> tuple[str, int]:
    """A shader file's text with `#define`s after its `#version` line (and, for a vertex
    shader built with MORPH, shaders/morph.glsl), and how many lines were inserted."""
    try:
        text = path.read_text()
    except OSError:
        raise EngineError(f"shader not found: {path}") from None
    if not defines:
        return text, 0
    head, _, body = text.partition("\n")
    extra = "".join(f"#define {d}\n" for d in defines)
    if kind == "vertex" and "MORPH" in defines:  # the morph-target snippet, before the inputs
        extra += (SHADER_DIR / "morph.glsl").read_text()
    return head + "\n" + extra + body, extra.count("\n")


def _compile_error(text: str, path: Path, shift: int) -> EngineError:
    """The driver's first `0:LINE(COL): error: ...` line as `FILE:LINE: error ...`."""
    for ln in text.splitlines():
        m = _GLSL_LINE.match(ln)
        if m:
            line = int(m.group(1))
            return EngineError(m.group(2), str(path), line - shift if line > shift + 1 else line)
    lines = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.startswith("0")]
    return EngineError(f"shader failed to compile: {lines[-1] if lines else 'no message'}", str(path))
