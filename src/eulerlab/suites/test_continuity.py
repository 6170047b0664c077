"""The continuity family of the property catalogue."""

import pytest

from eulerlab.properties import PropertyResult
from eulerlab.properties.pytest_plugin import assert_holds


@pytest.mark.eulerlab_property("continuity")
def test_continuity(property_result: PropertyResult) -> None:
    """Along geodesics through and near the lock, angles move only by class moves (non-canonical otherwise)."""
    assert_holds(property_result)
