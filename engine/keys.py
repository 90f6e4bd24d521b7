"""Key names as events carry them: pyglet's key symbol names without a digit prefix
(`SPACE`, `W`, `1`, `F1`, `LSHIFT`). Read from pyglet's key table without importing
`pyglet.window`, so scene checks stay free of any windowing set-up."""

from __future__ import annotations

import difflib
import importlib.util
from functools import cache
from pathlib import Path


@cache
def key_names() -> frozenset[str]:
    """Every key name a key event can carry."""
    spec = importlib.util.find_spec("pyglet")
    path = Path(spec.origin).parent / "window" / "key.py"
    mod_spec = importlib.util.spec_from_file_location("engine_pyglet_key_table", path)
    module = importlib.util.module_from_spec(mod_spec)
    mod_spec.loader.exec_module(module)
    return frozenset(name.lstrip("_") for name in module._key_names.values())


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
