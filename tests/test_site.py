"""The documentation site says what the code does: every status, severity, root cause and property the
engine has is on the failures page, every page is in the site's navigation, and the docstrings'
examples run as doctests (``make docs`` builds the site itself, in CI, with warnings as errors)."""

from __future__ import annotations

import doctest
import importlib
import importlib.util
import inspect
import json
import re
import sys
import tempfile
import typing
from pathlib import Path

import pytest

from eulerlab.properties import FIXED_PROPERTIES, PROPERTIES, QUATERNION_FIXED, SEVERITIES, PropertyResult, RootCause
from eulerlab.properties._fixed import CONTINUITY

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FAILURES = (DOCS / "failures.md").read_text()


def _literal_values(cls: type, field: str) -> tuple[str, ...]:
    return typing.get_args(typing.get_type_hints(cls)[field])


@pytest.mark.parametrize("name", [p.name for p in PROPERTIES] + [p.name for p in FIXED_PROPERTIES]
                         + [CONTINUITY.name, "responsive"] + [p.name for p in QUATERNION_FIXED])
def test_every_property_is_on_the_failures_page(name: str) -> None:
    assert f"| `{name}` |" in FAILURES, f"docs/failures.md has no row for the property {name!r}"


@pytest.mark.parametrize("word", [*SEVERITIES, *_literal_values(PropertyResult, "status")])
def test_every_severity_and_status_is_defined_on_the_failures_page(word: str) -> None:
    assert f"| `{word}` |" in FAILURES, f"docs/failures.md does not define {word!r}"


def test_every_root_cause_kind_is_on_the_failures_page() -> None:
    doc = RootCause.__doc__ or ""
    kinds = re.findall(r'``"([a-z]+)"``', doc.split("Attributes:")[1].split("detail:")[0])
    assert set(kinds) == {"convention", "order", "transpose", "degrees", "disagree", "layout", "handedness"}, kinds
    named = {"convention": "another convention", "order": "angles in another order", "transpose": "transposed",
             "degrees": "degrees", "disagree": "disagree", "layout": "quaternion layout",
             "handedness": "JPL handedness"}
    missing = [k for k in kinds if f"| {named[k]} |" not in FAILURES]
    assert not missing, f"docs/failures.md lacks the root causes {missing}"


def test_every_page_is_in_the_navigation() -> None:
    nav = (ROOT / "mkdocs.yml").read_text()
    pages = sorted(str(p.relative_to(DOCS)) for p in DOCS.rglob("*.md"))
    missing = [p for p in pages if f": {p}" not in nav]
    assert not missing, f"mkdocs.yml's nav lacks {missing}"


#: the modules of the documented public functions (those of ``eulerlab``, ``eulerlab.fitting`` and
#: ``eulerlab.properties``, with ``ambiguity``, ``so3``, ``oracle`` and the strategies): their docstrings'
#: examples run as doctests
MODULES = ["eulerlab._rotations", "eulerlab.conventions", "eulerlab.ambiguity", "eulerlab.so3", "eulerlab.oracle",
           "eulerlab._identification", "eulerlab.fitting._fit", "eulerlab.fitting._vectors",
           "eulerlab.fitting._series", "eulerlab.fitting._posterior", "eulerlab.fitting._search",
           "eulerlab.fitting._plots", "eulerlab.io._readers", "eulerlab.properties._runner",
           "eulerlab.properties._lock_profile", "eulerlab.properties._plots", "eulerlab.properties._results",
           "eulerlab.properties._root_causes", "eulerlab.properties._replay", "eulerlab.properties._examples",
           "eulerlab.properties.strategies", "eulerlab.targets._load", "eulerlab.adapters.fixes"]
#: the packages whose public functions each carry an example
DOCUMENTED = ["eulerlab", "eulerlab.ambiguity", "eulerlab.so3", "eulerlab.oracle", "eulerlab.conventions",
              "eulerlab.fitting", "eulerlab.properties", "eulerlab.properties.strategies"]


@pytest.mark.parametrize("package", DOCUMENTED)
def test_every_public_function_has_arguments_and_an_example(package: str) -> None:
    mod = importlib.import_module(package)
    functions = {n: getattr(mod, n) for n in mod.__all__ if inspect.isfunction(getattr(mod, n))}
    docs = {n: inspect.getdoc(f) or "" for n, f in functions.items()}
    missing = {n: [part for part in ("Args:", "Returns:", "Examples:") if part not in docs[n]
                   and not (part == "Args:" and not inspect.signature(functions[n]).parameters)]
               for n in functions}
    missing = {n: parts for n, parts in missing.items() if parts}
    assert not missing, f"{package}: public functions without these sections: {missing}"


@pytest.mark.parametrize("module", MODULES)
def test_the_docstring_examples_run(module: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # the examples' mkdtemp() folders go with tmp_path
    mod = importlib.import_module(module)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = [t for t in finder.find(mod, module) if t.examples]
    assert tests, f"{module} has no docstring example"
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples in {module} failed (printed above)"


def _bench_docs() -> object:
    spec = importlib.util.spec_from_file_location("bench_docs", ROOT / "benchmarks" / "_docs.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def test_a_benchmark_writes_its_own_dated_section_of_the_performance_page(tmp_path: Path) -> None:
    import datetime

    docs: typing.Any = _bench_docs()
    page = tmp_path / "performance.md"
    page.write_text("# P\n\nbefore\n<!-- bench:x -->\nold figures\n<!-- /bench:x -->\nafter\n")
    docs.write_section("x", "make bench-x", "| a |\n|---|\n| 1 |", page=page, today=datetime.date(2026, 12, 22))
    text = page.read_text()
    assert "old figures" not in text and "before\n<!-- bench:x -->\n`make bench-x`, 2026-12-22, on " in text, text
    assert text.endswith("| 1 |\n<!-- /bench:x -->\nafter\n"), text
    with pytest.raises(ValueError, match=r"expected one <!-- bench:y --> ... <!-- /bench:y --> section"):
        docs.write_section("y", "make bench-y", "z", page=page)
    assert page.read_text() == text, "a page without the section's markers must be left as it was"


def test_a_benchmark_shows_each_figures_range_over_the_days_runs(tmp_path: Path) -> None:
    import datetime

    docs: typing.Any = _bench_docs()
    page, history = tmp_path / "performance.md", tmp_path / "history"
    page.write_text("<!-- bench:x -->\n<!-- /bench:x -->\n")
    columns = [docs.Column(key="ratio", header="ratio", fmt="{:.1f}x"),
               docs.Column(key="ms", header="ms", fmt="{:.0f}")]
    day = datetime.date(2026, 12, 22)
    runs = [({"a": {"ratio": 41.23, "ms": 8.2}, "b": {"ratio": 15.7}}, datetime.date(2026, 12, 21)),  # another day
            ({"a": {"ratio": 54.2, "ms": 9.4}, "b": {"ratio": 17.8}}, day),
            ({"a": {"ratio": 47.0, "ms": 8.9}, "b": {"ratio": 16.0}}, day)]
    for figures, when in runs:
        docs.publish("x", "make bench-x", figures, {"a": "first", "b": "second"}, columns, first="op",
                     note="Notes.", page=page, history=history, today=when)
    text = page.read_text()
    assert "2026-12-22, on " in text and "2 runs (each figure: its range over them)" in text, text
    assert "| op | ratio | ms |" in text, text
    assert "| first | 47.0x .. 54.2x | 9 |" in text, f"the day's two runs' ranges (8.9 and 9.4 ms show as 9):\n{text}"
    assert "| second | 16.0x .. 17.8x | - |" in text and text.rstrip().endswith("Notes.\n<!-- /bench:x -->"), text
    kept = json.loads((history / "x.json").read_text())
    assert [r["date"] for r in kept] == ["2026-12-21", "2026-12-22", "2026-12-22"], "every run is kept"


@pytest.mark.parametrize("name, command, page", [
    ("install", "make bench-install", "performance.md"), ("core", "make bench BENCH_ARGS=--docs", "performance.md"),
    ("isolation", "make bench-isolation BENCH_ARGS=--docs", "performance.md"),
    ("cli", "make bench-cli BENCH_ARGS=--docs", "performance.md"),
    ("dask", "make bench-dask BENCH_ARGS=--docs", "performance.md"),
    ("accuracy", "make accuracy BENCH_ARGS=--docs", "performance.md"),
    ("suites", "make bench-suites BENCH_ARGS=--docs", "performance.md"),
    ("languages", "make bench-languages BENCH_ARGS=--docs", "performance.md"),
    ("posterior", "make bench-posterior BENCH_ARGS=--docs", "tutorials/explore.md"),
    ("fit", "make bench-fit BENCH_ARGS=--docs", "tutorials/fit-matrices.md")])
def test_the_pages_hold_figures_the_benchmarks_wrote(name: str, command: str, page: str) -> None:
    text = (DOCS / page).read_text()
    section = text.split(f"<!-- bench:{name} -->")[1].split(f"<!-- /bench:{name} -->")[0]
    assert re.match(rf"\n`{re.escape(command)}`, \d{{4}}-\d\d-\d\d, on .+ cores", section), \
        f"the {name} section should start with the dated line its benchmark writes, got {section[:200]!r}"
