"""System: the fixed-step clock, per-frame profiling counters and logging setup.

The simulation always advances in whole steps of `dt`. Real time only decides how many
steps a rendered frame runs: it is clamped to `max_steps * dt` so a slow frame cannot
start a spiral of ever more catch-up steps.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

log = logging.getLogger("engine")
RENDER_HZ = 60.0  # the seed clamps rendering to 60 Hz


class FixedClock:
    """Turns real elapsed seconds into a number of fixed steps, keeping the remainder.

    >>> c = FixedClock(0.01, max_steps=5)
    >>> [c.advance(x) for x in (0.025, 0.004, 1.0)]
    [2, 0, 5]
    """

    def __init__(self, dt: float, max_steps: int = 5):
        self.dt = dt
        self.max_steps = max_steps
        self.accumulator = 0.0
        self.dropped = 0.0

    def advance(self, real_elapsed: float) -> int:
        limit = self.max_steps * self.dt
        if real_elapsed > limit:
            self.dropped += real_elapsed - limit
            real_elapsed = limit
        self.accumulator += max(0.0, real_elapsed)
        steps = int((self.accumulator + 1e-9 * self.dt) / self.dt)
        steps = min(steps, self.max_steps)
        self.accumulator = max(0.0, self.accumulator - steps * self.dt)
        return steps


@dataclass
class Counters:
    """What the last frame cost; shown by the F1 overlay and logged at debug level."""

    frame: int = 0
    steps: int = 0
    update_ms: float = 0.0
    render_ms: float = 0.0
    fps: float = 0.0

    def text(self) -> str:
        return (f"frame {self.frame}  steps {self.steps}  update {self.update_ms:.2f} ms  "
                f"render {self.render_ms:.2f} ms  {self.fps:.0f} fps")


def setup_logging(level: str = "warning") -> None:
    """One stderr handler for the `engine` logger, `engine: LEVEL: message` lines."""
    handler = logging.StreamHandler()
    handler.setFormatter(logging.Formatter("engine: %(levelname)s: %(message)s"))
    log.handlers[:] = [handler]
    log.setLevel(getattr(logging, level.upper(), logging.WARNING))
    log.propagate = False
