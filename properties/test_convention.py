"""The convention suite, run from a clone: ``pytest properties --impl TARGET`` (its home is
:mod:`eulerlab.suites`, which an install runs as ``pytest --pyargs eulerlab.suites --impl TARGET``)."""

from eulerlab.suites.test_convention import (  # noqa: F401 - collected by pytest from here
    test_compose_convention,
    test_decompose_convention,
)
