"""The independent JavaScript references (three.js r187, the Khronos glTF Validator) in
`js/`, installed on first use with `npm ci` so the README's one test command needs nothing
more; a test that needs them skips with the reason when node or npm is missing."""

from __future__ import annotations

import fcntl
import json
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
JS = ROOT / "js"


def js_dir(package: str) -> Path:
    """The `js/` folder with `package` installed under node_modules (npm ci once, under a
    file lock so parallel test workers install it one time), or skip the calling test."""
    if shutil.which("node") is None or shutil.which("npm") is None:
        pytest.skip("node and npm are not installed: the three.js and validator references are not run")
    with open(JS / "package.json") as f, open(ROOT / ".js-install.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        wanted = json.load(f)["dependencies"]
        if package not in wanted:
            raise ValueError(f"{package} is not a dependency in js/package.json")
        if not (JS / "node_modules" / package / "package.json").is_file():
            proc = subprocess.run(["npm", "ci", "--no-audit", "--no-fund"], cwd=JS,
                                  capture_output=True, text=True, timeout=600)
            if proc.returncode != 0:
                pytest.skip(f"npm ci in js/ failed: {proc.stderr.strip().splitlines()[-1:]}")
    return JS


def run_node(script: str, *args: str, cwd: Path = JS, timeout: float = 300) -> str:
    """Run a node script (ES module source text) in `js/` and return its stdout."""
    proc = subprocess.run(["node", "--input-type=module", "-", *args], input=script, cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise AssertionError(f"node failed: {proc.stderr}")
    return proc.stdout
