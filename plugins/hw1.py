"""hw1: skeletal animation. The engine's character keys (engine/builtins/character_keys.py):
SPACE cycles the seed's render modes (skin, bones only, transparent skin with bones), 1-9
switch to that clip with a cross-fade, P pauses, + / - change the playback speed (x1.25
per press, 1/8 to 8), K switches between linear blend and dual-quaternion skinning."""

from __future__ import annotations

from engine.builtins.character_keys import dump_entity, input_event

__all__ = ["dump_entity", "input_event"]
