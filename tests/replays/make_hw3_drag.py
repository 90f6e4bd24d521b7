"""Writes tests/replays/hw3_drag.yaml: pick mode on, grab the target, drag it around in
reach, then far out of reach (the last stretch with SHIFT, along the floor), release,
and wait while the guy walks there and reaches. Screen points come from the scene's own
camera, so the replay grabs the target wherever hw3.yaml puts it.

    python tests/replays/make_hw3_drag.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from engine.components import Transform
from engine.core import camera as cm
from engine.run.app import App
from engine.run.input import Event, Recorder

ROOT = Path(__file__).resolve().parents[2]
W, H = 1280, 720


def screen(cam, p):
    clip = cm.projection_matrix(cam, W, H) @ cm.view_matrix(cam) @ np.append(p, 1.0)
    ndc = clip[:3] / clip[3]
    return (ndc[0] + 1) / 2 * W, (ndc[1] + 1) / 2 * H


def main() -> None:
    app = App.load(str(ROOT / "games/hw3.yaml"))
    cam = app.camera
    start = app.world.get(app.world.by_name("target"), Transform).position
    rec = Recorder("games/hw3.yaml", app.dt, (W, H))
    events = [Event(frame=10, type="key_press", key="SPACE"), Event(frame=11, type="key_release", key="SPACE")]
    x, y = screen(cam, start)
    events.append(Event(frame=20, type="mouse_press", x=round(x, 1), y=round(y, 1), button="left"))
    frame = 21
    # in reach: a small loop around the start, 8 px a frame
    for dx, dy in [(8, 0)] * 6 + [(0, 8)] * 5 + [(-8, 0)] * 8 + [(0, -8)] * 5:
        x, y = x + dx, y + dy
        events.append(Event(frame=frame, type="mouse_drag", x=x, y=y, dx=dx, dy=dy, buttons=["left"]))
        frame += 2
    # out of reach: far to the right, then along the floor (SHIFT) towards the camera
    for _ in range(30):
        x += 12
        events.append(Event(frame=frame, type="mouse_drag", x=x, y=y, dx=12, dy=0, buttons=["left"]))
        frame += 2
    for _ in range(20):
        y -= 6
        events.append(Event(frame=frame, type="mouse_drag", x=x, y=y, dx=0, dy=-6, buttons=["left"],
                            modifiers=["SHIFT"]))
        frame += 2
    events.append(Event(frame=frame, type="mouse_release", x=x, y=y, button="left"))
    # the camera stays frozen: this drag after the release must not orbit it either
    events.append(Event(frame=frame + 5, type="mouse_press", x=100.0, y=100.0, button="left"))
    events.append(Event(frame=frame + 6, type="mouse_drag", x=160.0, y=100.0, dx=60.0, dy=0.0, buttons=["left"]))
    events.append(Event(frame=frame + 7, type="mouse_release", x=160.0, y=100.0, button="left"))
    events.append(Event(frame=frame + 420, type="key_press", key="F2"))  # marks the end of the run
    for e in events:
        rec.add(e)
    rec.write(str(ROOT / "tests/replays/hw3_drag.yaml"))
    print(f"wrote tests/replays/hw3_drag.yaml: {len(events)} events, {frame + 421} frames")


if __name__ == "__main__":
    main()
