"""Progress bars: drawn on stderr when it is a terminal (a pty here), absent otherwise."""

from __future__ import annotations

import fcntl
import os
import pty
import re
import struct
import subprocess
import sys
import termios

import pytest
from helpers import ROOT, engine


def engine_on_a_terminal(*args: str, cwd=ROOT) -> tuple[int, str, str]:
    """Run `engine ARGS` with stderr on a pseudo-terminal: (exit code, stdout, terminal text)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("DISPLAY", None)
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # 24 x 100 characters
    proc = subprocess.Popen([sys.executable, "-m", "engine.cli", *args], cwd=cwd, env=env,
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    out = proc.stdout.read().decode()
    proc.stdout.close()
    return proc.wait(timeout=120), out, b"".join(chunks).decode(errors="replace")


def final_bar(text: str) -> str:
    """The bar as last drawn (tqdm redraws the line after carriage returns)."""
    return [part for part in re.split(r"[\r\n]+", text) if part.strip()][-1]


@pytest.mark.parametrize("args, desc, done", [
    (("run", "games/pendulum.yaml", "--no-render", "--seconds", "10"), "run", "600/600"),
    (("plot", "games/pendulum.yaml", "{tmp}/p.png", "--seconds", "5"), "plot", "300/300"),
    (("convert", "assets/lowpoly_guy.glb", "{tmp}/g.glb"), "convert", "3/3"),
])
def test_a_bar_on_a_terminal_and_nothing_otherwise(tmp_path, args, desc, done):
    args = [a.format(tmp=tmp_path) for a in args]
    code, out, term = engine_on_a_terminal(*args)
    assert code == 0, term
    last = final_bar(term)
    assert last.startswith(f"{desc}: 100%|") and done in last, term
    proc = engine(*args)  # stderr a pipe: no bar, not a byte
    assert proc.returncode == 0 and proc.stderr == ""
    assert proc.stdout == out  # what goes to stdout is the same either way
