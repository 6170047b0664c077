"""The conformance matrix run in parallel (one job per adapter x convention cell, in spawned
processes) finds what the serial run finds, in the same order; a cell whose process dies costs
only that cell."""

from __future__ import annotations

import dataclasses
import functools
import os
import pickle
from pathlib import Path
from typing import Any

import pytest

from eulerlab.conformance import _matrix as matrix_module
from eulerlab.conformance._matrix import Matrix, run_matrix
from eulerlab.properties import CheckOptions, PropertyResult
from eulerlab.properties._results import CheckReport
from tests._runs import made_once

#: sweep == min_samples: scalar adapters get the same samples however long their calls take
#: (the time budget would otherwise buy a machine-load-dependent number of them)
SMALL = CheckOptions(sweep=300, min_samples=300, budget=0.5, shrink_examples=20)
#: for the tests of cells whose process dies: they assert which cells come back, not what the cells
#: find, and a cell's cost is mostly its sweep and its shrinks (pyglm: 1.8 CPU-s with SMALL, 0.6 with this)
DYING_OPTIONS = dataclasses.replace(SMALL, sweep=50, min_samples=50, shrink_examples=1)
NAMES = ["eulerlab", "pyglm", "transforms3d"]  # 49 cells
QUICK_NAMES = ["pyglm", "numpy-quaternion"]  # 2 cells: a scalar and a batched adapter
#: the job function of the real cells, as imported (in the test process and in each pool process)
REAL_CELL = matrix_module._run_cell
DYING = ("pyglm", "xyz")  # pyglm offers this one convention
MARKER_ENV = "EULERLAB_TEST_DIE_ONCE_MARKER"


def _rows(rep: CheckReport) -> list[str]:
    """Each row's findings (repr: NaN-safe equality), as declared and as identified: what failed, how
    badly, of which kind, on how many samples. The shrunk counterexample's input (and the repro and
    detail text built from it) is left out: Hypothesis's shrink of the same failure was seen to stop at
    another minimal input under CI load (same worst error), which is not a different finding."""
    def row(r: PropertyResult) -> str:
        cx_error = None if r.counterexample is None else r.counterexample["error"]
        return repr((r.name, r.seq, r.status, r.family, r.max_error, r.detail.split(":")[0], r.severity, r.samples,
                     cx_error is None))
    return [row(r) for r in rep.results] + ["as identified: " + row(r) for r in rep.as_identified]


def _timeless_markdown(m: Matrix) -> str:
    """The Markdown's root causes and table (no throughput timings, no shrunk inputs: see :func:`_rows`)."""
    md = m.to_markdown()
    return md.partition("\nThroughput (")[0].partition("## Failures")[0]


@functools.cache
def serial_matrix(names: tuple[str, ...]) -> Matrix:
    """``run_matrix(names, SMALL, workers=1)``, once per test session: this module and
    tests/test_dask.py compare their runs with it. Under xdist the first worker that asks runs it
    and pickles it in the folder the workers share (tests/conftest.py), under a lock
    (:func:`tests._runs.made_once`); the others read it."""
    root = os.environ.get("EULERLAB_TEST_SHARED")
    if os.environ.get("PYTEST_XDIST_WORKER") is None or root is None:
        return run_matrix(list(names), SMALL, workers=1)
    folder = Path(root) / "matrix-serial"
    folder.mkdir(parents=True, exist_ok=True)
    made = made_once(folder / f"{'+'.join(names)}.pickle",
                     lambda: pickle.dumps(run_matrix(list(names), SMALL, workers=1)))
    matrix: Matrix = pickle.loads(made)
    return matrix


#: the tests of the serial run share its module fixture on one xdist worker
SERIAL_GROUP = pytest.mark.xdist_group("matrix-serial")


@pytest.fixture(scope="module", params=[pytest.param(QUICK_NAMES, id="2-cells"),
                                        pytest.param(NAMES, id="49-cells", marks=pytest.mark.slow)])
def names(request: pytest.FixtureRequest) -> list[str]:
    return list(request.param)


@pytest.fixture(scope="module")
def serial(names: list[str]) -> Matrix:
    return serial_matrix(tuple(names))


@SERIAL_GROUP
def test_two_workers_find_what_one_finds(serial: Matrix, names: list[str]) -> None:
    seen: list[tuple[str, int, int]] = []
    parallel = run_matrix(names, SMALL, workers=2, progress=lambda text, done, total: seen.append((text, done, total)))
    assert list(parallel.reports) == list(serial.reports) == names, \
        f"expected reports for {names} in that order, got {list(serial.reports)} / {list(parallel.reports)}"
    for name in names:
        one, two = serial.reports[name], parallel.reports[name]
        assert one.seqs == two.seqs, f"{name}: conventions {one.seqs} serially, {two.seqs} in parallel"
        a, b = _rows(one), _rows(two)
        assert len(a) == len(b), f"{name}: {len(a)} rows serially, {len(b)} in parallel"
        for x, y in zip(a, b, strict=True):
            assert x == y, f"{name}: serially\n{x}\nin parallel\n{y}"
        assert one.root_causes == two.root_causes and one.notes == two.notes, \
            f"{name}: root causes / notes differ: {one.root_causes} {one.notes} vs {two.root_causes} {two.notes}"
    assert _timeless_markdown(serial) == _timeless_markdown(parallel), "the Markdown differs beyond the timings"
    assert not parallel.failed_cells and not parallel.unavailable, (parallel.failed_cells, parallel.unavailable)
    cells = sum(len(serial.reports[n].seqs) for n in names)
    assert [(d, t) for _, d, t in seen] == [(i, cells) for i in range(1, cells + 1)], \
        f"expected one progress message per finished cell, 1..{cells} of {cells}; got {[(d, t) for _, d, t in seen]}"
    assert {text for text, _, _ in seen} == {f"{n} {s}" for n in names for s in serial.reports[n].seqs}, \
        "each progress message names one (library, seq) cell"


@SERIAL_GROUP
def test_throughput_is_samples_over_seconds(serial: Matrix) -> None:
    rep = serial.reports["pyglm"]
    samples, seconds = serial.throughput("pyglm")
    expected = sum(r.samples for r in rep.results) + sum(r.samples for r in rep.as_identified)
    assert samples == expected and samples > 0, f"expected {expected} samples, got {samples}"
    assert seconds == rep.seconds and seconds > 0, f"expected the report's {rep.seconds} s, got {seconds}"
    table = serial.to_markdown().split("\nThroughput (")[1].split("## Failures")[0]
    line = next(x for x in table.splitlines() if x.startswith("| pyglm |"))
    assert line == f"| pyglm | {samples:,} | {seconds:.1f} | {samples / seconds:,.0f} |", line


def _dying_cell(name: str, seq: str, options: CheckOptions) -> CheckReport:
    """The real job, except that the DYING cell's process exits at once (every time, or only the
    first time where the marker file named by MARKER_ENV does not exist yet)."""
    if (name, seq) == DYING:
        marker = os.environ.get(MARKER_ENV)
        if marker is None:
            os._exit(3)
        if not Path(marker).exists():
            Path(marker).write_text("died once")
            os._exit(3)
    return REAL_CELL(name, seq, options)


@pytest.mark.parametrize("once", [False, True], ids=["dies-every-time", "dies-once"])
def test_a_dying_cell_costs_only_that_cell(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, once: bool) -> None:
    names = QUICK_NAMES
    if once:
        monkeypatch.setenv(MARKER_ENV, str(tmp_path / "marker"))
    monkeypatch.setattr(matrix_module, "_run_cell", _dying_cell)
    m = run_matrix(names, DYING_OPTIONS, workers=2)
    assert list(m.reports) == names, f"expected reports for {names}, got {list(m.reports)}"
    for name in names[1:]:
        rep = m.reports[name]
        assert {r.seq for r in rep.results} == set(rep.seqs) and rep.results, \
            f"{name}: expected rows for each of {rep.seqs}, got {sorted({r.seq for r in rep.results})}"
    pyglm = m.reports["pyglm"]
    if once:
        assert (tmp_path / "marker").exists(), "the cell was expected to die on its first try"
        assert not m.failed_cells, f"a cell that died once is retried; got failed cells {m.failed_cells}"
        assert {r.seq for r in pyglm.results} == {DYING[1]}, f"the retried cell's rows: {pyglm.results}"
        return
    assert list(m.failed_cells) == ["pyglm"] and list(m.failed_cells["pyglm"]) == [DYING[1]], m.failed_cells
    reason = m.failed_cells["pyglm"][DYING[1]]
    assert "died twice" in reason, f"expected the reason to say the process died twice, got {reason!r}"
    assert pyglm.results == [], f"the dead cell has no rows; got {len(pyglm.results)}"
    md = m.to_markdown()
    assert f"pyglm {DYING[1]} (its process died twice" in md, md.split("## Failures")[0]
    data: dict[str, Any] = m.to_json()
    assert data["failed_cells"] == {"pyglm": {DYING[1]: reason}}, data["failed_cells"]


@pytest.mark.parametrize("workers", [0, -2, 1.5], ids=["zero", "negative", "fraction"])
def test_workers_must_be_a_positive_integer(workers: Any) -> None:
    with pytest.raises(ValueError, match=f"workers must be a positive integer .*got {workers!r}"):
        run_matrix(["pyglm"], SMALL, workers=workers)


def test_unknown_adapter_is_named() -> None:
    with pytest.raises(ValueError, match="unknown adapter 'no-such-lib'; expected one of .*pyglm"):
        run_matrix(["pyglm", "no-such-lib"], SMALL, workers=2)
