"""Input: events, the input state plugins read, and the replay recorder and reader.

Window coordinates are pixels with the origin at the bottom left (pyglet's). A replay
stores the window size it was recorded at; events are scaled to the size it is played at.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from engine.core.schema import build
from engine.errors import EngineError

EVENT_FIELDS = {
    "key_press": ("key",),
    "key_release": ("key",),
    "mouse_press": ("x", "y", "button"),
    "mouse_release": ("x", "y", "button"),
    "mouse_drag": ("x", "y", "dx", "dy", "buttons"),
    "mouse_motion": ("x", "y"),
    "mouse_scroll": ("x", "y", "scroll_y"),
    "resize": ("width", "height"),
}
BUTTONS = ("left", "right", "middle")


@dataclass
class Event:
    """One input event, applied before the fixed step numbered `frame`."""

    frame: int
    type: str
    key: str | None = None
    x: float | None = None
    y: float | None = None
    dx: float | None = None
    dy: float | None = None
    button: str | None = None
    buttons: list[str] | None = None
    scroll_y: float | None = None
    width: int | None = None
    height: int | None = None
    modifiers: list[str] | None = None

    def __post_init__(self) -> None:
        if self.frame < 0:
            raise ValueError("frame must be 0 or more")
        if self.type not in EVENT_FIELDS:
            raise ValueError(f"unknown event type '{self.type}' (known: {', '.join(EVENT_FIELDS)})")
        for name in EVENT_FIELDS[self.type]:
            if getattr(self, name) is None:
                raise ValueError(f"a {self.type} event needs '{name}'")
        for b in ([self.button] if self.button else []) + (self.buttons or []):
            if b not in BUTTONS:
                raise ValueError(f"unknown mouse button '{b}' (known: {', '.join(BUTTONS)})")

    def to_yaml_dict(self) -> dict:
        """Plain values only (numbers as Python floats), Nones left out."""
        out = {}
        for k, v in asdict(self).items():
            if v is None:
                continue
            out[k] = float(v) if k in ("x", "y", "dx", "dy", "scroll_y") else v
        return out

    def scaled(self, sx: float, sy: float) -> Event:
        """The same event for a window scaled by (sx, sy)."""
        e = Event(**asdict(self))
        for name, s in (("x", sx), ("dx", sx), ("y", sy), ("dy", sy)):
            v = getattr(e, name)
            if v is not None:
                setattr(e, name, v * s)
        return e


@dataclass
class InputState:
    """What is held down now and where the mouse is; updated before each fixed step."""

    keys: set[str] = field(default_factory=set)
    buttons: set[str] = field(default_factory=set)
    modifiers: set[str] = field(default_factory=set)
    mouse: tuple[float, float] = (0.0, 0.0)
    width: int = 1280
    height: int = 720

    def apply(self, e: Event) -> None:
        if e.modifiers is not None:
            self.modifiers = set(e.modifiers)
        if e.type == "key_press":
            self.keys.add(e.key)
        elif e.type == "key_release":
            self.keys.discard(e.key)
        elif e.type == "mouse_press":
            self.buttons.add(e.button)
        elif e.type == "mouse_release":
            self.buttons.discard(e.button)
        elif e.type == "resize":
            self.width, self.height = int(e.width), int(e.height)
        if e.x is not None:
            self.mouse = (e.x, e.y)

    def shift(self) -> bool:
        return "SHIFT" in self.modifiers


@dataclass
class Replay:
    """A recorded session: the scene, dt, window size and events in frame order."""

    scene: str
    dt: float
    window: tuple[float, float]
    events: list[Event] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.events.sort(key=lambda e: e.frame)


def load_replay(path: str) -> Replay:
    """Read and check a replay file (format in docs/design.md)."""
    from engine.scene import yaml_lines

    data, lines = yaml_lines.load_file(path, "replay")
    if not isinstance(data, dict):
        raise EngineError("replay: expected a mapping with scene, dt, window and events", path, 1)
    replay = build(Replay, data, (), lines)
    if not all(w >= 1 for w in replay.window):  # the events scale by window sizes
        raise lines.error(("window",), "window: expected [width, height] in pixels, each 1 or more, "
                          f"got [{', '.join(f'{float(w):g}' for w in replay.window)}]")
    from engine.keys import check_key

    for i, raw in enumerate(data.get("events") or []):  # a misspelt key would never match
        if isinstance(raw, dict) and raw.get("key") is not None:
            try:
                check_key(raw["key"])
            except ValueError as exc:
                raise lines.error(("events", i, "key"), f"events.{i}.{exc}") from None
    return replay


def check_replay(replay: Replay, path: str, scene_path: str, dt: float) -> None:
    """A replay made for another scene or dt means something else: refuse it."""
    if Path(replay.scene).resolve() != Path(scene_path).resolve() and Path(
        replay.scene
    ).name != Path(scene_path).name:
        raise EngineError(f"replay was recorded for scene '{replay.scene}', not '{scene_path}'",
                          path, 1)
    if not math.isclose(replay.dt, dt, rel_tol=1e-9, abs_tol=0.0):
        raise EngineError(f"replay was recorded with dt={replay.dt!r}, but the run uses "
                          f"dt={dt!r} (pass --dt {replay.dt!r})", path, 1)


class Recorder:
    """Collects events with their frame numbers and writes a replay file."""

    def __init__(self, scene: str, dt: float, window: tuple[int, int]):
        self.replay = Replay(scene=scene, dt=dt, window=window, events=[])

    def add(self, event: Event) -> None:
        self.replay.events.append(event)

    def write(self, path: str) -> None:
        import yaml

        r = self.replay
        text = yaml.safe_dump({"scene": r.scene, "dt": r.dt}, sort_keys=False)
        text += f"window: [{int(r.window[0])}, {int(r.window[1])}]\n"
        text += "events:\n" if r.events else "events: []\n"
        for e in r.events:
            text += "  - " + yaml.safe_dump(e.to_yaml_dict(), default_flow_style=True,
                                            sort_keys=False, width=1000)
        from engine.core.output import write_atomic

        write_atomic(path, text.encode())

