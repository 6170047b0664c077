"""The example database: a failure found once is tried again by the next check of the same target.

One target file goes through a bug's life: broken widely (the sweep finds it, and the counterexample
is kept), then broken only at that one input (a small sweep no longer draws it, but the kept input
still fails), then fixed (the kept input passes and is forgotten).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from eulerlab.cli import main
from eulerlab.properties import CheckOptions, ExampleStore, check, examples_folder, load_target

TARGET = '''
import numpy as np
import eulerlab

convention = "ZYX"
batched = True
WHERE = {where}


def compose(a):
    return eulerlab.compose(a, "ZYX")


def decompose(m):
    m = np.asarray(m, dtype=float)
    a = eulerlab.decompose(m, "ZYX")
    bad = WHERE(m[:, 0, 1])
    a[bad, 0] += 0.5
    return a
'''
EVERYWHERE = "lambda r01: r01 > 0.1"
NOWHERE = "lambda r01: r01 != r01"


def _write(path: Path, where: str) -> None:
    path.write_text(TARGET.format(where=where))


def _check(path: Path, tmp_path: Path, *options: str) -> dict:  # type: ignore[type-arg]
    out = tmp_path / "report.json"
    main(["check", str(path), "--samples", "40", "--seed", "5", "--budget", "30", "--json", str(out), *options])
    data: dict = json.loads(out.read_text())  # type: ignore[type-arg]
    return data


def _row(data: dict, name: str) -> dict:  # type: ignore[type-arg]
    row: dict = next(p for p in data["properties"] if p["name"] == name)  # type: ignore[type-arg]
    return row


def test_a_kept_failure_is_tried_again_until_it_is_fixed(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "narrow.py"
    _write(target, EVERYWHERE)
    first = _row(_check(target, tmp_path), "round-trip[haar]")
    assert first["status"] == "fail", f"the wide bug should fail round-trip[haar]: {first['detail']}"
    r01 = first["counterexample"]["input"][0][1]

    _write(target, f"lambda r01: r01 == {r01!r}")  # broken at the kept input only: no sample draws it
    without = _row(_check(target, tmp_path, "--no-examples"), "round-trip[haar]")
    assert without["status"] == "pass", f"40 samples should not hit one input: {without['detail']}"
    kept = _row(_check(target, tmp_path), "round-trip[haar]")
    assert kept["status"] == "fail", f"the kept input should still fail: {kept['detail']}"
    for said in ("1 of 1 inputs kept by earlier runs fail", "the 40 sampled inputs pass"):
        assert said in kept["detail"], f"expected {said!r} in {kept['detail']!r}"
    assert kept["counterexample"]["input"][0][1] == r01, "the kept input is the first run's counterexample, to the bit"
    assert kept["samples"] == 41, f"the kept input counts as a sample: {kept['samples']}"

    _write(target, NOWHERE)
    fixed = _row(_check(target, tmp_path), "round-trip[haar]")
    assert fixed["status"] == "pass", fixed["detail"]
    with load_target(str(target), isolate=False) as t:
        left = ExampleStore(examples_folder()).fetch(t, "round-trip[haar]", 4)
    assert not len(left), f"an input that passes again is forgotten, but {len(left)} are kept"
    capsys.readouterr()


def test_the_library_keeps_nothing_unless_asked(tmp_path: Path) -> None:
    target = tmp_path / "wide.py"
    _write(target, EVERYWHERE)
    report = check(str(target), options=CheckOptions(samples=40))
    assert any(r.status == "fail" for r in report.results)
    assert not examples_folder().exists(), "check() without `examples` should write no database"
    folder = tmp_path / "db"
    check(str(target), options=CheckOptions(samples=40, examples=str(folder)))
    with load_target(str(target), isolate=False) as t:
        kept = ExampleStore(folder).fetch(t, "round-trip[haar]", 4)
    assert kept.shape == (1, 4) and np.isfinite(kept).all(), f"one counterexample kept, got {kept!r}"
