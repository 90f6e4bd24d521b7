"""Scene-file limits: an alias bomb stops with one line once it expands past the node
budget; an empty scene file is an error, not an empty world."""

from __future__ import annotations

import pytest
from helpers import assert_one_line_error, engine

from engine.errors import EngineError
from engine.scene import yaml_lines


def bomb(depth: int = 9, width: int = 9) -> str:
    """The "billion laughs": each alias a list of `width` of the one before."""
    rows = ["a0: &a0 [" + ", ".join(["lol"] * width) + "]"]
    for i in range(1, depth):
        rows.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    return "\n".join(rows) + "\n"


@pytest.mark.parametrize("command", ["validate", "run"])
def test_alias_bomb_is_one_line(tmp_path, command):
    (tmp_path / "bomb.yaml").write_text(bomb())  # 9**9 = 387 million values if expanded
    args = [command, "bomb.yaml"] + (["--no-render"] if command == "run" else [])
    assert_one_line_error(engine(*args, cwd=tmp_path, timeout=60), "bomb.yaml:",
                          "expands to more than 100,000 values")


def test_budget_counts_expanded_values():
    text = bomb(depth=3, width=10)
    # the root and its 3 keys; a0: a list of 10 (11); a1: a list of 10 a0s (111); a2: 1111
    data, _ = yaml_lines.load(text, "x.yaml", max_nodes=1 + 3 + 11 + 111 + 1111)
    assert len(data["a2"]) == 10 and data["a2"][9][9] == data["a0"]
    with pytest.raises(EngineError, match="more than 1,236 values"):
        yaml_lines.load(text, "x.yaml", max_nodes=1236)


def test_a_real_scene_is_far_inside_the_budget(root):
    data, lines = yaml_lines.load_file(root / "games" / "hw4.yaml")
    assert len(lines.table) < yaml_lines.MAX_NODES / 20


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n"])
def test_empty_scene_is_an_error(tmp_path, text):
    (tmp_path / "e.yaml").write_text(text)
    assert_one_line_error(engine("run", "e.yaml", "--no-render", cwd=tmp_path), "e.yaml:1:", "the scene is empty")
    assert_one_line_error(engine("validate", "e.yaml", cwd=tmp_path), "the scene is empty")


def test_an_explicitly_empty_world_is_fine(tmp_path):
    (tmp_path / "e.yaml").write_text("entities: []\n")
    proc = engine("validate", "e.yaml", cwd=tmp_path)
    assert proc.returncode == 0 and proc.stdout.startswith("ok: e.yaml: 0 entities"), proc.stderr
