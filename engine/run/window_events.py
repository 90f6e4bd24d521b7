"""Turns pyglet window events into engine input events (queued for the next fixed step)."""

from __future__ import annotations

from pyglet.window import key, mouse

from engine.run.input import Event

_BUTTONS = {mouse.LEFT: "left", mouse.RIGHT: "right", mouse.MIDDLE: "middle"}


def key_name(symbol: int) -> str:
    """pyglet's symbol name without its digit prefix: 'SPACE', 'W', '1', 'F1'."""
    return key.symbol_string(symbol).lstrip("_")


def modifier_names(modifiers: int) -> list[str]:
    text = key.modifiers_string(modifiers)
    return [m.removeprefix("MOD_") for m in text.split("|") if m]


def button_names(buttons: int) -> list[str]:
    return [name for bit, name in _BUTTONS.items() if buttons & bit]


def attach(window, queue: list[Event], live: bool = True) -> None:
    """Queue the window's input events; with `live` False (a replay), only resizes."""

    def push(**kw) -> None:
        queue.append(Event(frame=0, **kw))

    @window.event
    def on_resize(width, height):
        push(type="resize", width=int(width), height=int(height))

    if not live:
        return

    @window.event
    def on_key_press(symbol, modifiers):
        push(type="key_press", key=key_name(symbol), modifiers=modifier_names(modifiers))

    @window.event
    def on_key_release(symbol, modifiers):
        push(type="key_release", key=key_name(symbol), modifiers=modifier_names(modifiers))

    @window.event
    def on_mouse_press(x, y, button, modifiers):
        push(type="mouse_press", x=float(x), y=float(y), button=_BUTTONS.get(button, "left"),
             modifiers=modifier_names(modifiers))

    @window.event
    def on_mouse_release(x, y, button, modifiers):
        push(type="mouse_release", x=float(x), y=float(y), button=_BUTTONS.get(button, "left"),
             modifiers=modifier_names(modifiers))

    @window.event
    def on_mouse_drag(x, y, dx, dy, buttons, modifiers):
        push(type="mouse_drag", x=float(x), y=float(y), dx=float(dx), dy=float(dy),
             buttons=button_names(buttons), modifiers=modifier_names(modifiers))

    @window.event
    def on_mouse_scroll(x, y, scroll_x, scroll_y):
        push(type="mouse_scroll", x=float(x), y=float(y), scroll_y=float(scroll_y))
