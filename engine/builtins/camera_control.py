"""Camera controls as in the seed: W/A/S/D move the target, left-drag orbits the camera
around its target, right-drag and the scroll wheel zoom. A frozen camera ignores them."""

import math

from engine import camera as cam_math
from engine.plugins import hookimpl

ORBIT_PER_PIXEL = 0.008
ZOOM_PER_PIXEL = 0.01
ZOOM_PER_NOTCH = 0.9


@hookimpl
def input_event(app, event):
    cam = app.camera
    if cam is None or cam.frozen:
        return None
    if event.type == "mouse_drag":
        if "left" in event.buttons:
            cam_math.orbit(cam, -event.dx * ORBIT_PER_PIXEL, -event.dy * ORBIT_PER_PIXEL)
        elif "right" in event.buttons:
            cam_math.zoom(cam, math.exp(-event.dy * ZOOM_PER_PIXEL))
    elif event.type == "mouse_scroll":
        cam_math.zoom(cam, ZOOM_PER_NOTCH ** event.scroll_y)
    return None


@hookimpl
def fixed_update(app, dt):
    cam = app.camera
    if cam is None or cam.frozen:
        return
    keys = app.input.keys
    forward = ("W" in keys) - ("S" in keys)
    right = ("D" in keys) - ("A" in keys)
    if forward or right:
        step = cam.move_speed * dt
        cam_math.move_target(cam, forward * step, right * step)
