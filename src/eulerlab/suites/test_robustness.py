"""The robustness family of the property catalogue."""

import pytest

from eulerlab.properties import PropertyResult
from eulerlab.properties.pytest_plugin import assert_holds


@pytest.mark.eulerlab_property("non-orthogonal")
def test_non_orthogonal(property_result: PropertyResult) -> None:
    """1e-12 non-orthogonality gives finite angles of the nearest rotation."""
    assert_holds(property_result)


@pytest.mark.eulerlab_property("input-kinds")
def test_input_kinds(property_result: PropertyResult) -> None:
    """Lists, float32, Fortran-ordered, read-only and strided arrays give the same answers."""
    assert_holds(property_result)


@pytest.mark.eulerlab_property("non-finite")
def test_non_finite(property_result: PropertyResult) -> None:
    """NaN or inf in: NaN out, or a ValueError; never finite angles."""
    assert_holds(property_result)


@pytest.mark.eulerlab_property("non-rotation")
def test_non_rotation(property_result: PropertyResult) -> None:
    """Reflections: a ValueError or NaN; far-from-orthogonal matrices: a ValueError, NaN or the nearest rotation."""
    assert_holds(property_result)


@pytest.mark.eulerlab_property("no-mutation")
def test_no_mutation(property_result: PropertyResult) -> None:
    """compose and decompose leave their input arrays untouched."""
    assert_holds(property_result)
