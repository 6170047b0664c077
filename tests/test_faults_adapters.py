"""Nothing lost, nothing destroyed: a foreign target that writes outside its outputs, stops reading
its input, floods its output or its stderr, or is given a timeout that cannot work, is reported
(as failures of the rows it did that on, or as a usage error), never silently and never by
hanging, crashing or swamping eulerlab. Real compiled libraries and real processes throughout."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import eulerlab
from eulerlab.properties import load_target
from eulerlab.targets._exec import STDERR_BYTES, ProcessAdapter, executable, format_numbers
from tests._runs import WAITS, alive, build_library, check_report, stop_with, wait_for

# ZYX by the textbook formulas; the bad functions misbehave only on rows whose first entry is
# exactly -1 (the check's exact-lock and boundary cases have such rows; the probes at load do not).
C_SOURCE = r"""
#include <math.h>
#include <stddef.h>
void decompose(const double *r, double *a) { a[0] = atan2(r[3], r[0]); a[1] = asin(-r[6]); a[2] = atan2(r[7], r[8]); }
static int bad(const double *r) { return r[0] == -1.0; }
void past_17(const double *r, double *a) { decompose(r, a); if (bad(r)) a[3 + 16] = 0.0; }
void past_100(const double *r, double *a) { decompose(r, a); if (bad(r)) a[3 + 99] = 0.0; }
void past_10000(const double *r, double *a) { decompose(r, a); if (bad(r)) a[3 + 9999] = 0.0; }
void before_1(const double *r, double *a) { decompose(r, a); if (bad(r)) a[-1] = 0.0; }
void before_5000(const double *r, double *a) { decompose(r, a); if (bad(r)) a[-5000] = 0.0; }
static int any_bad(const double *r, size_t n) { for (size_t i = 0; i < n; i++) if (bad(r + 9*i)) return 1; return 0; }
void n_ok(const double *r, double *a, size_t n) { for (size_t i = 0; i < n; i++) decompose(r + 9*i, a + 3*i); }
void n_past_1(const double *r, double *a, size_t n) { n_ok(r, a, n); if (any_bad(r, n)) a[3*n] = 0.0; }
void n_past_10000(const double *r, double *a, size_t n) { n_ok(r, a, n); if (any_bad(r, n)) a[3*n + 9999] = 0.0; }
void n_before_1(const double *r, double *a, size_t n) { n_ok(r, a, n); if (any_bad(r, n)) a[-1] = 0.0; }
"""

# symbol, batched, what the bad row's failure says
LIBRARY_CASES = [
    ("past_17", False, "17 doubles past the end of its 3-double output"),
    ("past_100", False, "100 doubles past the end of its 3-double output"),
    ("past_10000", False, "faulted writing past the output buffer, 10000 doubles past its 3-double output"),
    ("before_1", False, "1 double before the start of its 3-double output"),
    ("before_5000", False, "faulted writing before the output buffer, 5000 doubles before its 3-double output"),
    ("n_past_1", True, "wrote past its 3 output entries: 1 double past the end"),
    ("n_past_10000", True, "faulted writing past the output buffer, 10000 doubles past its 3-double output"),
    ("n_before_1", True, "1 double before the start of its 3-double output"),
]
LIBRARY_IDS = [f"{'batched' if b else 'per-row'}-{s.replace('_', '-')}" for s, b, _ in LIBRARY_CASES]


@pytest.fixture(scope="module")
def library(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_library(tmp_path_factory.mktemp("faulty-lib"), "faulty", C_SOURCE)


def _cli(*argv: str, tmp_path: Path) -> tuple[int, str, dict | None, float]:
    t0 = time.monotonic()
    code, text, data = check_report(argv[0], tmp_path, *argv[1:], timeout=None)
    return code, text, data, time.monotonic() - t0


def _failures(data: dict) -> list[str]:
    return [json.dumps(p) for p in data["properties"] if p["status"] == "fail"]


# --- lib: writes outside the outputs ---------------------------------------------------------------

@pytest.mark.parametrize("symbol, batched, message", LIBRARY_CASES, ids=LIBRARY_IDS)
def test_a_write_outside_the_outputs_fails_the_row_that_did_it(library: Path, symbol: str, batched: bool,
                                                                message: str) -> None:
    t = load_target(f"lib:{library}", seq="ZYX", decompose=symbol, batched=batched, timeout=2)
    x = np.stack([np.eye(3), np.diag([-1.0, -1.0, 1.0]), eulerlab.compose([0.1, 0.2, 0.3], "ZYX")])
    res = t.decompose(x)
    assert res.errors[1] is not None and message in res.errors[1], \
        f"row 1 (the bad one) should fail with {message!r}, got {res.errors[1]!r}"
    assert res.errors[0] is None and res.errors[2] is None, f"the other rows must survive, got {res.errors}"
    np.testing.assert_allclose(res.values[2], [0.1, 0.2, 0.3], atol=1e-12,
                               err_msg="the good row after the bad one must keep its own answer")


@pytest.mark.parametrize("symbol, batched, message", [LIBRARY_CASES[i] for i in (0, 6)],
                         ids=[LIBRARY_IDS[i] for i in (0, 6)])
def test_a_check_of_a_library_writing_outside_its_outputs_reports_it(library: Path, tmp_path: Path, symbol: str,
                                                                     batched: bool, message: str) -> None:
    extra = ("--batched", "--decompose", symbol) if batched else ("--decompose", symbol)
    code, printed, data, seconds = _cli(f"lib:{library}", "--seq", "ZYX", "--timeout", "2", *extra, tmp_path=tmp_path)
    assert code == 1 and data is not None, f"expected exit 1 and a JSON report, got {code}: {printed[-1500:]}"
    hits = [f for f in _failures(data) if message in f]
    assert hits, f"expected a failing property whose details say {message!r}; failures: {_failures(data)[:3]}"
    assert seconds < 60, f"the check took {seconds:.1f} s"


# --- exec: programs that stall or swamp eulerlab ----------------------------------------------------

# One misbehaving program, by mode. It declares ZYX, compose only and batches of 2000 rows (120 kB
# a request: more than a pipe holds), and answers the load-time probe correctly, then:
#   never-reads: never reads stdin at all (its probe answer is canned, printed on its first run only)
#   one-line:    reads one line (and answers it if it is the probe), and never reads again
#   endless:     answers every other request with a line that never ends
#   flood:       a correct program that writes 256 KiB on stderr for every request; exits on a
#                row whose first angle is exactly 0.5, saying so on stderr last
#   forker:      a correct program that first starts sleeping processes: a child, one in a session
#                of its own (setsid) and a double-forked grandchild (reparented away from it)
PROGRAM = textwrap.dedent(r"""
    import math, os, sys, time
    mode, state = sys.argv[1], sys.argv[2]
    PROBE = "compose ZYX 1 0.1 0.2 0.3"
    def compose(a):
        (c1, c2, c3), (s1, s2, s3) = [math.cos(v) for v in a], [math.sin(v) for v in a]
        return [c1*c2, c1*s2*s3 - s1*c3, c1*s2*c3 + s1*s3, s1*c2, s1*s2*s3 + c1*c3, s1*s2*c3 - c1*s3,
                -s2, c2*s3, c2*c3]
    def answer(line):
        t = line.split()
        n = int(t[2])
        rows = [[float(v) for v in t[3 + 3*i: 6 + 3*i]] for i in range(n)]
        if mode == "flood" and any(r[0] == 0.5 for r in rows):
            sys.stderr.write("x" * 1000 + "\nthe last words: a row of 0.5\n")
            sys.stderr.flush()
            os._exit(3)
        return "ok %d %s" % (n, " ".join(repr(v) for r in rows for v in compose(r)))
    with open(state + ".pid", "a") as f:
        f.write(f"{os.getpid()}\n")
    if mode == "forker":
        import subprocess
        sleep = [sys.executable, "-c", "import time; time.sleep(3600)"]
        kids = [subprocess.Popen(sleep).pid, subprocess.Popen(sleep, start_new_session=True).pid]
        r, w = os.pipe()
        if os.fork() == 0:  # the double fork: the grandchild's parent exits at once
            os.setsid()
            if os.fork() == 0:
                os.write(w, f"{os.getpid()}\n".encode())
                time.sleep(3600)
            os._exit(0)
        os.close(w)
        kids.append(int(os.read(r, 64)))
        with open(state + ".pid", "a") as f:
            f.write("".join(f"{k}\n" for k in kids))
    print("hello eulerlab-protocol 1 conventions=ZYX ops=compose batch=2000", flush=True)
    if mode == "never-reads":
        if not os.path.exists(state):
            open(state, "w").close()
            print(answer(PROBE), flush=True)
        time.sleep(3600)
    for line in sys.stdin:
        if mode == "flood":
            sys.stderr.write(("y" * 1023 + "\n") * 256)
        if mode == "endless" and line.strip() != PROBE:
            out = sys.stdout
            out.write("ok 2000")
            while True:
                out.write(" 1.0" * 4096)
        if mode == "one-line":
            if line.strip() == PROBE:
                print(answer(line), flush=True)
            time.sleep(3600)
        print(answer(line), flush=True)
""")


@pytest.fixture()
def program(tmp_path: Path) -> Path:
    path = tmp_path / "stubborn.py"
    path.write_text(PROGRAM)
    return path


def _spec(program: Path, mode: str) -> str:
    return f"exec:{sys.executable} {program} {mode} {program.parent / ('state-' + mode)}"


def _pids(program: Path, mode: str) -> list[int]:
    path = program.parent / f"state-{mode}.pid"
    return [int(v) for v in path.read_text().split()] if path.exists() else []


@WAITS
@pytest.mark.parametrize("mode, message", [
    ("never-reads", "stopped reading its input: "),
    ("one-line", "stopped reading its input: "),
    ("endless", "without a newline (an endless line?)"),
], ids=["never-reads-stdin", "reads-one-line-then-stops", "prints-an-endless-line"])
def test_a_program_that_stalls_eulerlab_is_reported_within_seconds(program: Path, tmp_path: Path, mode: str,
                                                                   message: str) -> None:
    code, printed, data, seconds = _cli(_spec(program, mode), "--seq", "ZYX", "--timeout", "1", tmp_path=tmp_path)
    assert code == 1 and data is not None, f"expected exit 1 and a JSON report, got {code}: {printed[-1500:]}"
    failures = _failures(data)
    assert any(message in f for f in failures), f"expected a failure saying {message!r}; got {failures[:2]}"
    assert any("not run: the adapter process died on its last 2 requests" in f for f in failures), \
        f"after two deaths without an answer, calls must fail at once; got {failures[:2]}"
    assert seconds < 20, f"the check took {seconds:.1f} s, expected a few seconds"
    running = [p for p in _pids(program, mode) if alive(p)]
    assert not running, f"every process of the program must be gone after the check, still running: {running}"


@WAITS
def test_a_program_leaves_no_process_behind(program: Path, tmp_path: Path) -> None:
    """What an exec: program starts (a child, a setsid one, a double-forked grandchild) ends with
    it: eulerlab kills the program's whole tree, found by the token every descendant inherits."""
    proc = subprocess.run([sys.executable, "-m", "eulerlab.cli", "check", _spec(program, "forker"), "--seq", "ZYX",
                           "--timeout", "5", "--budget", "1", "--json", str(tmp_path / "r.json")],
                          capture_output=True, text=True, timeout=300)
    pids = _pids(program, "forker")
    # (the program takes inf angles without refusing them: a robustness failure, exit 1)
    assert proc.returncode in (0, 1) and (tmp_path / "r.json").exists(), \
        f"expected a finished check, got {proc.returncode}: {proc.stderr[-1500:]}"
    assert len(pids) >= 4, f"expected the program and its 3 sleepers in the pid file, got {pids}"
    wait_for(lambda: not any(map(alive, pids)), 5)
    running = [p for p in pids if alive(p)]
    assert not running, f"processes of the program outlived the check: {running} of {pids}"


def test_stopped_reading_names_how_much_was_written_and_when(program: Path) -> None:
    adapter = executable(f"{sys.executable} {program} one-line {program.parent / 'state'}", "ZYX", timeout=0.5)
    a = np.random.default_rng(4).uniform(-1, 1, (2000, 3))  # 120 kB of request: more than a pipe holds
    t0 = time.monotonic()
    with pytest.raises(RuntimeError) as info:
        adapter.compose(a)
    seconds = time.monotonic() - t0
    text = str(info.value)
    total = len(f"compose ZYX 2000 {format_numbers(a)}\n".encode())
    assert f"bytes of {total} written within 0.9 s" in text, f"expected the bytes written of {total}, got {text!r}"
    written = int(text.split("input: ")[1].split(" bytes")[0])
    assert 0 < written < total, f"expected a part of the request written, got {written} of {total}"
    assert seconds < 3, f"the deadline is 0.9 s, the call took {seconds:.1f} s"


def test_an_endless_line_costs_bounded_memory(program: Path, tmp_path: Path) -> None:
    report = tmp_path / "r.json"
    code = ("import resource, sys\nfrom eulerlab.cli import main\n"
            "before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
            f"code = main(['check', {_spec(program, 'endless')!r}, '--seq', 'ZYX', '--timeout', '5', '--budget', '1', "
            f"'--json', {str(report)!r}])\n"
            "print(code, before, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    exit_code, before, after = (int(v) for v in proc.stdout.split()[-3:])
    assert exit_code == 1 and report.exists(), f"expected exit 1 and a report, got {exit_code}: {proc.stderr[-1500:]}"
    grown = (after - before) / 1024
    assert grown < 64, f"eulerlab's peak memory grew by {grown:.0f} MiB reading an endless line, expected < 64 MiB"


def test_a_program_flooding_stderr_keeps_only_the_end(program: Path, tmp_path: Path) -> None:
    t = load_target(_spec(program, "flood"), seq="ZYX", timeout=5)
    process = t.obj._process()
    angles = np.random.default_rng(3).uniform(-1, 1, (200, 3))
    for _ in range(8):  # 2 MiB on stderr
        res = t.compose(angles)
        assert not any(res.errors), f"a correct program that only floods stderr must pass, got {res.errors[:2]}"
    kept = len(process.stderr_tail())
    assert 0 < kept <= STDERR_BYTES, f"expected at most {STDERR_BYTES} bytes of stderr kept, got {kept}"
    angles[1, 0] = 0.5  # it exits on this row, its last words on stderr
    res = t.compose(angles[:3])
    assert res.errors[1] is not None and "the last words: a row of 0.5" in res.errors[1], \
        f"the crash must quote the program's last stderr line, got {res.errors[1]!r}"
    code, printed, data, seconds = _cli(_spec(program, "flood"), "--seq", "ZYX", tmp_path=tmp_path)
    assert data is not None and code in (0, 1), f"expected a report, got exit {code}: {printed[-1500:]}"
    assert seconds < 60, f"the check took {seconds:.1f} s"


@WAITS
def test_ctrl_c_stops_a_check_blocked_on_a_program_that_does_not_read(program: Path, tmp_path: Path) -> None:
    # Ctrl-C as at a terminal: SIGINT's default handler, whatever this process inherited (a shell
    # running the tests in the background ignores SIGINT, and the ignoring is inherited)
    code = ("import signal, sys\nsignal.signal(signal.SIGINT, signal.default_int_handler)\n"
            "from eulerlab.cli import main\n"
            f"sys.exit(main(['check', {_spec(program, 'never-reads')!r}, '--seq', 'ZYX', '--timeout', '1000']))\n")
    proc = subprocess.Popen([sys.executable, "-X", "faulthandler", "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    # loaded, and writing its first request into a pipe nobody reads
    err, seconds = stop_with(proc, signal.SIGINT, ready=lambda: _pids(program, "never-reads"), settle=2.0, timeout=10)
    assert proc.returncode == 130, f"expected exit 130 (interrupted), got {proc.returncode}: {err.decode()[-1500:]}"
    assert seconds < 3, f"Ctrl-C took {seconds:.1f} s to stop the check"
    running = [p for p in _pids(program, "never-reads") if alive(p)]
    assert not running, f"the program must be killed with the check, still running: {running}"


# --- timeouts ---------------------------------------------------------------------------------------

BAD_TIMEOUTS = [0, 0.0, -1, -math.inf, math.nan, "5"]


@pytest.mark.parametrize("kind", ["python", "lib", "exec"])
@pytest.mark.parametrize("value", BAD_TIMEOUTS, ids=[repr(v) for v in BAD_TIMEOUTS])
def test_a_timeout_that_cannot_work_is_refused(library: Path, program: Path, kind: str, value: object) -> None:
    spec = {"python": "eulerlab", "lib": f"lib:{library}", "exec": _spec(program, "flood")}[kind]
    with pytest.raises(ValueError) as info:
        load_target(spec, seq="ZYX", timeout=value)  # type: ignore[arg-type]
    text = str(info.value)
    assert repr(value) in text and "> 0" in text and "math.inf" in text, \
        f"expected a message naming {value!r} and what is allowed, got {text!r}"


@pytest.mark.parametrize("make", [
    lambda: ProcessAdapter(name="x", argv=("true",), timeout=-1.0),
    lambda: ProcessAdapter(name="x", argv=("true",), timeout=math.nan),
    lambda: ProcessAdapter(name="x", argv=("true",), per_row=-1.0),
    lambda: executable("true", "ZYX", timeout=0.0),
    lambda: executable("true", "ZYX", startup_timeout=math.nan),
], ids=["adapter-negative", "adapter-nan", "adapter-per-row", "executable-zero", "executable-startup-nan"])
def test_the_adapters_refuse_such_timeouts_too(make: object) -> None:
    with pytest.raises(ValueError, match=r"> 0|>= 0"):
        make()  # type: ignore[operator]


@pytest.mark.parametrize("kind", ["python", "lib", "exec"])
def test_an_infinite_timeout_means_no_limit(library: Path, program: Path, kind: str) -> None:
    spec = {"python": "eulerlab", "lib": f"lib:{library}", "exec": _spec(program, "flood")}[kind]
    t = load_target(spec, seq="ZYX", timeout=math.inf)
    a = np.array([[0.1, 0.2, 0.3], [-0.3, 0.4, 1.0]])
    if kind == "lib":
        res = t.decompose(eulerlab.compose(a, "ZYX"))
        expected = a
    else:
        res = t.compose(a)
        expected = eulerlab.compose(a, "ZYX")
    assert not any(res.errors), f"with no time limit every call must run, got {res.errors}"
    np.testing.assert_allclose(res.values, expected, atol=1e-12, err_msg="the answers with timeout=inf")


def test_timeout_inf_on_the_command_line_runs_a_check(library: Path, tmp_path: Path) -> None:
    code, printed, data, _ = _cli(f"lib:{library}", "--seq", "ZYX", "--decompose", "past_17", "--timeout", "inf",
                                  tmp_path=tmp_path)
    assert code == 1 and data is not None, f"expected exit 1 and a report with --timeout inf, got {code}: " \
                                           f"{printed[-1500:]}"
    assert any("17 doubles past" in f for f in _failures(data)), "the overrun is found with no time limit"
