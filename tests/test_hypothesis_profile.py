"""The Hypothesis profile tests/conftest.py loads: by default ("ci") every run draws the
same cases and keeps no example database, so a clean clone fuzzes what CI fuzzed."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st


def test_property_tests_draw_the_same_cases_each_run():
    if settings.get_current_profile_name() == "random":
        pytest.skip("a randomised run (ENGINE_HYPOTHESIS_PROFILE=random or --hypothesis-profile random)")
    assert settings.default.derandomize and settings.default.database is None
    runs: list[list[int]] = []

    @settings(max_examples=25)
    @given(st.integers(0, 2**62))
    def draw(x: int) -> None:
        runs[-1].append(x)

    for _ in range(2):
        runs.append([])
        draw()
    assert runs[0] == runs[1] and len(set(runs[0])) > 10
