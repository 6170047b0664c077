"""Every transport under the same finite-run rules (issue 21, item 7): a ``lib:`` function that
hangs in C, and ``exec:`` programs that exit at their fifth request, die on every third, write
half a line and stall, stop reading their input, or take 0.5 s a request, each end in a JSON
report within twice the check's budget plus start-up, the report saying what was cut short and
why; an eulerlab killed with SIGKILL leaves neither its worker (stuck in a hung call) nor its
``exec:`` program behind; SIGTERM stops a check of an ``exec:`` program. Real processes and a
real compiled library throughout (see tests/faulty/_protocol_program.py)."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from eulerlab.properties._clock import STARTUP_ROOM, TIMEOUT_ROOM
from eulerlab.targets import NotRun, RunDeadline, run_deadline, using_deadline
from eulerlab.targets._limits import DeathBudget, call_end
from tests._runs import WAITS, alive, build_library, check_report, children_of, stop_with, wait_for

ROOT = Path(__file__).resolve().parents[1]
PROGRAM = ROOT / "tests" / "faulty" / "_protocol_program.py"
#: loading the target and writing the report, on a busy 2-core machine
LOADING = 5.0

# ZYX decompose by the textbook formulas, except that it sleeps in C for good on a matrix whose
# last entry is below -0.5 (about a quarter of random rotations; not the identity eulerlab tries
# when it loads the library): a signal ends each sleep() early and the loop sleeps again, so only
# killing the worker stops it. Before issue 21 a check of it ran for over 120 s with no report.
HANG_SOURCE = r"""
#include <math.h>
#include <unistd.h>
void decompose(const double *r, double *a) {
    if (r[8] < -0.5) for (;;) sleep(1);
    a[0] = atan2(r[3], r[0]); a[1] = asin(-r[6]); a[2] = atan2(r[7], r[8]);
}
"""


@pytest.fixture(scope="module")
def hanging_library(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_library(tmp_path_factory.mktemp("hang-lib"), "hang", HANG_SOURCE)


def _exec(mode: str, pid_file: Path | None = None) -> str:
    return f"exec:{sys.executable} {PROGRAM} {mode}" + (f" {pid_file}" if pid_file else "")


# (id, program mode or None for the lib:, --budget, --timeout, texts of which the report must hold one)
CASES = [
    ("lib-sleeps-in-c", None, 1.0, 0.3, ("the worker was killed", "the check ran out of time")),
    ("exec-exits-at-its-fifth-request", "exit-at-5", 1.0, 0.3, ("exit status 0",)),
    ("exec-dies-on-every-third-request", "die-every-3", 1.0, 0.3, ("exit status 1",)),
    ("exec-writes-half-a-line-and-stalls", "half-line", 1.0, 0.3, ("did not answer within",)),
    ("exec-stops-reading-its-input", "stop-reading", 1.0, 0.3, ("did not answer within", "stopped reading its input")),
    ("exec-takes-half-a-second-per-request", "slow", 0.5, 0.7, ("the check ran out of time",)),
]


@WAITS
@pytest.mark.parametrize("mode, budget, timeout, texts", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_a_misbehaving_target_ends_in_a_report_within_twice_its_budget(
        hanging_library: Path, tmp_path: Path, mode: str | None, budget: float, timeout: float,
        texts: tuple[str, ...]) -> None:
    spec = f"lib:{hanging_library}" if mode is None else _exec(mode)
    t0 = time.monotonic()
    code, printed, data = check_report(spec, tmp_path, "--seq", "ZYX", budget=str(budget), timeout=str(timeout))
    seconds = time.monotonic() - t0
    bound = 2 * (budget + TIMEOUT_ROOM * timeout) + STARTUP_ROOM + LOADING
    assert seconds < bound, f"the check took {seconds:.1f} s, expected < {bound:.1f} s (twice its budget + start-up)"
    assert data is not None, f"no JSON report was written (exit {code}); the output:\n{printed[-2000:]}"
    assert code in (1, 3), f"expected exit 1 (a failure) or 3 (incomplete), never a pass; got {code}"
    everything = repr(data)
    assert any(t in everything for t in texts), f"expected the report to say one of {texts}; got {everything[:1500]}"
    unrun = [p for p in data["properties"] if p["status"] == "not-run" or p["rows_not_run"]]
    if data["cut_short"]:  # what the deadline cut: named, with why, and those rows are not run, never passes
        names = ", ".join(p["name"] for p in unrun)
        assert all("ran out of time" in line and "properties not run or cut short" in line
                   for line in data["cut_short"]), f"cut_short must say what and why, got {data['cut_short']}"
        assert unrun and data["incomplete"], f"a cut-short check must report rows not run, got {names!r}"
        assert all(p["name"] in " ".join(data["cut_short"]) for p in unrun if "ran out of time" in p["detail"]), \
            f"every row the deadline left unrun must be named in cut_short: {names} vs {data['cut_short']}"
        assert "cut short" in printed, f"the terminal report must say the check was cut short: {printed[-1500:]}"
    for p in unrun:  # each row not run says why
        assert p["status"] != "pass" or p["rows_run"], f"{p['name']}: a row with nothing run passed: {p}"
        assert "not run" in p["detail"], f"{p['name']}: a row not run must say why, got {p['detail']!r}"


# -- eulerlab killed --------------------------------------------------------------------------------

def _check(spec: str, tmp_path: Path, name: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-m", "eulerlab.cli", "check", spec, "--seq", "ZYX", "--timeout", "1000",
                             "--json", str(tmp_path / f"{name}.json")], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)


@WAITS
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG and /proc are Linux's")
def test_a_killed_eulerlab_leaves_no_worker_and_no_program_behind(tmp_path: Path) -> None:
    pid_file = tmp_path / "program.pid"
    hung = _check(str(ROOT / "tests" / "faulty" / "hang_always.py"), tmp_path, "hung")  # hangs on its first call
    stalled = _check(_exec("stop-reading", pid_file), tmp_path, "stalled")  # stops reading after 2 requests
    try:
        wait_for(lambda: children_of(hung.pid, b"eulerlab.targets._worker_main") and pid_file.exists(), 60)
        time.sleep(2.0)  # the worker is in its hung call, the program stalled
        workers = children_of(hung.pid, b"eulerlab.targets._worker_main")
        programs = [int(v) for v in pid_file.read_text().split()] if pid_file.exists() else []
        assert workers and programs and all(map(alive, workers + programs)), \
            f"expected a worker and a program running, got {workers} and {programs}"
        assert hung.poll() is None and stalled.poll() is None, "both checks should still be waiting"
        hung.kill()
        stalled.kill()
        t0 = time.monotonic()
        wait_for(lambda: not any(map(alive, workers + programs)), 10)
        seconds = time.monotonic() - t0
    finally:
        for proc in (hung, stalled):
            if proc.poll() is None:
                proc.kill()
            proc.wait()
    left = [p for p in workers + programs if alive(p)]
    assert not left, f"processes outlived the eulerlab killed with SIGKILL after {seconds:.1f} s: {left} " \
                     f"(workers {workers}, programs {programs})"
    assert seconds < 5, f"the worker and the program took {seconds:.1f} s to follow eulerlab, expected < 5 s"


@WAITS
def test_sigterm_stops_a_check_of_a_program(tmp_path: Path) -> None:
    """A SIGTERM used to read as the exec: program's own SystemExit (a row failure) and be lost."""
    pid_file = tmp_path / "program.pid"
    proc = subprocess.Popen([sys.executable, "-X", "faulthandler", "-m", "eulerlab.cli", "check",
                             _exec("slow", pid_file), "--seq", "ZYX", "--timeout", "5", "--budget", "100"], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    err, seconds = stop_with(proc, signal.SIGTERM, ready=pid_file.exists, settle=1.5, timeout=20)  # mid-request
    assert proc.returncode == 143, f"expected exit 143 (terminated), got {proc.returncode}: {err.decode()[-1500:]}"
    assert seconds < 5, f"SIGTERM took {seconds:.1f} s to stop the check"
    programs = [int(v) for v in pid_file.read_text().split()]
    wait_for(lambda: not any(map(alive, programs)), 5)
    assert not any(map(alive, programs)), f"the program outlived the terminated check: {programs}"


# -- the rules themselves ---------------------------------------------------------------------------

def test_a_call_after_the_deadline_is_not_made() -> None:
    with run_deadline(0.05, "the test's time ran out"):
        time.sleep(0.1)
        with pytest.raises(NotRun, match="^not run: the test's time ran out$"):
            call_end(1.0)
    assert call_end(1.0)[1] is None, "outside the block there is no deadline"


def test_the_earlier_deadline_wins() -> None:
    with run_deadline(100.0, "outer") as outer, run_deadline(math.inf, "none") as inner:
        assert inner is outer and outer is not None, f"an infinite inner deadline keeps the outer, got {inner}"
        end, run = call_end(1000.0)
        assert run is outer and end == outer.at, f"the call ends at the run's deadline, got {end} from {run}"
    with using_deadline(RunDeadline(at=time.monotonic() + 5, reason="r")):
        assert call_end(0.5)[1] is None, "a call that ends before the run's deadline keeps its own end"


@pytest.mark.parametrize("seconds", [0, -1.0, math.nan, "5"], ids=["zero", "negative", "nan", "string"])
def test_a_deadline_that_cannot_work_is_refused(seconds: object) -> None:
    with pytest.raises(ValueError, match="seconds > 0") as info, run_deadline(seconds, "r"):  # type: ignore[arg-type]
        pass
    assert repr(seconds) in str(info.value), f"the message must name {seconds!r}, got {info.value}"


@pytest.mark.parametrize("deaths, spent", [(0, False), (2, False), (3, True)], ids=["none", "two", "three"])
def test_the_death_budget_of_a_call(deaths: int, spent: bool) -> None:
    budget = DeathBudget(per_call=3, strict_after=12)
    with budget.call():
        for _ in range(deaths):
            budget.died()
        with budget.call():  # a part of the same call
            assert budget.spent() is spent, f"{deaths} deaths in a call of 3: spent should be {spent}"
    assert not budget.spent(), "outside a call nothing is spent"


def test_the_death_budget_turns_strict() -> None:
    budget = DeathBudget(per_call=3, strict_after=2)
    budget.died()
    budget.died()
    with budget.call():
        budget.died()
        assert budget.spent(), f"after {budget.deaths - 1} deaths in all (strict after 2), one death ends a call"


@pytest.mark.parametrize("kwargs", [{"per_call": 0}, {"strict_after": -1}, {"per_call": 1.5}],
                         ids=["per-call-zero", "strict-negative", "per-call-float"])
def test_a_death_budget_that_cannot_work_is_refused(kwargs: dict[str, object]) -> None:
    with pytest.raises(ValueError, match=">= 1"):
        DeathBudget(**kwargs)  # type: ignore[arg-type]
