"""Camera controls as in the seed: W/A/S/D move the target, left-drag orbits the camera
around its target, right-drag and the scroll wheel zoom. A frozen camera ignores them."""

import math

from engine.core import camera as cam_math
from engine.plugins import hookimpl
from engine.schedule import step

# Drags are measured in window heights, so a replay means the same at any window size.
ORBIT_PER_HEIGHT = math.pi  # a drag across the whole window height turns 180 degrees
ZOOM_PER_HEIGHT = 3.0       # ... and zooms by e^3
ZOOM_PER_NOTCH = 0.9


@hookimpl
def input_event(app, event):
    cam = app.camera
    if cam is None or cam.frozen:
        return None
    if event.type == "mouse_drag":
        h = max(app.input.height, 1)
        if "left" in event.buttons:
            cam_math.orbit(cam, -event.dx / h * ORBIT_PER_HEIGHT, -event.dy / h * ORBIT_PER_HEIGHT)
        elif "right" in event.buttons:
            cam_math.zoom(cam, math.exp(-event.dy / h * ZOOM_PER_HEIGHT))
    elif event.type == "mouse_scroll":
        cam_math.zoom(cam, ZOOM_PER_NOTCH ** event.scroll_y)
    return None


@step("input")
def move_camera(app, dt):
    """W/A/S/D move the camera's target (held keys, each fixed step)."""
    cam = app.camera
    if cam is None or cam.frozen:
        return
    keys = app.input.keys
    forward = ("W" in keys) - ("S" in keys)
    right = ("D" in keys) - ("A" in keys)
    if forward or right:
        step = cam.move_speed * dt
        cam_math.move_target(cam, forward * step, right * step)
