"""`engine new NAME`: a plugin project to start from, which runs and tests as written:
NAME/NAME.py (a component and the hooks that turn, draw and dump it), NAME/NAME.yaml (a
scene using it), NAME/replays/space.yaml (a recorded key press) and
NAME/tests/scenes/NAME.yaml (a scene test of what the key press does), and NAME/pyproject.toml
whose `engine.plugins` entry point makes `pip install -e NAME` register it by name."""

from __future__ import annotations

import importlib.util
import keyword
from pathlib import Path

from engine.errors import EngineError

TEMPLATES = Path(__file__).with_name("scaffold")
FILES = {  # template -> path in the new folder
    "plugin.py.txt": "{name}.py",
    "scene.yaml.txt": "{name}.yaml",
    "replay.yaml.txt": "replays/space.yaml",
    "test.yaml.txt": "tests/scenes/{name}.yaml",
    "pytest.ini.txt": "pytest.ini",
    "pyproject.toml.txt": "pyproject.toml",
}


def check_name(name: str, folder: Path) -> None:
    """A plugin name is a Python identifier that hides no importable module; its folder
    must not exist yet."""
    if not name.isidentifier() or keyword.iskeyword(name):
        raise EngineError(f"'{name}' is not a valid plugin name: use letters, digits and _ "
                          f"(a Python identifier, like my_plugin)", "engine new")
    if folder.exists():
        raise EngineError(f"'{name}' exists already; choose another name or remove it", str(folder))
    if importlib.util.find_spec(name) is not None:
        raise EngineError(f"'{name}' is the name of an installed Python module, which the plugin's "
                          f"{name}.py would hide; choose another name", "engine new")


def new_project(name: str, parent: Path | None = None) -> list[str]:
    """Write the folder `name/` under `parent` (default: the working folder); returns the
    files written, relative to it."""
    folder = (parent or Path.cwd()) / name
    check_name(name, folder)
    cls = "".join(part.capitalize() for part in name.split("_") if part) or "Plugin"
    written = []
    for template, target in FILES.items():
        path = folder / target.format(name=name)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text((TEMPLATES / template).read_text().format(name=name, cls=cls))
        written.append(target.format(name=name))
    return written


def hint(name: str) -> str:
    """What to do next, printed after the files are written."""
    return (f"try: cd {name} && engine run {name}.yaml && python -m pytest\n"
            f"install: pip install -e {name}   (then `engine plugins` lists {name}, and any scene "
            f"may name it: plugins: [{name}])")
