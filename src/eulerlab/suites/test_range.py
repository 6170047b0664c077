"""The range family of the property catalogue."""

import pytest

from eulerlab.properties import PropertyResult
from eulerlab.properties.pytest_plugin import assert_holds


@pytest.mark.eulerlab_property("range")
def test_range(property_result: PropertyResult) -> None:
    """outputs lie in the declared ranges (default: the canonical box)."""
    assert_holds(property_result)
