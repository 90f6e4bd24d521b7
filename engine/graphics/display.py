"""Is there a display to open a window on? Asked before pyglet is imported, because
pyglet must be told at import whether it runs headless. On Linux and the BSDs a display
is an X server that answers XOpenDisplay (DISPLAY set but unreachable counts as none);
macOS and Windows always have one."""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys


def has_display() -> bool:
    """True when a window can be opened here."""
    if sys.platform == "darwin" or os.name == "nt":
        return True
    name = os.environ.get("DISPLAY", "")
    if not name:
        return False  # pyglet's windows are X11 (Wayland desktops set DISPLAY for XWayland)
    path = ctypes.util.find_library("X11")
    if path is None:
        return False
    try:
        x11 = ctypes.CDLL(path)
    except OSError:
        return False
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = x11.XOpenDisplay(name.encode())
    if not handle:
        return False
    x11.XCloseDisplay(handle)
    return True
