"""The character keys, a plugin the engine ships but does not load by itself (a scene
names it in `plugins:`, `engine view` uses it): for every character in
the scene, SPACE cycles the seed's render modes (skin, bones only, transparent skin with
bones), 1-9 switch to that clip with a cross-fade, P pauses, + / - change the playback
speed (x1.25 per press, 1/8 to 8), K switches between linear blend and dual-quaternion
skinning; the dump adds each character's clip, time, speed, pause, render and skinning."""

from __future__ import annotations

from engine.animation.character import RENDER_MODES, Character
from engine.animation.playback import switch
from engine.plugins import hookimpl

SPEED_STEP = 1.25
SPEED_RANGE = (0.125, 8.0)


@hookimpl
def input_event(app, event):
    if event.type != "key_press":
        return None
    key = event.key
    handled = False
    for _, ch in app.world.query(Character):
        pb = ch.playback
        if key == "SPACE":
            ch.render = RENDER_MODES[(RENDER_MODES.index(ch.render) + 1) % len(RENDER_MODES)]
        elif key.isdigit() and key != "0" and int(key) <= len(ch.compiled):
            switch(pb, int(key) - 1, ch.fade)
            ch.clip = str(pb.clip)
        elif key == "P":
            pb.paused = not pb.paused
        elif key == "K":
            ch.skinning = "dqs" if ch.skinning == "linear" else "linear"
        elif key in ("PLUS", "EQUAL", "NUM_ADD"):
            pb.speed = min(SPEED_RANGE[1], pb.speed * SPEED_STEP)
        elif key in ("MINUS", "NUM_SUBTRACT"):
            pb.speed = max(SPEED_RANGE[0], pb.speed / SPEED_STEP)
        else:
            continue
        handled = True
    return True if handled else None


@hookimpl
def dump_entity(app, entity, name):
    ch = app.world.try_get(entity, Character)
    if ch is None:
        return None
    pb = ch.playback
    return {"clip": ch.asset.clips[pb.clip].name if ch.compiled else None, "clip_time": pb.time,
            "speed": pb.speed, "paused": pb.paused, "render": ch.render,
            "skinning": ch.skinning}
