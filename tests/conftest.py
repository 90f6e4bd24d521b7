"""Test set-up: scene tests in tests/scenes/*.yaml, and paths the tests share."""

from pathlib import Path

import pytest

pytest_plugins = ["engine.run.scenetest"]

ROOT = Path(__file__).resolve().parents[1]
CONFORMANCE = ROOT.parent / "shared" / "conformance"


@pytest.fixture
def root() -> Path:
    return ROOT


@pytest.fixture
def conformance() -> Path:
    if not CONFORMANCE.is_dir():
        pytest.skip(f"conformance data not found at {CONFORMANCE} (only in the project's workspace)")
    return CONFORMANCE
