"""The convention family of the property catalogue."""

import pytest

from eulerlab.properties import PropertyResult
from eulerlab.properties.pytest_plugin import assert_holds


@pytest.mark.eulerlab_property("compose-convention")
def test_compose_convention(property_result: PropertyResult) -> None:
    """compose(a) is the rotation of the declared sequence (else: name the one it is)."""
    assert_holds(property_result)


@pytest.mark.eulerlab_property("decompose-convention")
def test_decompose_convention(property_result: PropertyResult) -> None:
    """decompose(R) gives angles of the declared sequence (else: name the one it gives)."""
    assert_holds(property_result)
