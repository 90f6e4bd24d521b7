"""Opening the GL context: a pyglet window, or an offscreen EGL surface with --headless."""

from __future__ import annotations

import os

from engine.errors import EngineError


def open_window(width: int, height: int, title: str, headless: bool, visible: bool = True,
                samples: int = 4):
    """A pyglet window with a 3.3+ core context and `samples`x multisampling where the
    driver has it; a clear error when no display exists."""
    import pyglet

    if headless:
        pyglet.options.headless = True
    elif not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY") and \
            os.name == "posix" and not _is_mac():
        raise EngineError("no display to open a window on (DISPLAY is not set); "
                          "add --headless to render offscreen, or --no-render to skip OpenGL")
    pyglet.options.shadow_window = False
    pyglet.options.vsync = not headless
    import pyglet.window

    kwargs = dict(width=width, height=height, caption=title, resizable=not headless,
                  visible=visible and not headless)
    last = None
    for n in dict.fromkeys((samples, 0)):
        try:
            cfg = pyglet.gl.Config(double_buffer=True, depth_size=24, stencil_size=8, major_version=3,
                                   minor_version=3, forward_compatible=True,
                                   sample_buffers=1 if n else 0, samples=n)
            return pyglet.window.Window(config=cfg, **kwargs)
        except (pyglet.window.NoSuchConfigException, pyglet.gl.ContextException) as exc:
            last = exc
    try:
        return pyglet.window.Window(**kwargs)
    except Exception as exc:  # no usable GL at all
        raise EngineError(f"cannot open an OpenGL context ({last or exc}); try --no-render") \
            from None


def _is_mac() -> bool:
    import sys

    return sys.platform == "darwin"
