"""The property suites as pytest files, one per family, installed with eulerlab::

    pip install eulerlab pytest
    pytest --pyargs eulerlab.suites --impl my_euler.py [--seq ZYX]

Each test is one property, case and convention of the catalogue (``test_round_trip[ZYX-near-lock]``),
run by the pytest plugin (:mod:`eulerlab.properties.pytest_plugin`: ``--impl``, ``--seq``,
``--impl-sweep``, ``--impl-budget`` and the ``property_result`` fixture). The plugin is there only
when asked: a pytest run that names ``eulerlab.suites`` or passes one of its options; any other pytest
run in an environment with eulerlab installed sees neither its options nor its imports. A
repository's own folder of suites can import these tests (eulerlab's ``properties/`` does).
"""
