"""The uniqueness family of the property catalogue."""

import pytest

from eulerlab.properties import PropertyResult
from eulerlab.properties.pytest_plugin import assert_holds


@pytest.mark.eulerlab_property("deterministic")
def test_deterministic(property_result: PropertyResult) -> None:
    """decompose is a function of R only (same R, same angles, any batch order)."""
    assert_holds(property_result)


@pytest.mark.eulerlab_property("lock-split")
def test_lock_split(property_result: PropertyResult) -> None:
    """at the exact lock one split policy is applied consistently."""
    assert_holds(property_result)
