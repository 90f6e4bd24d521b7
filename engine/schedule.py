"""The frame schedule: every fixed step runs named stages in one fixed order, and every
step implementation runs in the stage it declares (docs/schedule.md).

    input      input events (delivered before the step), then input-stage steps
    update     game logic and steering: sets clips, speeds and transforms
    animate    clocks advance; clips sampled and cross-faded into the pools' poses
    edit_pose  `edit_pose` hooks (IK), foot locking, then local-to-world and palettes
    simulate   physics substeps
    post       what follows the simulation (transforms written back, followers)
    output     after the step: `dump_entity` / `dump_metrics`, and `draw` when rendering

A plugin declares a step with `@step("simulate")`; a plain `@hookimpl def
fixed_update` runs in `update`, as before. Inside one stage the order is pluggy's
(tryfirst first, then the last registered first), so scene plugins run before builtins.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from engine.core.plugin_checks import short as _short
from engine.errors import EngineError
from engine.plugins import hookimpl

STAGES = ("input", "update", "animate", "edit_pose", "simulate", "post", "output")
DEFAULT_STAGE = "update"
# hooks that are not steps but belong to a stage by what they are
STAGE_HOOKS = {"input": ("input_event",), "edit_pose": ("edit_pose",),
               "output": ("dump_entity", "dump_metrics", "draw", "debug_draw")}
_APP_DT = ("app", "dt")   # the arguments most steps take, in this order


def step(stage: str, **opts: Any) -> Callable:
    """Mark a function as a fixed-step implementation that runs in `stage`
    (`opts` are pluggy's, tryfirst / trylast, for the order inside the stage); an
    unknown stage is an EngineError at the function's line."""

    def mark(fn: Callable) -> Callable:
        if stage not in STAGES:
            code = fn.__code__
            raise EngineError(f"{fn.__name__}: unknown stage '{stage}' (stages: {', '.join(STAGES)})",
                              _short(code.co_filename), code.co_firstlineno)
        fn.engine_stage = stage
        return hookimpl(specname="fixed_update", **opts)(fn)

    return mark


def stage_of(fn: Callable) -> str:
    """The stage a step implementation declared (`update` when it declared none)."""
    return getattr(fn, "engine_stage", DEFAULT_STAGE)


class Schedule:
    """The step implementations of one app's plugins, grouped by stage in run order."""

    def __init__(self, plugins) -> None:
        self.plugins = plugins
        impls = plugins.pm.hook.fixed_update.get_hookimpls()[::-1]  # pluggy calls the last first
        for impl in impls:
            if stage_of(impl.function) not in STAGES:
                raise EngineError(f"plugin '{impl.plugin_name}': {impl.function.__name__} declares "
                                  f"stage '{stage_of(impl.function)}' (stages: {', '.join(STAGES)})")
        self.stages: list[tuple[str, list]] = [
            (s, [i for i in impls if stage_of(i.function) == s]) for s in STAGES]
        self._calls = [(impl.function, None if tuple(impl.argnames) == _APP_DT else tuple(impl.argnames))
                       for _, group in self.stages for impl in group]   # None: the step takes (app, dt)

    def run(self, app, dt: float) -> None:
        """One fixed step: every stage's implementations, in order (most take (app, dt),
        passed as they are; the others their arguments by name)."""
        kwargs = {"app": app, "dt": dt}
        with self.plugins.blaming("fixed_update", app):
            for fn, names in self._calls:
                if names is None:
                    fn(app, dt)
                else:
                    fn(*[kwargs[n] for n in names])

    def describe(self) -> list[str]:
        """One line per stage, what runs in it in order: steps as plugin.function, and
        the hooks of the stage as [hook: plugins] (`engine plugins SCENE`). The
        `edit_pose` hooks run inside animation.edit_and_finish, before foot locking."""
        lines = []
        for k, (stage, impls) in enumerate(self.stages, 1):
            steps = [f"{i.plugin_name}.{i.function.__name__}" for i in impls]
            hooks = []
            for h in STAGE_HOOKS.get(stage, ()):
                names = [i.plugin_name for i in getattr(self.plugins.pm.hook, h).get_hookimpls()[::-1]]
                hooks.append(f"[{h}: {', '.join(names) or '-'}]")
            parts = hooks + steps if stage == "input" else steps + hooks
            lines.append(f"{k}. {stage}: {' '.join(parts) if parts else '-'}")
        return lines
