"""The coverage run's budget (conftest.py): with numba's JIT off, property tests draw a tenth
of their examples, through the place hypothesis keeps a test's settings."""

from __future__ import annotations

from conftest import UNCOMPILED_MIN_EXAMPLES, uncompiled_settings
from hypothesis import given, settings
from hypothesis import strategies as st


def test_the_hook_cuts_a_property_test_to_a_tenth_of_its_examples():
    seen = []

    @settings(max_examples=300, database=None)
    @given(st.integers(0, 10**9))
    def prop(x):
        seen.append(x)

    assert prop._hypothesis_internal_use_settings.max_examples == 300
    prop._hypothesis_internal_use_settings = uncompiled_settings(
        prop._hypothesis_internal_use_settings)
    prop()
    assert 0 < len(seen) <= 30


def test_small_budgets_keep_a_floor_and_never_grow():
    assert uncompiled_settings(settings(max_examples=20)).max_examples == UNCOMPILED_MIN_EXAMPLES
    assert uncompiled_settings(settings(max_examples=3)).max_examples == 3
    assert uncompiled_settings(settings(max_examples=1000)).max_examples == 100
