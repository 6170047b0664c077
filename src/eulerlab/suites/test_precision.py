"""The precision family of the property catalogue."""

import pytest

from eulerlab.properties import PropertyResult
from eulerlab.properties.pytest_plugin import assert_holds


@pytest.mark.eulerlab_property("precision")
def test_precision(property_result: PropertyResult) -> None:
    """round-trip error within 4e-15 (counted where it is below 1e-6)."""
    assert_holds(property_result)


@pytest.mark.eulerlab_property("compose-precision")
def test_compose_precision(property_result: PropertyResult) -> None:
    """compose within 4e-15 of the exact rotation (counted where below 1e-6)."""
    assert_holds(property_result)
