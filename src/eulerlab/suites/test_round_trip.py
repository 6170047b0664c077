"""The round-trip family of the property catalogue."""

import pytest

from eulerlab.properties import PropertyResult
from eulerlab.properties.pytest_plugin import assert_holds


@pytest.mark.eulerlab_property("round-trip")
def test_round_trip(property_result: PropertyResult) -> None:
    """compose(decompose(R)) == R (reference compose), to 1e-6."""
    assert_holds(property_result)


@pytest.mark.eulerlab_property("round-trip-angles")
def test_round_trip_angles(property_result: PropertyResult) -> None:
    """decompose(compose(a)) is in the class of a (compared as rotations)."""
    assert_holds(property_result)
