"""The robustness suite, run from a clone: ``pytest properties --impl TARGET`` (its home is
:mod:`eulerlab.suites`, which an install runs as ``pytest --pyargs eulerlab.suites --impl TARGET``)."""

from eulerlab.suites.test_robustness import (  # noqa: F401 - collected by pytest from here
    test_input_kinds,
    test_no_mutation,
    test_non_finite,
    test_non_orthogonal,
    test_non_rotation,
)
