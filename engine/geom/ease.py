"""Speed control curves: distance along the path as a function of time, with the
velocity as its derivative (the seed's first-order method).

`parabolic` (the seed's ParabolicInterpCurve): constant acceleration for `t_in` seconds
up to the cruise speed v, constant speed, then constant deceleration for `t_out` seconds
to a stop exactly at the path's length L. The velocity is continuous; the cruise lasts
L / v - (t_in + t_out) / 2 seconds, which must not be negative (the ease times would
overlap). `sine` replaces both ramps by half-cosine ramps with the same times and length
(v(t) = v (1 - cos(pi t / t_in)) / 2), whose acceleration is continuous too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class Ease:
    length: float
    speed: float
    t_in: float
    t_out: float
    kind: str = "parabolic"

    def __post_init__(self) -> None:
        if not self.speed > 0 or not math.isfinite(self.speed):
            raise ValueError(f"cruise speed must be above 0 (got {self.speed})")
        if self.t_in < 0 or self.t_out < 0:
            raise ValueError("ease times must be 0 or more")
        if self.kind not in ("parabolic", "sine"):
            raise ValueError(f"unknown ease '{self.kind}' (parabolic or sine)")
        if self.cruise_time < -1e-12:
            raise ValueError(
                f"ease-in {self.t_in:g} s and ease-out {self.t_out:g} s overlap: at {self.speed:g} m/s "
                f"the {self.length:.3f} m path takes {self.length / self.speed:.3f} s, which leaves "
                f"{self.cruise_time:.3f} s of cruise; shorten them or slow down")

    @property
    def cruise_time(self) -> float:
        return self.length / self.speed - 0.5 * (self.t_in + self.t_out)

    @property
    def duration(self) -> float:
        return self.t_in + max(self.cruise_time, 0.0) + self.t_out

    def velocity(self, t) -> np.ndarray:
        """Speed along the path (m/s) at time t (seconds since the start)."""
        t = np.asarray(t, dtype=np.float64)
        v, t1 = self.speed, self.t_in
        t2 = t1 + max(self.cruise_time, 0.0)
        t3 = t2 + self.t_out
        ramp_in = self._ramp(np.clip(t / t1, 0, 1)) if t1 > 0 else np.ones_like(t)
        ramp_out = self._ramp(np.clip((t3 - t) / self.t_out, 0, 1)) if self.t_out > 0 else np.ones_like(t)
        out = v * np.where(t < t1, ramp_in, np.where(t <= t2, 1.0, ramp_out))
        return np.where((t < 0) | (t > t3), 0.0, out)

    def distance(self, t) -> np.ndarray:
        """Distance travelled (m) at time t: the integral of the velocity, exact."""
        t = np.asarray(t, dtype=np.float64)
        v, t1 = self.speed, self.t_in
        t2 = t1 + max(self.cruise_time, 0.0)
        t3 = t2 + self.t_out
        tc = np.clip(t, 0.0, t3)
        d_in = v * t1 * self._ramp_area(np.clip(tc / t1, 0, 1)) if t1 > 0 else np.zeros_like(tc)
        full_in = v * t1 * self._ramp_area(1.0)
        d_cruise = full_in + v * (np.clip(tc, t1, t2) - t1)
        if self.t_out > 0:
            x = np.clip((t3 - tc) / self.t_out, 0, 1)
            d_out = self.length - v * self.t_out * self._ramp_area(x)
        else:
            d_out = np.full_like(tc, self.length)
        return np.where(tc < t1, d_in, np.where(tc <= t2, d_cruise, d_out))

    def _ramp(self, x):
        return x if self.kind == "parabolic" else 0.5 * (1 - np.cos(np.pi * x))

    def _ramp_area(self, x):
        """Integral of the ramp from 0 to x (ramp time 1): x^2 / 2, or its cosine twin."""
        if self.kind == "parabolic":
            return 0.5 * x * x
        return 0.5 * (x - np.sin(np.pi * x) / np.pi)
