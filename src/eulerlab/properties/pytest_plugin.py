"""pytest plugin: run the property catalogue as ordinary tests.

``pytest --pyargs eulerlab.suites --impl TARGET [--seq SEQ]`` (after ``pip install eulerlab pytest``)
or, from a clone, ``pytest properties --impl TARGET`` runs the suites (:mod:`eulerlab.suites`, one
file per family) against TARGET (a file, ``module:attr`` or adapter name), one test per property, case
and convention, with ids such as ``test_round_trip[ZYX-near-lock]``. The plugin is loaded only when a
run asks for it (``_eulerlab_pytestplugin``, the entry point). A suite declares what it checks
with a marker and asks for the ``property_result`` fixture::

    @pytest.mark.eulerlab_property("round-trip")
    def test_round_trip(property_result):
        assert_holds(property_result)

The whole catalogue runs once per convention (cached for the session); each test reports its row.
A failure that a root cause explains (the implementation follows another convention than it
declares; see :mod:`eulerlab.properties._root_causes`) says so first.
"""

from __future__ import annotations

from dataclasses import replace

import pytest

from ..targets import Target, TargetError, load_target
from ._catalogue import Property
from ._replay import catalogue_entry
from ._results import CheckReport, PropertyResult
from ._runner import CheckOptions, check, default_seqs

__all__ = ["assert_holds"]


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("eulerlab", "eulerlab property suites")
    group.addoption("--impl", metavar="TARGET", help="the Euler implementation the properties/ suites check")
    group.addoption("--seq", metavar="SEQ", help="the convention to check (default: declared / all offered)")
    group.addoption("--impl-sweep", type=int, default=20_000, metavar="N",
                    help="samples per case for batched implementations (default 20000)")
    group.addoption("--impl-budget", type=float, default=12.0, metavar="S",
                    help="seconds per convention for scalar implementations (default 12)")


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "eulerlab_property(name): a property-suite test for property `name`")


_TARGET = pytest.StashKey[Target | None]()
_RESULTS = pytest.StashKey[dict[str, dict[str, PropertyResult]]]()


def _target(config: pytest.Config) -> Target | None:
    if _TARGET not in config.stash:
        spec = config.getoption("--impl")
        target = None
        if spec:
            try:
                target = load_target(spec, seq=config.getoption("--seq"))
            except TargetError as exc:
                raise pytest.UsageError(f"--impl {spec}: {exc}") from None
        config.stash[_TARGET] = target
    return config.stash[_TARGET]


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "property_result" not in metafunc.fixturenames:
        return
    marker = metafunc.definition.get_closest_marker("eulerlab_property")
    if marker is None:
        raise pytest.UsageError(f"{metafunc.definition.nodeid} needs @pytest.mark.eulerlab_property(name)")
    name = marker.args[0]
    try:
        entry = catalogue_entry(name)
    except ValueError as exc:
        raise pytest.UsageError(f"{metafunc.definition.nodeid}: {exc}") from None
    target = _target(metafunc.config)
    if target is None:
        metafunc.parametrize("property_result", [pytest.param(None, marks=pytest.mark.skip(
            reason="no implementation given: pass --impl TARGET"))], ids=["no-impl"])
        return
    params, ids = [], []
    for seq in default_seqs(target):
        conv = target.for_seq(seq).conv if seq != target.seq else target.conv
        if not isinstance(entry, Property):  # a fixed-input property: one row per convention
            params.append((seq, entry.name))
            ids.append(seq)
            continue
        for case_name in entry.cases:
            if entry.case_table()[case_name].applies_to(conv):
                params.append((seq, f"{entry.name}[{case_name}]"))
                ids.append(f"{seq}-{case_name}")
    metafunc.parametrize("property_result", params, ids=ids, indirect=True)


@pytest.fixture
def property_result(request: pytest.FixtureRequest) -> PropertyResult:
    """The result of the requested property on the requested convention (``--impl``)."""
    seq, label = request.param
    config = request.config
    target = _target(config)
    assert target is not None  # parametrisation skipped otherwise
    cache = config.stash.setdefault(_RESULTS, {})
    if seq not in cache:
        opts = CheckOptions(sweep=config.getoption("--impl-sweep"), budget=config.getoption("--impl-budget"))
        t = target if seq == target.seq else target.for_seq(seq)
        cache[seq] = {r.name: _with_root_cause(report, r) for report in [check(t, [seq], opts)] for r in report.results}
    return cache[seq][label]


def _with_root_cause(report: CheckReport, r: PropertyResult) -> PropertyResult:
    """A failing row, its detail led by the root cause of its convention (if one was found)."""
    causes = [c for c in report.root_causes if c.seq == r.seq and c.kind != "disagree"] or \
        [c for c in report.root_causes if c.seq == r.seq]
    if r.status != "fail" or not causes:
        return r
    c = causes[0]
    outcome = "passes" if r.family in c.families else "still fails"
    said = "" if c.detail in r.detail else f": {c.detail}"  # the convention rows name it already
    reading = c.reading or c.convention or r.seq
    return replace(r, detail=f"root cause: {c.kind}{said}; read as {reading}, the {r.family} family {outcome}. "
                             f"{r.detail}")


def assert_holds(result: PropertyResult) -> None:
    """Skip for a skipped property; fail with the counterexample and the reproduction for a
    failure, and for a property none of whose rows ran (a not-run property is no pass)."""
    if result.status == "skip":
        pytest.skip(result.detail)
    if result.status == "not-run":
        pytest.fail(f"{result.family}/{result.name} [{result.seq}]: not run: {result.detail}", pytrace=False)
    if result.status == "fail":
        cx = result.counterexample or {}
        pytest.fail(
            f"{result.family}/{result.name} [{result.seq}] ({result.severity}): {result.detail}\n"
            f"  counterexample: {cx.get('input')}\n  output: {cx.get('output')}, error {cx.get('error')}\n"
            f"  reproduce: {result.repro}",
            pytrace=False,
        )
