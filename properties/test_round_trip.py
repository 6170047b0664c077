"""The round-trip suite, run from a clone: ``pytest properties --impl TARGET`` (its home is
:mod:`eulerlab.suites`, which an install runs as ``pytest --pyargs eulerlab.suites --impl TARGET``)."""

from eulerlab.suites.test_round_trip import (  # noqa: F401 - collected by pytest from here
    test_round_trip,
    test_round_trip_angles,
)
