"""The checks of the corpus that several test files read, run once per test session.

A check of a corpus member takes a few seconds (its isolated worker runs the whole catalogue), and
test_properties, test_root_causes and test_report all read the reports of the same members. Each
report is computed by the first xdist worker that asks for it, under a lock file in the session's
shared temporary folder, and pickled there for the others; without xdist it is kept in memory.

The options are those of :data:`CORPUS_OPTIONS`: the quick budget every one of the corpus's bugs is
caught within (tests/test_properties.py asserts each one), a larger one in ``make test-all``.
"""

from __future__ import annotations

import functools
import os
import pickle
from pathlib import Path

import pytest

from eulerlab.properties import CheckOptions, CheckReport, check
from tests._runs import made_once

CORPUS = Path(__file__).parent / "corpus"

#: the corpus members with a planted misreading, name -> (kinds of root cause expected, the
#: convention identified, the direction of the causes other than "disagree")
PLANTED = {
    "bug_declared_wrong": ({"convention"}, "XYZ", "both"),
    "bug_transposed": ({"transpose", "disagree"}, "zyz", "compose"),
    "bug_degrees_compose": ({"degrees"}, "ZYX", "compose"),
    "bug_angles_reversed": ({"order"}, "ZYX", "both"),
    "bug_passive_degrees": ({"transpose", "degrees"}, "YZX", "both"),
    "bug_extrinsic_lock_band": ({"convention"}, "zyx", "both"),
    "bug_q_layout": ({"layout"}, "ZYX", "both"),
    "bug_q_jpl": ({"handedness"}, "ZYX", "both"),
    "bug_q_extrinsic": ({"convention"}, "xyz", "both"),
}

#: the options of every shared corpus check: for the quick profile of `make test` 1 s per convention
#: (a scalar member's sweep is what 0.8 s of calls allows) and 30 shrinking steps a finding (at 80,
#: shrinking was 53% of a member's check: 8.8 CPU-s for five members, 7.2 at 40, 4.1 at none;
#: measured 2026-12-25); 3 s and 80 steps for the ci and longer profiles
_QUICK = os.environ.get("HYPOTHESIS_PROFILE") == "quick"
CORPUS_OPTIONS = CheckOptions(sweep=4000, budget=1.0 if _QUICK else 3.0, shrink_examples=30 if _QUICK else 80)


@functools.cache
def _folder() -> Path | None:
    """The folder the xdist workers of this session share, or None without xdist."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    root = os.environ.get("EULERLAB_TEST_SHARED")
    if worker is None or root is None:
        return None
    folder = Path(root) / "corpus-reports"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@functools.cache
def corpus_report(name: str) -> CheckReport:
    """The check of tests/corpus/``name``.py with :data:`CORPUS_OPTIONS`, once per test session."""
    folder = _folder()
    if folder is None:
        return _check(name)
    report: CheckReport = pickle.loads(made_once(folder / f"{name}.pickle", lambda: pickle.dumps(_check(name))))
    return report


def _check(name: str) -> CheckReport:
    path = CORPUS / f"{name}.py"
    if not path.is_file():
        pytest.fail(f"no corpus member {name!r}: expected {path}")
    return check(str(path), options=CORPUS_OPTIONS)
