"""The options several `engine` commands share, and the argument types they parse with
(one place, so `run`, `view`, `plot` and `export` spell and check them alike)."""

from __future__ import annotations

import argparse


def window_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, like 1280x720, got {text!r}") from None
    if w < 16 or h < 16:
        raise argparse.ArgumentTypeError("size must be at least 16x16")
    return w, h


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError("must be 0 or more")
    return v


def positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not v > 0 or v != v or v == float("inf"):
        raise argparse.ArgumentTypeError("must be a finite number above 0")
    return v


def add_length(p: argparse.ArgumentParser, seconds_help: str = "simulated seconds to run") -> None:
    """`--frames N` or `--seconds S` (one of them)."""
    length = p.add_mutually_exclusive_group()
    length.add_argument("--frames", type=positive_int, help="fixed steps to run")
    length.add_argument("--seconds", type=positive_float, help=seconds_help)


def add_dt(p: argparse.ArgumentParser) -> None:
    p.add_argument("--dt", type=positive_float, help="fixed step in seconds (default 1/60)")


def add_replay(p: argparse.ArgumentParser) -> None:
    p.add_argument("--replay", metavar="FILE", help="play recorded input")


def add_overrides(p: argparse.ArgumentParser) -> None:
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scene value by dotted path (YAML value)")
