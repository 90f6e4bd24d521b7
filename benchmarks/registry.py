"""The named benchmarks: each is a function returning rows (label, value, unit, target),
registered under its name for `python -m benchmarks.run NAME`."""

from __future__ import annotations

from collections.abc import Callable

Row = tuple[str, float, str, str]
Bench = Callable[[], list[Row]]
BENCHES: dict[str, Bench] = {}


def bench(fn: Bench, name: str | None = None) -> Bench:
    """Register `fn` as the benchmark `name` (its own name by default)."""
    BENCHES[name or fn.__name__] = fn
    return fn
