"""Speed and memory benchmarks: `python -m benchmarks.run [--json] [NAME ...]` prints a
table of medians next to their targets (and the comparison each issue names), or with
`--json` one JSON object a row, `{"label", "value", "unit", "target"}`, for tools outside
the project. Not timed tests. The benchmarks live in the modules named in MODULES."""

from __future__ import annotations

import importlib
import json
import math
import sys

from benchmarks.registry import BENCHES, Row
from benchmarks.timing import first_step, median_time, python_json  # noqa: F401 (the names other scripts import)

MODULES = ("overhead", "render", "pose", "paths", "ik", "hw4", "batch", "mocap", "crowd", "contacts",
           "ragdoll", "blend", "physics", "stumble", "joint_tree")
USAGE = ("python -m benchmarks.run [--json] [NAME ...]: run the named benchmarks (all by default) and\n"
         "print a table of medians beside their targets; --json prints one JSON line a row,\n"
         '{"label", "value", "unit", "target"} (value null where not measured). Names: ')


def load() -> dict:
    """Import every benchmark module (each registers its benchmarks); the registry."""
    for name in MODULES:
        importlib.import_module(f"benchmarks.{name}")
    return BENCHES


def json_line(row: Row) -> str:
    """One row as a JSON object on one line; a value not measured (NaN) is null."""
    label, value, unit, target = row
    value = None if value is None or math.isnan(value) else float(value)
    return json.dumps({"label": label, "value": value, "unit": unit, "target": target})


def table(rows: list[Row]) -> str:
    """The rows as a text table: label, value with its unit, target."""
    width = max(len(r[0]) for r in rows)
    lines = [f"{'benchmark':<{width}}  {'median':>12}  target"]
    lines += [f"{label:<{width}}  {value:>9.2f} {unit:<2}  {target}" for label, value, unit, target in rows]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    benches = load()
    if any(a in ("-h", "--help") for a in argv):
        print(USAGE + ", ".join(benches))
        return 0
    as_json = "--json" in argv
    names = [a for a in argv if a != "--json"] or list(benches)
    unknown = [n for n in names if n not in benches]
    if unknown:
        print(f"error: unknown benchmark(s): {', '.join(unknown)} (known: {', '.join(benches)})", file=sys.stderr)
        return 2
    rows: list[Row] = []
    for name in names:
        got = benches[name]()
        if as_json:   # each benchmark's rows as soon as they are measured
            print("\n".join(json_line(r) for r in got), flush=True)
        rows += got
    if not as_json:
        print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
