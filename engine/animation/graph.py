"""The animation graph at run time: parameters in, a blend out. Each step the current
state may take a transition (its conditions hold, past its exit time) and cross-fades
into the new one (smoothstep over the transition's `fade`); blend spaces weigh their
clips by the parameters (1D: linear between the two neighbours; 2D: inverse squared
distance) and advance by one gait phase (engine/animation/graph_phase.py) so their clips
step together; layers weigh by their parameter. `slots()` lists the blend's clips once
(states' clips, then override, then additive layers) and `weights_times()` gives each
slot's weight and clip-local time now, for a PoolBlend."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from engine.animation.graph_phase import Gait, cycle_time, feet, measure_gait, stride_speed
from engine.animation.graph_spec import GraphSpec, StateSpec, holds

if TYPE_CHECKING:
    from engine.assets.model import Model


@dataclass
class Active:
    """A state taking part in the blend: its weight when the last fade began, its clock
    (gait cycles for synced blend spaces, else seconds)."""

    state: str
    start_weight: float
    clock: float = 0.0


def space_weights(st: StateSpec, params: dict[str, float]) -> np.ndarray:
    """(C,) weights of a state's clips, summing to 1."""
    n = len(st.clips)
    if n == 1:
        return np.ones(1)
    x = np.array([params[p] for p in st.params])
    pos = st.positions
    if pos.shape[1] == 1:
        order = np.argsort(pos[:, 0], kind="stable")
        xs = pos[order, 0]
        w = np.zeros(n)
        if x[0] <= xs[0]:
            w[order[0]] = 1.0
        elif x[0] >= xs[-1]:
            w[order[-1]] = 1.0
        else:
            k = int(np.searchsorted(xs, x[0], side="right")) - 1
            u = (x[0] - xs[k]) / (xs[k + 1] - xs[k]) if xs[k + 1] > xs[k] else 1.0
            w[order[k]], w[order[k + 1]] = 1.0 - u, u
        return w
    d2 = np.sum((pos - x) ** 2, axis=1)
    if d2.min() < 1e-12:
        return (d2 == d2.min()).astype(float) / np.count_nonzero(d2 == d2.min())
    inv = 1.0 / d2
    return inv / inv.sum()


class GraphRuntime:
    """One character's graph: its parameters, active states, fade and layer clocks."""

    def __init__(self, spec: GraphSpec, model: Model, gaits: dict[int, Gait] | None = None) -> None:
        """`gaits`: the model's measured gaits by clip index, shared by the characters
        that play the model (measured here on first need: sampling a clip costs ms)."""
        self.spec, self.model = spec, model
        self.params = dict(spec.parameters)
        self.active = [Active(spec.start, 1.0)]
        self.fade, self.fade_elapsed = 0.0, 0.0
        self.layer_clock = {ly.name: 0.0 for ly in spec.layers}
        gaits = {} if gaits is None else gaits

        def gait(c: int) -> Gait:
            if c not in gaits:
                gaits[c] = measure_gait(model, c, spec.feet)
            return gaits[c]

        self.gait = {name: [gait(c) if st.sync and len(st.clips) > 1 else Gait() for c in st.clips]
                     for name, st in spec.states.items()}
        self.cycle = {name: np.array([cycle_time(model.clips[c], g) for c, g in zip(st.clips, self.gait[name],
                                                                                      strict=True)])
                      for name, st in spec.states.items()}
        self.stride = {name: np.array([g.stride for g in self.gait[name]]) for name in spec.states}
        contacts = [g.contact for gs in self.gait.values() for g in gs if g.stride > 0 and g.contact is not None]
        self.feet = feet(model, spec.feet)   # each foot's joints, and the model-space height it is down below
        self.contact = min(contacts) if contacts else None

    @property
    def state(self) -> str:
        return self.active[-1].state

    def slots(self) -> list[tuple[int, str, list[int]]]:
        """(clip, mode, roots) of every slot, in blend order."""
        out = [(c, "normal", []) for st in self.spec.states.values() for c in st.clips]
        out += [(ly.clip, ly.mode, ly.roots) for ly in self.spec.layers if ly.mode == "override"]
        out += [(ly.clip, ly.mode, ly.roots) for ly in self.spec.layers if ly.mode == "additive"]
        return out

    def step(self, dt: float) -> None:
        """Take a transition if one is due, move the fade and every clock on by dt."""
        self._transition()
        if len(self.active) > 1:
            self.fade_elapsed += dt
            if self.fade_elapsed >= self.fade:
                self.active = self.active[-1:]
                self.active[0].start_weight = 1.0
        for a in self.active:
            a.clock += self._rate(a.state) * dt
        for ly in self.spec.layers:
            on = ly.weight.value(self.params) > 0
            self.layer_clock[ly.name] = self.layer_clock[ly.name] + dt if on else 0.0

    def _transition(self) -> None:
        cur = self.active[-1]
        for t in self.spec.transitions:
            if t.target == cur.state or t.source not in ("*", cur.state):
                continue
            if t.exit_time is not None and self._progress(cur) < t.exit_time:
                continue
            if holds(t.when, self.params):
                weights = self._state_weights()
                for a, w in zip(self.active, weights, strict=True):
                    a.start_weight = w
                self.active = [a for a, w in zip(self.active, weights, strict=True) if w > 1e-9]
                self.active.append(Active(t.target, 0.0))
                self.fade, self.fade_elapsed = t.fade, 0.0
                if t.fade <= 0:
                    self.active = self.active[-1:]
                return

    def _fade_share(self) -> float:
        if len(self.active) == 1 or self.fade <= 0:
            return 1.0
        x = min(1.0, self.fade_elapsed / self.fade)
        return x * x * (3 - 2 * x)

    def _state_weights(self) -> list[float]:
        f = self._fade_share()
        return [a.start_weight * (1.0 - f) for a in self.active[:-1]] + [f]

    def _rate(self, name: str, w: np.ndarray | None = None) -> float:
        """Clock units a second: gait cycles for a synced blend space (one over the
        weighted cycle time of its stepping clips; of all its clips where none steps),
        else seconds. `w`: the state's space weights, where the caller has them already."""
        st = self.spec.states[name]
        if not (st.sync and len(st.clips) > 1):
            return st.speed
        w = space_weights(st, self.params) if w is None else w
        steps = w * (self.stride[name] > 0)
        if steps.sum() > 1e-12:
            w = steps / steps.sum()
        cycle = float(w @ self.cycle[name])
        return st.speed / cycle if cycle > 0 else 0.0

    def ground_speed(self) -> float:
        """Model-space metres a second the blend's planted feet go back (each synced
        state: its gait rate times its weighted stride; a clip state: its extras'
        stride speed, graph_phase.stride_speed): the speed that keeps them still in the world."""
        out = 0.0
        for a, share in zip(self.active, self._state_weights(), strict=True):
            st = self.spec.states[a.state]
            if st.sync and len(st.clips) > 1:
                w = space_weights(st, self.params)   # once: the rate and the stride both weigh by them
                out += share * self._rate(a.state, w) * float(w @ self.stride[a.state])
                continue
            out += share * st.speed * stride_speed(self.model.clips[st.clips[0]])
        return out

    def _progress(self, a: Active) -> float:
        """How far through its cycle a state is (0..1; a clamped clip: up to 1)."""
        st = self.spec.states[a.state]
        if st.sync and len(st.clips) > 1:
            return a.clock % 1.0
        d = self.model.clips[st.clips[0]].duration
        if d <= 0:
            return 1.0
        return (a.clock % d) / d if st.loop else min(a.clock / d, 1.0)

    def weights_times(self) -> tuple[np.ndarray, np.ndarray]:
        """Each slot's weight and clip-local time now."""
        weights, times = [], []
        share = dict.fromkeys(self.spec.states, 0.0)
        clock = dict.fromkeys(self.spec.states, 0.0)
        for a, w in zip(self.active, self._state_weights(), strict=True):
            share[a.state] += w
            clock[a.state] = a.clock
        for name, st in self.spec.states.items():
            cw = space_weights(st, self.params) * share[name]
            for c, w, g in zip(st.clips, cw, self.gait[name], strict=True):
                d = self.model.clips[c].duration
                if st.sync and len(st.clips) > 1:
                    t = g.share((clock[name] / g.cycles + g.down) % 1.0) * d
                else:
                    t = (clock[name] % d if st.loop else min(clock[name], d)) if d > 0 else 0.0
                weights.append(w)
                times.append(t)
        for mode in ("override", "additive"):
            for ly in self.spec.layers:
                if ly.mode == mode:
                    d = self.model.clips[ly.clip].duration
                    weights.append(max(0.0, ly.weight.value(self.params)))
                    times.append(self.layer_clock[ly.name] % d if d > 0 else 0.0)
        return np.array(weights), np.array(times)

    def report(self) -> dict:
        """The dump's `graph` entry: state, parameters, clip weights, layer weights, and the
        blend's ground speed (model-space m/s)."""
        w, _ = self.weights_times()
        clips: dict[str, float] = {}
        slots = self.slots()
        for (c, mode, _), wc in zip(slots, w, strict=True):
            if mode == "normal":
                name = self.model.clips[c].name
                clips[name] = clips.get(name, 0.0) + float(wc)
        layers = {ly.name: max(0.0, ly.weight.value(self.params)) for ly in self.spec.layers}
        return {"state": self.state, "parameters": dict(self.params), "weights": clips, "layers": layers,
                "ground_speed": self.ground_speed()}
