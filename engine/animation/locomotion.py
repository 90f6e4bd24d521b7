"""Walk-cycle speed sync: the walk clip's clock runs at body speed / (stride / cycle), so
a planted foot moves backwards under the body exactly as fast as the body moves forwards
(no foot sliding); below a small speed the character fades to its idle clip."""

from __future__ import annotations

from engine.animation import graph_phase
from engine.animation.character import Character
from engine.animation.playback import switch
from engine.errors import EngineError

STOP_SPEED = 0.02  # m/s: slower than this counts as standing


def stride_speed(ch: Character, walk: str = "walk") -> float:
    """Metres per second the walk clip covers at playback speed 1, from its extras
    (graph_phase.stride_speed: stride_length per cycle)."""
    speed = graph_phase.stride_speed(ch.asset.clip(walk))
    if speed <= 0:
        raise EngineError(f"clip '{walk}' has no positive extras.stride_length (metres per cycle)", ch.model)
    return speed


def sync_walk(ch: Character, speed: float, walk_index: int, idle_index: int | None, unit_speed: float,
              fade: float = 0.3) -> None:
    """Play the walk at `speed` m/s (its clock at speed / `unit_speed`, the stride speed:
    the walk's, or a run blend's, RunBlend.unit_speed), or idle when standing."""
    pb = ch.playback
    if speed >= STOP_SPEED or idle_index is None:
        if pb.clip != walk_index:
            switch(pb, walk_index, fade, restart=False)
        pb.speed = speed / unit_speed
    else:
        if pb.clip == walk_index and speed <= 0.0:
            switch(pb, idle_index, fade)
            pb.speed = 1.0
        elif pb.clip == walk_index:
            pb.speed = speed / unit_speed
