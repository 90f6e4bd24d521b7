"""The README's plugin example runs as printed, and does what it says."""

from __future__ import annotations

import json
import math
import re

from helpers import ROOT, engine


def blocks(lang: str) -> list[str]:
    text = (ROOT / "README.md").read_text()
    return re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S)


def test_readme_plugin_example(tmp_path):
    plugin = next(b for b in blocks("python") if b.startswith("# spin.py"))
    scene = next(b for b in blocks("yaml") if b.startswith("# spin.yaml"))
    assert 25 <= len(plugin.splitlines()) <= 45
    (tmp_path / "spin.py").write_text(plugin)
    (tmp_path / "spin.yaml").write_text(scene)
    out = tmp_path / "d.jsonl"
    proc = engine("run", "spin.yaml", "--no-render", "--frames", "60", "--dump-state", str(out),
                  cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    last = json.loads(out.read_text().splitlines()[-1])
    q = last["entities"]["box"]["rotation"]
    # half a turn about +Y: [0, 1, 0, 0] up to sign
    assert abs(abs(q[1]) - 1) < 1e-6 and abs(q[3]) < 1e-6
    assert last["metrics"] == {"spinners": 1}
    shot = tmp_path / "s.png"
    assert engine("run", "spin.yaml", "--headless", "--frames", "2", "--screenshot", str(shot),
                  cwd=tmp_path).returncode == 0
    assert shot.stat().st_size > 1000
    assert not math.isnan(q[0])


def test_readme_commands_match_ci():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    test_cmd = next(b for b in blocks("sh") if "pytest" in b).strip()
    assert test_cmd in ci, "the README's test command is not what .ci/run runs"
    assert ".venv/bin/python -m pytest" in test_cmd
    assert "engine run games/" in readme
