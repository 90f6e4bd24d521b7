"""GLSL programs loaded from the `shaders/` folder of the project (NAME.vert + NAME.frag)."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from engine.errors import EngineError

SHADER_DIR = Path(__file__).resolve().parents[2] / "shaders"


@cache
def program(name: str, frag: str | None = None, defines: tuple[str, ...] = ()):
    """Compile and link `shaders/NAME.vert` and `shaders/FRAG.frag` (FRAG defaults to
    NAME) once per process (the engine uses one GL context)."""
    from pyglet.graphics.shader import Shader, ShaderException, ShaderProgram

    sources = []
    for stem, ext, kind in ((name, "vert", "vertex"), (frag or name, "frag", "fragment")):
        path = SHADER_DIR / f"{stem}.{ext}"
        try:
            text = path.read_text()
        except OSError:
            raise EngineError(f"shader not found: {path}") from None
        if defines:
            head, _, body = text.partition("\n")
            text = head + "\n" + "".join(f"#define {d}\n" for d in defines) + body
        sources.append((text, kind, path))
    try:
        shaders = [Shader(text, kind) for text, kind, _ in sources]
        return ShaderProgram(*shaders)
    except ShaderException as exc:
        first = str(exc).strip().splitlines()
        raise EngineError(f"shader '{name}' failed to build: {' '.join(first[:3])}",
                          str(SHADER_DIR / name)) from None
