"""Fault injection, numeric options (issue 25): every number a command takes is validated before
the work starts. A value out of range is one line naming the option, the value and what is
allowed, and exit 2 (never a traceback, an allocation of terabytes, or a run whose every call then
fails); ``inf`` means "no limit" where that is natural (time limits), and works."""

from __future__ import annotations

import math
import re
from io import StringIO
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console

from eulerlab import compose
from eulerlab.cli import main
from eulerlab.properties import CheckOptions, check

CORPUS = Path(__file__).parent / "corpus"
SCALAR = str(CORPUS / "correct_zyx_scalar.py")


@pytest.fixture(scope="module")
def m_npy(tmp_path_factory: pytest.TempPathFactory) -> str:
    path = tmp_path_factory.mktemp("options") / "m.npy"
    np.save(path, compose(np.random.default_rng(2).uniform(-1, 1, (3, 3)), "ZYX"))
    return str(path)


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv, console=Console(file=StringIO(), width=200))
    return code, capsys.readouterr().err


REFUSED = [
    # (argv, the message must hold)
    (["posterior", "{m}", "--seq", "ZYX", "--sigma", "1e300"], r"--sigma must be a number in \[1e-150, 1e\+150\]"),
    (["posterior", "{m}", "--seq", "ZYX", "--sigma", "1e13"], r"sigma must be a number in \[1e-07, 1e\+12\]"),
    (["posterior", "{m}", "--seq", "ZYX", "--sigma", "1e-300"], r"--sigma must be a number in \[1e-150, 1e\+150\]"),
    (["posterior", "{m}", "--seq", "ZYX", "--sigma", "0.01", "--target-ess", "1e12"],
     r"target_ess must be a number in \[0, 8388608\]"),
    (["posterior", "{m}", "--seq", "ZYX", "--sigma", "0.01", "--samples", "100000000000"],
     r"n_samples must be <= 8388608"),
    (["posterior", "{m}", "--seq", "ZYX", "--sigma", "0.01", "--max-seconds", "nan"], r"max_seconds must be"),
    (["posterior", "{m}", "--seq", "ZYX", "--sigma", "0.01", "--max-seconds", "-1"], r"max_seconds must be"),
    (["check", SCALAR, "--budget", "nan"], r"--budget .*must be a real number > 0"),
    (["check", SCALAR, "--budget", "-1"], r"--budget .*must be a real number > 0"),
    (["check", SCALAR, "--timeout", "nan"], r"--timeout must be"),
    (["check", SCALAR, "--timeout", "-1"], r"--timeout must be"),
    (["check", SCALAR, "--timeout", "0"], r"--timeout must be"),
    (["fit", "{m}", "--seq", "ZYX", "--sigma", "1e308"], r"--sigma must be a number in \[1e-150, 1e\+150\]"),
    (["fit", "{m}", "--seq", "ZYX", "--sigma", "1e-308"], r"--sigma must be a number in \[1e-150, 1e\+150\]"),
    (["fit", "{m}", "--seq", "ZYX", "--loss", "huber", "--scale", "1e308"], r"--scale must be a number in"),
    (["fit", "{m}", "--seq", "ZYX", "--sigma", "inf"], r"--sigma must be a finite real number > 0, got inf"),
    (["explore", "--seq", "ZYX", "--middle", "1e308"], r"--middle must be a finite angle within one turn"),
    (["explore", "--seq", "ZYX", "--middle", "89.9"], r"within one turn.*for degrees add --degrees"),
    (["explore", "--seq", "ZYX", "--middle", "1e20", "--degrees"], r"\[-360, 360\] degrees"),
    (["matrix", "--workers", "100000000", "--only", "scipy"], r"--workers must be a number of processes from 1"),
    (["matrix", "--workers", "0", "--only", "scipy"], r"--workers must be a number of processes from 1"),
]


@pytest.mark.parametrize(("argv", "message"), REFUSED, ids=[" ".join(a[:1] + a[-2:]) for a, _ in REFUSED])
def test_a_bad_number_is_one_line_and_exit_2(argv: list[str], message: str, m_npy: str,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    code, err = _run([a.format(m=m_npy) for a in argv], capsys)
    lines = err.strip().splitlines()
    assert code == 2, f"expected exit 2, got {code}; stderr: {err}"
    assert len(lines) == 1 and lines[0].startswith("error: "), f"expected one error line, got {lines}"
    assert re.search(message, lines[0]), f"expected {message!r} in {lines[0]!r}"


@pytest.mark.parametrize("budget", [1e308, math.inf], ids=["1e308", "inf"])
def test_a_budget_past_any_clock_runs_the_whole_sweep(budget: float) -> None:
    """``--budget 1e308`` once overflowed converting the affordable samples to an int: now it is
    "no time limit", and a scalar target gets the whole sweep, as a batched one does."""
    report = check(SCALAR, "ZYX", CheckOptions(budget=budget, sweep=300))
    runs = {p.name: p.rows_run for p in report.results if "[" in p.name}  # the sampled cases
    assert runs and set(runs.values()) == {300}, f"expected the whole 300-sample sweep per case, got {runs}"


@pytest.mark.parametrize("seqs", ["ZYX", ("ZYX",), ["ZYX", "xyz"]], ids=["str", "tuple", "list"])
def test_check_seqs_takes_one_sequence_as_a_string(seqs: str | tuple[str, ...] | list[str]) -> None:
    """``check(spec, seqs="ZYX")`` once checked Z, Y and X (a string is a sequence of letters)."""
    report = check("eulerlab", seqs)
    checked = sorted({p.seq for p in report.results})
    expected = sorted([seqs] if isinstance(seqs, str) else seqs)
    assert checked == expected, f"expected the conventions {expected}, checked {checked}"


def test_an_unlimited_timeout_is_no_limit(capsys: pytest.CaptureFixture[str]) -> None:
    """``--timeout inf`` once made every call fail (the worker's timer refused inf)."""
    code, err = _run(["check", SCALAR, "--timeout", "inf", "--budget", "1"], capsys)
    assert code == 0, f"expected a correct scalar target to pass with no time limit, got exit {code}: {err}"
