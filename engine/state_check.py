"""The non-finite check: after every fixed step in which a scene's own plugins take part,
every number and vector field of every component must be finite (and a vector an array
of its declared length). The first bad field stops the run with one line naming the
entity, the component field and the frame, and the plugins whose hooks ran in the step.

The fast pass gathers every field with C-level maps (a few calls per component type,
whatever the entity count) and adds them all up (NaN and infinity survive a sum); only
a sum that is not finite, or a field of the wrong type or length, pays for the search
that names the culprit (a finite sum that overflowed is searched and let go)."""

from __future__ import annotations

import math
from itertools import chain
from operator import attrgetter

import numpy as np

from engine.errors import StateError
from engine.fields import field_kinds

_tolist = np.ndarray.tolist
STEP_HOOKS = ("input_event", "fixed_update", "edit_pose")


class StateCheck:
    """Checks a world's component fields; built once per app from its registry."""

    def __init__(self, registry, plugins, builtin: set[str]):
        self.names = {cls: name for name, cls in registry.components.items()}
        self.kinds = {cls: field_kinds(cls) for cls in self.names}
        self.getters = {cls: (attrgetter(*fl) if fl else None, len(fl),
                              attrgetter(*(f for f, _ in vec)) if vec else None, len(vec), sum(n for _, n in vec))
                        for cls, (fl, vec) in self.kinds.items() if fl or vec}
        self.suspects = sorted({impl.plugin_name for hook in STEP_HOOKS
                                for impl in getattr(plugins.pm.hook, hook).get_hookimpls()
                                if impl.plugin_name not in builtin})

    @property
    def active(self) -> bool:
        """Built-in plugins check their own state; the world is checked when scene plugins step it."""
        return bool(self.suspects)

    def __call__(self, app, when: str = "after the fixed step") -> None:
        floats: list = []
        arrays: list = []
        expected = 0
        for cls, store in app.world.stores():
            getters = self.getters.get(cls)
            if getters is None or not store:
                continue
            fget, nf, vget, nv, width = getters
            comps = store.values()  # one C-level map per class and kind, whatever the entity count
            if nf:
                floats.extend(map(fget, comps) if nf == 1 else chain.from_iterable(map(fget, comps)))
            if nv:
                arrays.extend(map(vget, comps) if nv == 1 else chain.from_iterable(map(vget, comps)))
                expected += width * len(store)
        try:
            total = sum(floats)
            if arrays:  # ndarray.tolist refuses a list; the lengths must add up
                total += sum(chain.from_iterable(map(_tolist, arrays)))
                if sum(map(len, arrays)) != expected:
                    total = math.nan
        except TypeError:
            total = math.nan
        if not math.isfinite(total):
            self._search(app, when)

    def _search(self, app, when: str) -> None:
        """Name the first bad field (in entity order) or return: the sum only overflowed."""
        world = app.world
        for cls, store in world.stores():
            if cls not in self.kinds:
                continue
            floats, vectors = self.kinds[cls]
            for entity in sorted(store):
                comp = store[entity]
                for f in floats:
                    v = getattr(comp, f)
                    if isinstance(v, bool) or not isinstance(v, int | float | np.floating | np.integer):
                        self._fail(app, entity, cls, f, f"holds {type(v).__name__} {v!r}, not a number", when)
                    if not math.isfinite(v):
                        self._fail(app, entity, cls, f, f"is {v!r}", when)
                for f, n in vectors:
                    v = getattr(comp, f)
                    if not isinstance(v, np.ndarray) or v.shape != (n,):
                        what = (f"a {type(v).__name__} of {len(v)}" if isinstance(v, list | tuple)
                                else f"{type(v).__name__}" if not isinstance(v, np.ndarray)
                                else f"an array of shape {v.shape}")
                        self._fail(app, entity, cls, f, f"holds {what}, not a numpy array of {n} numbers "
                                   f"(assign np.array(...) or write into it in place)", when)
                    if not np.all(np.isfinite(v)):
                        self._fail(app, entity, cls, f, f"holds a non-finite value ({v.tolist()})", when)

    def _fail(self, app, entity: int, cls: type, field: str, problem: str, when: str) -> None:
        name = app.world.name_of(entity)
        who = f"entity '{name}'" if name is not None else f"entity #{entity}"
        by = (f" (plugins that ran: {', '.join(repr(s) for s in self.suspects)})" if self.suspects else "")
        raise StateError(f"frame {app.frame}: {who}: {self.names[cls]}.{field} {problem} {when}{by}",
                         app.scene.path)
