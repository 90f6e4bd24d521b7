"""`python -m benchmarks.run --json NAME ...`: one JSON object a row with the label,
value, unit and target the table prints, for tools outside the project (the upstream
contract); a value not measured is null, an unknown name an error line and exit 2."""

from __future__ import annotations

import json
import math
import subprocess
import sys

from helpers import ROOT

if str(ROOT) not in sys.path:   # benchmarks/ lives beside the package
    sys.path.insert(0, str(ROOT))


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "benchmarks.run", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def test_json_rows_match_the_table():
    out = _run("--json", "engine_overhead", "hw2_path")
    assert out.returncode == 0, out.stderr
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    assert len(rows) == 5   # 2 rows of engine_overhead, 3 of hw2_path, in the order named
    for row in rows:
        assert set(row) == {"label", "value", "unit", "target"}
        assert isinstance(row["label"], str) and isinstance(row["unit"], str) and isinstance(row["target"], str)
        assert isinstance(row["value"], float) and math.isfinite(row["value"]) and row["value"] > 0
    assert rows[0]["label"].startswith("empty.yaml") and rows[0]["unit"] == "us"
    # steps per second is the reciprocal of the step's time (the same measurement)
    assert math.isclose(rows[1]["value"], 1e6 / rows[0]["value"], rel_tol=1e-9)
    assert rows[2]["label"] == "arc-length table, 100 segments" and rows[2]["target"] == "< 5 ms"
    assert rows[4]["label"].startswith("hw2.yaml update")


def test_a_row_not_measured_is_null():
    from benchmarks.run import json_line

    row = json.loads(json_line(("  PyBullet: not installed", float("nan"), "", "")))
    assert row == {"label": "  PyBullet: not installed", "value": None, "unit": "", "target": ""}


def test_unknown_name_is_one_error_line():
    out = _run("--json", "no_such_bench")
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.count("\n") == 1 and "unknown benchmark(s): no_such_bench" in out.stderr
