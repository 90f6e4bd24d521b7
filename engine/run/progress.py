"""Progress bars for long commands: a tqdm bar on stderr when stderr is a terminal, and
nothing at all otherwise (pipes, files and CI logs stay clean).

    with bar(600, "run", unit="frame") as b:
        for _ in range(600):
            step()
            b.update()
"""

from __future__ import annotations

import sys


class _Silent:
    """The stand-in when stderr is not a terminal: the bar's methods, doing nothing."""

    def update(self, n: int = 1) -> None:
        pass

    def set_description_str(self, text: str) -> None:
        pass

    def set_postfix(self, **values) -> None:
        pass

    def write(self, text: str) -> None:
        """A line on stdout, as tqdm.write prints one above its bar."""
        print(text, flush=True)

    def close(self) -> None:
        pass

    def __enter__(self) -> _Silent:
        return self

    def __exit__(self, *exc) -> None:
        pass


def on_terminal() -> bool:
    """Whether stderr is a terminal (what decides if a bar is drawn)."""
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):  # replaced or closed stderr
        return False


def bar(total: int | None, desc: str | None, unit: str = "frame"):
    """A progress bar for `total` units (tqdm, on stderr) if stderr is a terminal and
    `desc` is given (None: no bar, for callers that draw their own)."""
    if desc is None or not on_terminal():
        return _Silent()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True)
