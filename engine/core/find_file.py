"""The one rule for a relative path written in a file (a scene's model, a jobs file's
scene): look beside that file, then in the working folder, then in the engine's project
folder (its sample games and assets); a missing file's error lists where it looked."""

from __future__ import annotations

from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parents[2]


def search_folders(beside: str | Path) -> list[Path]:
    """The folders, in order and without repeats, a path written in file `beside` is
    looked for in."""
    folders: list[Path] = []
    for folder in (Path(beside).resolve().parent, Path.cwd().resolve(), PROJECT_ROOT):
        if folder not in folders:
            folders.append(folder)
    return folders


def find(name: str | Path, beside: str | Path) -> Path:
    """The path `name` (written in file `beside`) names: absolute as given, else the first
    of `search_folders` holding it; where none does, the path beside the file."""
    p = Path(name)
    if p.is_absolute():
        return p
    folders = search_folders(beside)
    for folder in folders:
        if (folder / p).exists():
            return folder / p
    return folders[0] / p


def not_found(what: str, name: str | Path, beside: str | Path) -> str:
    """The message for a missing file: `scene 'x.yaml' not found (looked in A, B, C)`."""
    if Path(name).is_absolute():
        return f"{what} '{name}' not found"
    return f"{what} '{name}' not found (looked in {', '.join(str(f) for f in search_folders(beside))})"
