"""The property suites, one file per family: ``pytest properties --impl TARGET [--seq SEQ]``.

The eulerlab pytest plugin (installed with eulerlab) provides ``--impl`` and the
``property_result`` fixture; see :mod:`eulerlab.properties.pytest_plugin`.
"""
