"""Test set-up: scene tests in tests/scenes/*.yaml, paths the tests share, and the Hypothesis
profiles (derandomized by default)."""

import os
from pathlib import Path

import pytest
from hypothesis import settings

pytest_plugins = ["engine.run.scenetest"]

# Hypothesis (the loader fuzzers, property tests): its own "ci" profile, the default here,
# derandomizes, so every run on a clean clone tries the same cases, keeps no example
# database and has no deadline; "random" (Hypothesis's "default" settings under our name)
# draws new cases each run and keeps failing ones in .hypothesis/. ENGINE_HYPOTHESIS_PROFILE=random
# (or pytest's --hypothesis-profile random, which wins) picks it.
settings.register_profile("random", parent=settings.get_profile("default"))
PROFILE = os.environ.get("ENGINE_HYPOTHESIS_PROFILE", "ci")
if PROFILE not in ("ci", "random"):
    raise pytest.UsageError(f"ENGINE_HYPOTHESIS_PROFILE: expected 'ci' or 'random', got {PROFILE!r}")
settings.load_profile(PROFILE)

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
