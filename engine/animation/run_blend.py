"""Walk into run by speed, for characters whose plugins walk them by `sync_walk` (hw2,
hw3, the crowd): the pool blends idle, walk and run (engine/animation/pool_blend.py), the
members' own clocks kept as they were (the walk clock, the idle fade), so a plugin's
bookkeeping does not change.

A member walks up to `walk_max` times the walk's stride speed (its walk clock quickened
to speed / stride speed, by sync_walk: the planted feet stay still) and runs from
`run_min` times the run's (its cadence speed / the run's stride speed). Between the two
it blends them on one gait phase (touchdowns aligned, engine/animation/graph_phase.py),
the run's share u rising linearly with speed and the cycle time the blend's own,
((1 - u) L_walk + u L_run) / speed, so the blend's ground speed is the member's speed.
The band is kept narrow because a walk (planted 60% of its cycle, the guy's) and a run
(35%) cannot plant their feet together, whatever the timing: inside the band a planted
foot slides; outside it, it does not. Usage::

    blend = RunBlend(pool, walk, run, idle)
    unit = blend.unit_speeds(members, speed)              # each step: the speeds, recorded
    sync_walk_members(pb, members, speed, walk, idle, unit, STOP_SPEED)   # the clocks, set once
"""

from __future__ import annotations

import numpy as np

from engine.animation.graph_phase import cycle_time, measure_gait, stride_speed
from engine.animation.pool_blend import BlendSlot, PoolBlend
from engine.animation.pool_playback import local_times


class RunBlend(PoolBlend):
    """A pool's idle / walk / run blend, its slots filled from the members' clocks and
    speeds before each sample."""

    def __init__(self, pool, walk: int, run: int, idle: int | None = None, walk_max: float = 1.5,
                 run_min: float = 0.7) -> None:
        b = pool.count
        self.walk, self.run, self.idle = walk, run, idle
        clips = pool.asset.clips
        self.gaits = [measure_gait(pool.asset, c) for c in (walk, run)]
        self.cycle = [cycle_time(clips[c], g) for c, g in zip((walk, run), self.gaits, strict=True)]
        self.stride = [g.stride for g in self.gaits]
        self.speeds = [stride_speed(clips[c], g) for c, g in zip((walk, run), self.gaits, strict=True)]
        if min(self.speeds) <= 0:
            raise ValueError("the walk and run clips need strides (extras.stride_length, or feet to measure)")
        if self.speeds[1] <= self.speeds[0]:
            raise ValueError(f"the run's stride speed ({self.speeds[1]:.3g} m/s) is not above the walk's "
                             f"({self.speeds[0]:.3g} m/s)")
        self.band = (walk_max * self.speeds[0], run_min * self.speeds[1])   # m/s: the blend's speeds
        if not self.band[0] < self.band[1]:
            raise ValueError(f"walk_max {walk_max:g} x the walk's stride speed is not below run_min {run_min:g} x "
                             f"the run's")
        self.u = np.zeros(b)            # each member's run share
        self.speed = np.zeros(b)        # each member's speed (m/s)
        order = ((idle,) if idle is not None else ()) + (walk, run)
        slots = [BlendSlot(c, np.zeros(b), times=np.zeros(b)) for c in order]
        super().__init__(pool, slots)

    def run_share(self, speed: np.ndarray) -> np.ndarray:
        """u per member: 0 up to the band, 1 above it, linear in speed inside it."""
        lo, hi = self.band
        return np.clip((np.asarray(speed, dtype=np.float64) - lo) / (hi - lo), 0.0, 1.0)

    def unit_speeds(self, members: np.ndarray, speed: np.ndarray) -> np.ndarray:
        """Records the members' speeds this step (their run shares u) and gives the stride
        speed each walk clock follows, ((1 - u) L_walk + u L_run) / T_walk: the unit speed
        to hand sync_walk(_members), so the walk clock runs at the blend's cycle,
        T_walk * speed / ((1 - u) L_walk + u L_run) (below the band, the walk's own stride
        speed: speed / stride speed, sync_walk's rule unchanged)."""
        speed = np.asarray(speed, dtype=np.float64)
        u = self.run_share(speed)
        self.u[members], self.speed[members] = u, speed
        (lw, lr), tw = self.stride, self.cycle[0]
        return ((1 - u) * lw + u * lr) / tw

    def unit_speed(self, member: int, speed: float) -> float:
        """`unit_speeds` of one member, for `locomotion.sync_walk`."""
        return float(self.unit_speeds(np.array([member]), np.array([speed]))[0])

    def sample(self, pool) -> None:
        """The slots' weights and times from the members' clocks, then the blend."""
        pb = pool.playback
        n = pool.count
        on_walk = pb.clip == self.walk
        fading = pb.fade_from >= 0
        f = np.ones(n)
        if fading.any():
            f[fading] = pb.fade_weight(np.flatnonzero(fading))
        walk_share = np.where(on_walk, np.where(fading, f, 1.0), np.where(fading & (pb.fade_from == self.walk),
                                                                          1.0 - f, 0.0))
        walk_clock = np.where(on_walk, pb.time, pb.fade_from_time)
        gw, gr = self.gaits
        phase = gw.share_inverse((walk_clock / self.cycle[0]) % 1.0) - gw.down   # cycles since the walk's touchdown
        run_time = gr.share((phase / gr.cycles + gr.down) % 1.0)
        walk_time = local_times(walk_clock, pool.clips[self.walk].duration, np.ones(n, dtype=bool))
        slots = self.slots
        if self.idle is not None:
            idle_clock = np.where(on_walk, pb.fade_from_time, pb.time)
            slots[0].weights[:] = 1.0 - walk_share
            slots[0].times[:] = local_times(idle_clock, pool.clips[self.idle].duration, pb.loop)
        slots[-2].weights[:] = walk_share * (1.0 - self.u)
        slots[-2].times[:] = walk_time
        slots[-1].weights[:] = walk_share * self.u
        slots[-1].times[:] = run_time * pool.clips[self.run].duration
        super().sample(pool)


def attach(pool, walk: int, run_clip: str, idle: int | None, required: bool = False) -> RunBlend | None:
    """The pool's RunBlend (made and set as its blend on first need); None where `run_clip`
    is '' or, unless `required`, the model has no such clip (one lookup, by name or index).
    KeyError: a required clip the model lacks (it lists the clips); ValueError: the clips
    cannot blend."""
    if not run_clip:
        return None
    try:
        run = pool.asset.clip_index(run_clip)
    except KeyError:
        if required:
            raise
        return None
    if isinstance(pool.blend, RunBlend):
        return pool.blend
    if pool.blend is not None:
        raise ValueError("the character's pool blends by an animation graph already")
    pool.blend = RunBlend(pool, walk, run, idle)
    return pool.blend
