"""The validity family of the property catalogue."""

import pytest

from eulerlab.properties import PropertyResult
from eulerlab.properties.pytest_plugin import assert_holds


@pytest.mark.eulerlab_property("orthonormal")
def test_orthonormal(property_result: PropertyResult) -> None:
    """compose(a) is orthonormal with det +1."""
    assert_holds(property_result)
