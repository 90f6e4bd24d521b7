"""How many fixed steps a run takes, decided in one place for `run`, `batch`, `plot` and
scene tests: frames if given, else seconds, else to the replay's last event, else what the
scene's plugins suggest (or a caller's default)."""

from __future__ import annotations

from engine.run.input import Replay

SUGGESTED_DEFAULT = 10.0  # seconds, where no plugin suggests a length


def replay_steps(replay: Replay) -> int:
    """Steps that play a replay to its last event (0 for an empty replay)."""
    return (replay.events[-1].frame + 1) if replay.events else 0


def given_steps(dt: float, frames: int | None = None, seconds: float | None = None,
                replay: Replay | None = None) -> int | None:
    """The length the user gave (frames, seconds, a replay's end), or None if none."""
    if frames is not None:
        return frames
    if seconds is not None:
        return max(0, round(seconds / dt))
    if replay is not None:
        return replay_steps(replay)
    return None


def suggested_seconds(app, default: float = SUGGESTED_DEFAULT) -> float:
    """The length the scene's plugins suggest, else `default` seconds."""
    return float(app.plugins.call("suggested_seconds", app=app) or default)
