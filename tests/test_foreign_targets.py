"""Targets in any language: C-ABI shared libraries (``lib:``) and programs speaking the line protocol
(``exec:``). Usage errors at load (exit 2, one line naming what was expected and what came back);
misbehaviour later is a failure of the row that caused it; the optional hello handshake."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import time
from io import StringIO
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console

import eulerlab
from eulerlab.cli import main
from eulerlab.properties import CheckOptions, TargetError, check, load_target
from eulerlab.targets._exec import format_numbers
from tests._runs import WAITS, build_library

# ZYX by the textbook formulas (asin for the middle angle): right away from the lock, and
# functions that misbehave on purpose on rows whose first entry is exactly -1 (the exact-lock and
# boundary cases have such rows; the probes at load time do not).
C_SOURCE = r"""
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
void compose(const double *a, double *r) {
  double c1 = cos(a[0]), s1 = sin(a[0]), c2 = cos(a[1]), s2 = sin(a[1]), c3 = cos(a[2]), s3 = sin(a[2]);
  r[0] = c1*c2; r[1] = c1*s2*s3 - s1*c3; r[2] = c1*s2*c3 + s1*s3;
  r[3] = s1*c2; r[4] = s1*s2*s3 + c1*c3; r[5] = s1*s2*c3 - c1*s3;
  r[6] = -s2;   r[7] = c2*s3;            r[8] = c2*c3;
}
void decompose(const double *r, double *a) {
  a[0] = atan2(r[3], r[0]); a[1] = asin(-r[6]); a[2] = atan2(r[7], r[8]);
}
void compose_n(const double *a, double *r, size_t n) { for (size_t i = 0; i < n; i++) compose(a + 3*i, r + 9*i); }
void decompose_n(const double *r, double *a, size_t n) { for (size_t i = 0; i < n; i++) decompose(r + 9*i, a + 3*i); }
void compose_short(const double *a, double *r) { r[0] = 1.0; }
void compose_long(const double *a, double *r) { compose(a, r); r[9] = 0.0; r[10] = 0.0; }
void decompose_segv(const double *r, double *a) { if (r[0] == -1.0) { volatile int *p = 0; *p = 1; } decompose(r, a); }
void decompose_abort(const double *r, double *a) { if (r[0] == -1.0) abort(); decompose(r, a); }
void decompose_hang(const double *r, double *a) { if (r[0] == -1.0) for (;;) {} decompose(r, a); }
void decompose_overrun(const double *r, double *a) { decompose(r, a); if (r[0] == -1.0) a[3] = 0.0; }
"""

# The same formulas as a program: a whole valid target in well under 30 lines.
PY_PROGRAM = r"""
import math, sys
HELLO = sys.argv[1] if len(sys.argv) > 1 else ""
if HELLO:
    print(HELLO, flush=True)
MAX = int(sys.argv[2]) if len(sys.argv) > 2 else 0
def compose(a):
    (c1, c2, c3), (s1, s2, s3) = [math.cos(v) for v in a], [math.sin(v) for v in a]
    return [c1*c2, c1*s2*s3 - s1*c3, c1*s2*c3 + s1*s3, s1*c2, s1*s2*s3 + c1*c3, s1*s2*c3 - c1*s3, -s2, c2*s3, c2*c3]
def decompose(r):
    if not all(map(math.isfinite, r)):
        raise ValueError("not finite")
    return [math.atan2(r[3], r[0]), math.asin(max(-1.0, min(1.0, -r[6]))), math.atan2(r[7], r[8])]
for line in sys.stdin:
    t = line.split()
    op, n = t[0], int(t[2])
    if MAX and n > MAX:
        sys.exit(f"batch of {n} rows, more than the {MAX} declared")
    width = 3 if op == "compose" else 9
    out = ["ok", str(n)]
    for i in range(n):
        try:
            out.append(" ".join(repr(v) for v in (compose if op == "compose" else decompose)(
                [float(v) for v in t[3 + i * width: 3 + (i + 1) * width]])))
        except (ValueError, OverflowError) as exc:
            out.append("!" + str(exc).replace(" ", "_"))
    print(" ".join(out), flush=True)
"""

# A JavaScript program of the same kind (compose only, declared in its hello).
JS_PROGRAM = r"""
const rl = require("readline").createInterface({ input: process.stdin });
console.log("hello eulerlab-protocol 1 name=tiny conventions=ZYX ops=compose");
rl.on("line", (line) => {
  const t = line.trim().split(/\s+/), n = parseInt(t[2], 10), out = ["ok", String(n)];
  for (let i = 0; i < n; i++) {
    const [a, b, c] = t.slice(3 + 3 * i, 6 + 3 * i).map(Number);
    const [c1, c2, c3, s1, s2, s3] = [Math.cos(a), Math.cos(b), Math.cos(c), Math.sin(a), Math.sin(b), Math.sin(c)];
    out.push([c1 * c2, c1 * s2 * s3 - s1 * c3, c1 * s2 * c3 + s1 * s3, s1 * c2, s1 * s2 * s3 + c1 * c3,
              s1 * s2 * c3 - c1 * s3, -s2, c2 * s3, c2 * c3].map(String).join(" "));
  }
  console.log(out.join(" "));
});
"""


@pytest.fixture(scope="module")
def library(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_library(tmp_path_factory.mktemp("clib"), "zyx", C_SOURCE)


@pytest.fixture(scope="module")
def program(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("prog") / "zyx.py"
    path.write_text(PY_PROGRAM)
    return path


def _exec(path: Path, *args: str) -> str:
    quoted = " ".join(f"'{a}'" for a in args)
    return f"exec:{sys.executable} {path} {quoted}".rstrip()


def _cli(*argv: str, tmp_path: Path) -> tuple[int, str, dict | None]:
    out = StringIO()
    report = tmp_path / "report.json"
    code = main(["check", *argv, "--budget", "1", "--json", str(report)], console=Console(file=out, width=200))
    return code, out.getvalue(), json.loads(report.read_text()) if report.exists() else None


def _failing(data: dict) -> set[str]:
    return {p["name"] for p in data["properties"] if p["status"] == "fail"}


# --- lib: ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("batched", [False, True], ids=["per-row", "batched"])
def test_a_shared_library_computes_what_its_c_code_says(library: Path, batched: bool) -> None:
    symbols = {"compose": "compose_n", "decompose": "decompose_n"} if batched else {}
    t = load_target(f"lib:{library}", seq="ZYX", batched=batched, **symbols)
    assert t.isolated, "a shared library runs in the isolated worker"
    a = np.random.default_rng(1).uniform(-1.4, 1.4, (50, 3))
    res = t.compose(a)
    assert not any(res.errors), res.errors[:3]
    err = float(np.max(np.abs(res.values - eulerlab.compose(a, "ZYX"))))
    assert err < 1e-15, f"the C compose differs from eulerlab.compose by {err:.3g}, expected rounding only"
    back = t.decompose(res.values)
    np.testing.assert_allclose(back.values, a, atol=1e-12, err_msg="decompose(compose(a)) away from the lock")


def test_a_shared_library_check_finds_the_asin_lock_bug(library: Path, tmp_path: Path) -> None:
    code, printed, data = _cli(f"lib:{library}", "--seq", "ZYX", tmp_path=tmp_path)
    assert code == 1 and data is not None, printed[-2000:]
    failing = _failing(data)
    assert "round-trip[exact-lock]" in failing, f"asin without a lock branch must fail at the lock; failed: {failing}"
    assert "compose-convention[random]" not in failing and "orthonormal[random]" not in failing, failing
    [row] = [p for p in data["properties"] if p["name"] == "round-trip[exact-lock]"]
    assert "load_target('lib:" in row["repro"], f"the reproduction must load the library: {row['repro']}"


def test_a_shared_library_check_reproduction_names_the_symbols(library: Path, tmp_path: Path) -> None:
    code, printed, data = _cli(f"lib:{library}", "--seq", "ZYX", "--batched", "--compose", "compose_n",
                               "--decompose", "decompose_n", tmp_path=tmp_path)
    assert code == 1 and data is not None, printed[-2000:]
    [row] = [p for p in data["properties"] if p["name"] == "round-trip[exact-lock]"]
    assert "batched=True" in row["repro"] and "compose='compose_n'" in row["repro"], row["repro"]


@pytest.mark.parametrize("symbol, reason", [
    ("decompose_segv", "SIGSEGV"), ("decompose_abort", "SIGABRT"), ("decompose_hang", "hang"),
    ("decompose_overrun", "wrote past its 3 output entries"),
], ids=["segfault", "abort", "hang", "overrun"])
def test_a_shared_library_that_misbehaves_on_one_row_costs_only_that_row(library: Path, symbol: str,
                                                                          reason: str) -> None:
    t = load_target(f"lib:{library}", seq="ZYX", decompose=symbol, timeout=0.5)
    x = np.stack([np.eye(3), np.diag([-1.0, -1.0, 1.0]), eulerlab.compose([0.1, 0.2, 0.3], "ZYX")])
    res = t.decompose(x)
    assert res.errors[1] is not None and reason in res.errors[1], f"row 1 should fail with {reason!r}: {res.errors}"
    assert res.errors[0] is None and res.errors[2] is None, f"the other rows must survive: {res.errors}"
    np.testing.assert_allclose(res.values[2], [0.1, 0.2, 0.3], atol=1e-12)


@pytest.mark.parametrize("extra, message", [
    (("--seq", "ZYX", "--compose", "nope"), "has no symbol 'nope' (--compose)"),
    (("--seq", "ZYX", "--compose", "nope2", "--decompose", "nope3"), "has no symbol"),
    (("--seq", "ZYX", "--compose", "compose_short"), "left output entry 1 of row 0 unwritten"),
    (("--seq", "ZYX", "--compose", "compose_long"), "wrote past its 9 output entries"),
    ((), "pass --seq"),
    (("--seq", "QQQ"), "QQQ"),
], ids=["missing-symbol", "missing-both", "short-write", "long-write", "no-seq", "bad-seq"])
def test_a_shared_library_usage_error_is_exit_2(library: Path, extra: tuple[str, ...], message: str,
                                                capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, printed, data = _cli(f"lib:{library}", *extra, tmp_path=tmp_path)
    err = capsys.readouterr().err
    assert code == 2 and data is None, f"expected exit 2 and no report, got {code}: {printed[-500:]}"
    assert message in " ".join(err.split()), f"expected {message!r} in the error line, got {err!r}"


@pytest.mark.parametrize("make, message", [
    (lambda d: d / "missing.so", "no such file"),
    (lambda d: _write(d / "text.so", "not a library"), "cannot be loaded as a shared library"),
    (lambda d: _compile(d, "void other(void) {}"), "exports neither 'compose' nor 'decompose'"),
], ids=["no-file", "not-a-library", "no-functions"])
def test_a_file_that_is_not_a_usable_library_is_exit_2(make: object, message: str, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    path = make(tmp_path)  # type: ignore[operator]
    code, _, _ = _cli(f"lib:{path}", "--seq", "ZYX", tmp_path=tmp_path)
    err = " ".join(capsys.readouterr().err.split())
    assert code == 2 and message in err, f"expected exit 2 and {message!r}, got {code}: {err!r}"


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _compile(folder: Path, source: str) -> Path:
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed")
    (folder / "x.c").write_text(source)
    subprocess.run(["gcc", "-shared", "-fPIC", "-o", "libx.so", "x.c"], cwd=folder, check=True)
    return folder / "libx.so"


def test_library_options_on_another_target_are_refused() -> None:
    with pytest.raises(TargetError, match="not a lib:PATH target"):
        load_target("eulerlab", seq="ZYX", compose="f")


# --- exec: -----------------------------------------------------------------------------------------

def test_a_program_is_checked_like_a_library(program: Path, tmp_path: Path) -> None:
    code, printed, data = _cli(_exec(program), "--seq", "ZYX", tmp_path=tmp_path)
    assert data is not None, printed[-2000:]
    families = {p["family"] for p in data["properties"]}
    assert len(families) == 8, f"every family runs, got {sorted(families)}"
    passing = {p["name"] for p in data["properties"] if p["status"] == "pass"}
    for name in ("compose-convention[random]", "round-trip[haar]", "non-finite"):
        assert name in passing, f"{name} should pass for a textbook ZYX program; failed: {_failing(data)}"
    assert code == 1 and "precision[near-lock]" in _failing(data), "asin loses precision near the lock"


def test_a_javascript_program_of_twenty_lines_is_a_target(tmp_path: Path) -> None:
    if shutil.which("node") is None:
        pytest.skip("node is not installed")
    (tmp_path / "tiny.js").write_text(JS_PROGRAM)
    t = load_target(f"exec:node {tmp_path / 'tiny.js'}")  # the hello declares ZYX and compose only
    assert t.seq == "ZYX" and t.decompose_fn is None, (t.seq, t.decompose_fn)
    a = np.random.default_rng(2).uniform(-3, 3, (1000, 3))
    res = t.compose(a)
    err = float(np.max(np.abs(res.values - eulerlab.compose(a, "ZYX"))))
    assert err < 1e-15, f"node's compose differs from eulerlab's by {err:.3g}: String(x) must round-trip"


@pytest.mark.parametrize("hello, expect", [
    ("hello eulerlab-protocol 1 name=z conventions=ZYX,zyx", {"seq": "ZYX", "offered": ("ZYX", "zyx")}),
    ("hello eulerlab-protocol 1 ops=decompose conventions=ZYX", {"compose": False, "decompose": True}),
    ("hello eulerlab-protocol 1 ops=compose conventions=ZYX", {"compose": True, "decompose": False}),
    ("hello eulerlab-protocol 1 conventions=ZYX degrees=1", {"degrees": True}),
], ids=["two-conventions", "decompose-only", "compose-only", "degrees"])
def test_the_hello_declares_what_the_program_offers(program: Path, hello: str, expect: dict) -> None:
    t = load_target(_exec(program, hello))
    got = {"seq": t.seq, "offered": t.offered, "compose": t.compose_fn is not None,
           "decompose": t.decompose_fn is not None, "degrees": t.degrees}
    assert {k: got[k] for k in expect} == expect, f"hello {hello!r}: expected {expect}, got {got}"


def test_batch_in_the_hello_splits_large_requests(program: Path) -> None:
    t = load_target(_exec(program, "hello eulerlab-protocol 1 conventions=ZYX batch=7", "7"))
    a = np.random.default_rng(3).uniform(-1, 1, (50, 3))
    res = t.compose(a)  # the program exits on a request of more than 7 rows
    assert not any(res.errors), res.errors[:3]
    np.testing.assert_allclose(res.values, eulerlab.compose(a, "ZYX"), atol=1e-15)


def test_a_multi_convention_program_is_checked_for_each(program: Path) -> None:
    hello = "hello eulerlab-protocol 1 conventions=ZYX,XYZ"
    # a sweep of 200 rows a case: the program computes row by row in Python, twice (ZYX and XYZ), and
    # its XYZ (which is ZYX) differs from eulerlab's XYZ on every random rotation, not on a few
    data = check(_exec(program, hello), options=CheckOptions(sweep=200, budget=1.0)).to_json()
    assert data["seq"] == ["ZYX", "XYZ"], f"expected both declared conventions checked, got {data['seq']}"
    [xyz] = [p for p in data["properties"] if p["name"] == "compose-convention[random]" and p["seq"] == "XYZ"]
    assert xyz["status"] == "fail" and "implements intrinsic ZYX" in xyz["detail"], xyz["detail"]


@pytest.mark.parametrize("command, message", [
    ("exec:", "needs a command"),
    ("exec:/no/such/program --x", "cannot start '/no/such/program --x'"),
    (f"exec:{sys.executable} -c 'import sys; sys.exit(\"boom\")'",
     "crashed (exit status 1); it said on stderr: 'boom'"),
    (f"exec:{sys.executable} -c 'import sys; sys.stdin.readline(); print(\"yes\", flush=True)'",
     "expected 'ok 1' and 1 row(s) of 9 numbers or '!message', got 'yes'"),
    (f"exec:{sys.executable} -c 'import sys; sys.stdin.readline(); print(\"ok 1 1 2 3\", flush=True)'",
     "got 3 value(s)"),
    pytest.param(f"exec:{sys.executable} -c 'import time; time.sleep(60)'", "did not answer within", marks=WAITS),
    (f"exec:{sys.executable} -c 'print(\"hello eulerlab-protocol 3\", flush=True)'", "protocol version '3'"),
    (f"exec:{sys.executable} -c 'print(\"hello eulerlab-protocol 1 colour=red\", flush=True)'",
     "unexpected field 'colour=red'"),
    (f"exec:{sys.executable} -c 'print(\"hello eulerlab-protocol 1 conventions=XYZ\", flush=True)'",
     "declares XYZ in its hello; 'ZYX' is not among them"),
    (f"exec:{sys.executable} -c 'print(\"hello eulerlab-protocol 1 batch=many\", flush=True)'",
     "batch='many'; expected a non-negative whole number"),
], ids=["empty", "no-program", "exits", "not-the-protocol", "wrong-width", "hangs", "hello-version",
        "hello-field", "hello-seq", "hello-batch"])
def test_a_program_that_does_not_speak_the_protocol_is_exit_2(command: str, message: str, tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    out = StringIO()
    code = main(["check", command, "--seq", "ZYX", "--timeout", "0.5"], console=Console(file=out))
    err = " ".join(capsys.readouterr().err.split())
    assert code == 2, f"expected exit 2, got {code}: {out.getvalue()[-500:]}"
    assert message in err and err.count("\n") == 0, f"expected one line with {message!r}, got {err!r}"


def test_without_seq_or_hello_the_program_is_asked_for_one(program: Path, capsys: pytest.CaptureFixture[str],
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    import eulerlab.targets._load as load

    real, waited = load.executable, []

    def executable(command: str, seq: str | None, **kw: float) -> object:
        waited.append(kw.setdefault("startup_timeout", 0.5))
        return real(command, seq, **kw)

    # patched where load_target looks it up (patching it in _exec left the 10 s default: 10 s a run)
    monkeypatch.setattr(load, "executable", executable)
    t0 = time.monotonic()
    code = main(["check", _exec(program)], console=Console(file=StringIO()))
    seconds = time.monotonic() - t0
    assert code == 2 and "pass --seq" in capsys.readouterr().err
    assert waited == [0.5] and seconds < 5, f"expected one wait of 0.5 s for a hello, got {waited}, {seconds:.1f} s"


def test_later_misbehaviour_is_a_row_failure(tmp_path: Path) -> None:
    fake = Path(__file__).parent / "fake_adapter.py"
    t = load_target(f"exec:{sys.executable} {fake} crash", seq="ZYX")
    angles = np.array([[0.1, 0.2, 0.3], [0.5, 0.1, 0.1], [-0.4, 0.3, 1.0]])
    res = t.compose(angles)
    assert res.errors[1] is not None and "crashed" in res.errors[1], res.errors
    assert res.errors[0] is None and res.errors[2] is None, res.errors


def test_a_refused_row_is_the_protocols_value_error(program: Path) -> None:
    t = load_target(_exec(program), seq="ZYX")
    m = np.eye(3)
    m[0, 0] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        t.call_raw("decompose", m)


def test_the_protocol_documents_a_session_eulerlab_would_have() -> None:
    text = (Path(__file__).parents[1] / "docs" / "PROTOCOL.md").read_text()
    [(request, answer)] = re.findall(r"^> (compose .*)\n< (ok .*)$", text, flags=re.M)
    toks = request.split()
    n, angles = int(toks[2]), np.array([float(v) for v in toks[3:]]).reshape(-1, 3)
    expected = f"ok {n} " + format_numbers(eulerlab.compose(angles, toks[1]))
    assert answer == expected, f"docs/PROTOCOL.md's example answer should be {expected!r}, is {answer!r}"
