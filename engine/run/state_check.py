"""The non-finite check: after every fixed step in which a scene's own plugins take part,
every number and vector field of every component must be finite (and a vector an array
of its declared length). The first bad field stops the run with one line naming the
entity, the component field and the frame, and the plugins whose hooks ran in the step.

The fast pass gathers every field with C-level maps (a few calls per component type,
whatever the entity count) and adds them all up (NaN and infinity survive a sum); only
a sum that is not finite, or a field of the wrong type or length, pays for the search
that names the culprit (a finite sum that overflowed is searched and let go).

Pooled vectors (a crowd's `Transform.position` rows, views of one (B, 3) array) are
summed as whole blocks: while a class's vector fields are the very array objects the
last pass checked, and those were found to be rows of a few 2-D arrays, the pass adds
up those arrays (one numpy call each) and reads only the other vectors one by one. A
field assigned a new object is seen by the identity test and the plan is made again;
values written in place are in the blocks summed. (A view reshaped in place with
`a.shape = ...` is not seen by the fast pass.)"""

from __future__ import annotations

import math
from itertools import chain, repeat
from operator import attrgetter, is_

import numpy as np

from engine.core.fields import field_kinds
from engine.errors import StateError

_tolist = np.ndarray.tolist
STEP_HOOKS = ("input_event", "fixed_update", "edit_pose")
POOLED = 32   # entities of one class from which its vectors may be summed as pooled blocks


class StateCheck:
    """Checks a world's component fields; built once per app from its registry."""

    def __init__(self, registry, plugins, builtin: set[str]):
        self.names = {cls: name for name, cls in registry.components.items()}
        self.kinds = {cls: field_kinds(cls) for cls in self.names}
        self.getters = {cls: (attrgetter(*fl) if fl else None, len(fl),
                              attrgetter(*(f for f, _ in vec)) if vec else None, len(vec), sum(n for _, n in vec))
                        for cls, (fl, vec) in self.kinds.items() if fl or vec}
        self.plans: dict[type, _Plan] = {}
        self.passes = 0
        self.suspects = sorted({impl.plugin_name for hook in STEP_HOOKS
                                for impl in getattr(plugins.pm.hook, hook).get_hookimpls()
                                if impl.plugin_name not in builtin})

    @property
    def active(self) -> bool:
        """Built-in plugins check their own state; the world is checked when scene plugins step it."""
        return bool(self.suspects)

    def __call__(self, app, when: str = "after the fixed step") -> None:
        self.passes += 1
        floats: list = []
        arrays: list = []
        blocks = 0.0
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
                if len(store) < POOLED:  # a few entities: reading each costs less than planning
                    arrays.extend(map(vget, comps) if nv == 1 else chain.from_iterable(map(vget, comps)))
                    expected += width * len(store)
                    continue
                vectors = list(map(vget, comps) if nv == 1 else chain.from_iterable(map(vget, comps)))
                plan = self.plans.get(cls)
                if plan is not None and plan.blocks and plan.holds(vectors):
                    blocks += plan.total()
                    arrays.extend(plan.loose(vectors))
                    expected += plan.loose_width
                else:
                    arrays.extend(vectors)
                    expected += width * len(store)
                    # planned again: blocks that no longer hold; else every _REPLAN passes
                    if plan is None or plan.blocks or self.passes - plan.searched >= _REPLAN:
                        self.plans[cls] = _Plan.make(vectors, [n for _, n in self.kinds[cls][1]], plan,
                                                     self.passes)
        try:
            total = sum(floats) + blocks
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


_REPLAN = 50   # passes: a class whose views keep changing is planned again at most this often
_base = attrgetter("base")


class _Plan:
    """How one class's vector fields were laid out at the last full pass: the array
    objects themselves (kept, so their ids stay theirs), the 2-D arrays whose rows they
    are (summed whole, or the rows used), and the positions of the others."""

    def __init__(self, vectors: list, views: bool, searched: int) -> None:
        self.vectors, self.views, self.searched = vectors, views, searched
        self.blocks: list = []
        self.loose_at, self.loose_width = [], 0

    @classmethod
    def make(cls, vectors: list, lengths: list[int], last: _Plan | None, now: int) -> _Plan:
        """A new plan at pass `now`; the per-vector search only where some vectors are
        views (one C-level map tells), and not again within _REPLAN passes of the last."""
        try:
            views = not all(map(is_, map(_base, vectors), repeat(None)))
        except AttributeError:  # a list or tuple where an array belongs: the search names it
            views = False
        if not views:
            return cls(vectors, False, now)
        if last is not None and now - last.searched < _REPLAN:
            return cls(vectors, True, last.searched)
        plan = cls(vectors, True, now)
        plan._find_blocks(vectors, lengths)
        return plan

    def _find_blocks(self, vectors: list, lengths: list[int]) -> None:
        rows: dict[int, tuple[np.ndarray, list[int]]] = {}
        loose: list[int] = []
        for k, v in enumerate(vectors):
            row = _row_of(v, lengths[k % len(lengths)])
            if row is None:
                loose.append(k)
            else:
                rows.setdefault(id(row[0]), (row[0], []))[1].append(row[1])
        for base, used in rows.values():
            used = np.unique(used)
            self.blocks.append(base if len(used) == len(base) else (base, used))
        self.loose_at = loose
        self.loose_width = sum(lengths[k % len(lengths)] for k in loose)

    def holds(self, vectors: list) -> bool:
        """True when `vectors` are the very objects planned for."""
        return len(vectors) == len(self.vectors) and all(map(is_, vectors, self.vectors))

    def total(self) -> float:
        """The sum of every pooled value (NaN or infinity if any is)."""
        return sum(float(np.sum(b)) if isinstance(b, np.ndarray) else float(np.sum(b[0][b[1]]))
                   for b in self.blocks)

    def loose(self, vectors: list) -> list:
        return [vectors[k] for k in self.loose_at]


def _row_of(v, n: int) -> tuple[np.ndarray, int] | None:
    """(array, row) when `v` is a float vector of n that is exactly one row of a
    C-contiguous 2-D array of n columns; None otherwise."""
    base = getattr(v, "base", None)
    if (type(v) is not np.ndarray or type(base) is not np.ndarray or v.shape != (n,) or base.ndim != 2
            or base.shape[1] != n or not base.flags.c_contiguous or v.dtype != base.dtype
            or v.dtype.kind != "f" or v.strides != base.strides[1:]):
        return None
    offset = v.__array_interface__["data"][0] - base.__array_interface__["data"][0]
    row, rest = divmod(offset, base.strides[0])
    return (base, row) if rest == 0 and 0 <= row < len(base) else None
