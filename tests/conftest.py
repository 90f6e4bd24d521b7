"""Test set-up: scene tests in tests/scenes/*.yaml, and paths the tests share."""

import os
from pathlib import Path

import pytest

pytest_plugins = ["engine.run.scenetest"]

ROOT = Path(__file__).resolve().parents[1]
# ENGINE_CONFORMANCE points a work tree elsewhere at the conformance folder
CONFORMANCE = Path(os.environ.get("ENGINE_CONFORMANCE", ROOT.parent / "shared" / "conformance"))


@pytest.fixture
def root() -> Path:
    return ROOT


@pytest.fixture
def conformance() -> Path:
    if not CONFORMANCE.is_dir():
        pytest.skip(f"conformance data not found at {CONFORMANCE} (only in the project's workspace)")
    return CONFORMANCE
