"""Key names as events carry them: pyglet's key symbol names without a digit prefix
(`SPACE`, `W`, `1`, `F1`, `LSHIFT`). Read from pyglet's key table without importing
pyglet at all, so scene checks stay free of any windowing set-up."""

from __future__ import annotations

import ast
import difflib
import importlib.util
from functools import cache
from pathlib import Path


@cache
def key_names() -> frozenset[str]:
    """Every key name a key event can carry: pyglet.window.key's table, rebuilt from the
    module's source (its constants, the last name of each value winning, as pyglet's own
    loop does) so that no part of pyglet is imported."""
    spec = importlib.util.find_spec("pyglet")
    path = Path(spec.origin).parent / "window" / "key.py"
    table: dict[int, str] = {}
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if not (isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name)):
            continue
        name, value = node.targets[0].id, node.value
        if (isinstance(value, ast.Constant) and type(value.value) is int and not name.startswith("__")
                and name.upper() == name and not name.startswith(("MOD_", "MOTION_"))):
            table[value.value] = name
    return frozenset(name.lstrip("_") for name in table.values())


def check_key(name: str) -> str:
    """`name` if it is a key name, else a ValueError that says which one was meant."""
    names = key_names()
    if name in names:
        return name
    if isinstance(name, str) and name.upper() in names:
        raise ValueError(f"key: unknown key name '{name}' (key names are upper case: '{name.upper()}')")
    close = difflib.get_close_matches(str(name).upper(), sorted(names), n=3, cutoff=0.6)
    hint = (f"did you mean {', '.join(repr(c) for c in close)}?" if close
            else "pyglet's names: SPACE, W, 1, F1, LEFT, ...")
    raise ValueError(f"key: unknown key name '{name}' ({hint})")
