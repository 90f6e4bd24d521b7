"""The docs stand on their own: linked from the README, no references outside the
repository, every hook and command documented, and the guide's example runs as printed."""

from __future__ import annotations

import json
import re

import pytest
from helpers import ROOT, engine

DOCS = ROOT / "docs"
SHIPPED = [ROOT / "README.md", DOCS / "design.md", DOCS / "plugins.md", DOCS / "export.md"]


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_no_reference_outside_the_repository(path):
    text = path.read_text()
    assert "../shared" not in text and "DESIGN.md" not in text and "DESIGN's" not in text
    for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text):  # relative links resolve
        if not target.startswith("http"):
            assert (path.parent / target).exists(), target


def test_readme_links_both_docs():
    readme = (ROOT / "README.md").read_text()
    assert "(docs/design.md)" in readme and "(docs/plugins.md)" in readme


def test_every_hook_has_a_section_with_an_example():
    from engine.plugins import Hooks

    guide = (DOCS / "plugins.md").read_text()
    sections = dict(re.findall(r"^### `(\w+)\(.*?\)`\n(.*?)(?=^### |^## )", guide, flags=re.S | re.M))
    hooks = [n for n in vars(Hooks) if not n.startswith("_")]
    assert sorted(sections) == sorted(hooks)
    for name, body in sections.items():
        assert "When:" in body, name
        assert f"def {name}(" in body, name  # a short example


def test_every_command_is_in_the_design():
    from engine.cli import build_parser

    design = (DOCS / "design.md").read_text()
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for command in sub.choices:
        assert f"engine {command} " in design or f"engine {command}\n" in design, command
        assert f"**`{command}" in design, command


def test_every_scene_test_key_is_documented():
    import dataclasses

    from engine.run.scenetest import Expect, SceneTest

    guide = (DOCS / "plugins.md").read_text()
    for f in dataclasses.fields(Expect):
        assert f"`{f.name}`" in guide, f.name
    for f in dataclasses.fields(SceneTest):
        assert f"\n{f.name}:" in guide, f.name


def test_the_guides_example_runs(tmp_path):
    guide = (DOCS / "plugins.md").read_text()
    plugin = re.search(r"```python\n(# wobble\.py\n.*?)```", guide, flags=re.S).group(1)
    scene = re.search(r"```yaml\n(# wobble\.yaml\n.*?)```", guide, flags=re.S).group(1)
    (tmp_path / "wobble.py").write_text(plugin)
    (tmp_path / "wobble.yaml").write_text(scene)
    out = tmp_path / "d.jsonl"
    proc = engine("run", "wobble.yaml", "--no-render", "--frames", "30", "--dump-state", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    y = [json.loads(line)["entities"]["ball"]["position"][1] for line in out.read_text().splitlines()]
    import math

    # 1 + 0.5 sin(2 pi 0.5 t): at frame 30 (t = 0.5 s) the top of the bob, 1.5 m
    assert abs(y[29] - 1.5) < 1e-12
    assert all(abs(v - (1 + 0.5 * math.sin(math.pi * (i + 1) / 60))) < 1e-12 for i, v in enumerate(y))
