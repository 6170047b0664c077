"""``eulerlab fit`` streams: every row read is fitted or reported, the table shows the first, the worst
and the flagged rows past a few hundred rows (``--table``), ``--json`` always gets every row as
strict JSON (every byte as the row-by-row reference builds it), and chunking changes no number.
``posterior`` gets the same reader errors; an error of the reader thread is the reader's own."""

from __future__ import annotations

import io
import json
import os
import re
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import numpy as np
import orjson
import pytest
from rich.console import Console

import eulerlab
from eulerlab import so3
from eulerlab.cli import _fit, main
from eulerlab.fitting import FitResult
from eulerlab.fitting import fit as run_fit
from eulerlab.io import read_matrices

from ._chunks import chunk_sizes, fit_in_chunks
from .test_fuzz_readers import csv_parser


def _strict(text: str) -> Any:
    def refuse(token: str) -> None:
        raise AssertionError(f"the JSON holds the non-strict token {token}")

    return json.loads(text, parse_constant=refuse)


def _run(argv: list[str]) -> tuple[int, str]:
    buf = io.StringIO()
    code = main(argv, console=Console(file=buf, width=200))
    return code, buf.getvalue()


@pytest.fixture(scope="module")
def noisy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """500 noisy rotations as .npy: row 300 NaN, row 301 a reflection, row 123 ten times noisier."""
    rng = np.random.default_rng(3)
    m = so3.random_rotations(500, seed=4) + 0.001 * rng.standard_normal((500, 3, 3))
    m[123] += 0.01 * rng.standard_normal((3, 3))
    m[300, 1, 1] = np.nan
    m[301] = -m[301]
    path = tmp_path_factory.mktemp("fit") / "noisy.npy"
    np.save(path, m)
    return path


def _table_rows(out: str) -> list[str]:
    """The row numbers in the first column of a rich table."""
    return re.findall(r"^│ (\S+)\s+│", out, flags=re.M)


def test_auto_table_past_the_threshold_shows_first_worst_flagged(noisy: Path, tmp_path: Path) -> None:
    code, out = _run(["fit", str(noisy), "--seq", "ZYX", "--json", str(tmp_path / "f.json")])
    assert code == 1, f"rows 300 and 301 are flagged: expected exit 1, got {code}\n{out[-800:]}"
    shown = _table_rows(out)
    expected = {str(i) for i in range(_fit.TABLE_KEEP)} | {"123", "300", "301"}
    assert expected <= set(shown), f"the table should show the first, the worst (123), the flagged (300, 301): {shown}"
    assert len([r for r in shown if r != "..."]) <= 3 * _fit.TABLE_KEEP, f"too many rows shown: {len(shown)}"
    assert "..." in shown, "gaps between shown rows are marked"
    assert "of 500 rows" in out and "--table all" in out, out[-800:]
    assert "read 500 matrices from" in out, out[-500:]
    summary = r"fitted 498, flagged 2: non-finite 1 \(row 300\); reflection \(det <= 0\) 1 \(row 301\)"
    assert re.search(summary, out), out
    data = _strict((tmp_path / "f.json").read_text())
    assert len(data["rows"]) == 500, f"--json should hold every row, got {len(data['rows'])}"
    assert data["summary"] == {"read": 500, "fitted": 498, "flagged": 2, "near_lock": data["summary"]["near_lock"],
                               "reasons": {"non-finite": 1, "reflection (det <= 0)": 1},
                               "not_converged": 0}, data["summary"]


@pytest.mark.parametrize("option, rows", [("none", 0), ("0", 0), ("2", None), ("all", 500)],
                         ids=["none", "zero", "two", "all"])
def test_table_option(noisy: Path, tmp_path: Path, option: str, rows: int | None) -> None:
    out_json = tmp_path / "f.json"
    code, out = _run(["fit", str(noisy), "--seq", "ZYX", "--table", option, "--json", str(out_json)])
    assert code == 1, f"rows 300 and 301 are flagged: expected exit 1, got {code}\n{out[-800:]}"
    assert "fitted 498, flagged 2" in out, "the summary is printed whatever the table"
    assert len(_strict(out_json.read_text())["rows"]) == 500, "--json is written whatever the table"
    if option == "all":
        lines = [ln for ln in out.splitlines() if re.match(r"\s*\d+\s", ln)]
        assert len(lines) == 500, f"--table all prints every row, got {len(lines)}"
        assert re.search(r"^\s*300\s.*non-finite", out, flags=re.M), "the flagged row is in the listing"
    elif rows == 0:
        assert not _table_rows(out), f"--table {option} shows no table, got rows {_table_rows(out)[:5]}"
    else:
        shown = {r for r in _table_rows(out) if r != "..."}
        assert {"0", "1", "123", "300", "301"} <= shown and len(shown) <= 6, (
            f"--table 2: the first 2, the 2 worst (123 among them) and the first 2 flagged, got {sorted(shown)}")


def test_small_file_shows_every_row_and_bad_rows_with_reasons(tmp_path: Path) -> None:
    m = so3.random_rotations(5, seed=1)
    m[2, 0, 0] = np.nan
    m[4] = -m[4]
    lines = "\n".join(",".join(repr(float(v)) for v in r.ravel()) for r in m)
    path = tmp_path / "m.csv"
    path.write_text("r11,r12,r13,r21,r22,r23,r31,r32,r33\n" + lines + "\n")
    code, out = _run(["fit", str(path), "--seq", "ZYX"])
    assert code == 1, f"rows 2 and 4 are flagged: expected exit 1, got {code}\n{out}"
    assert _table_rows(out) == ["0", "1", "2", "3", "4"], _table_rows(out)
    assert re.search(r"│ 2 .*non-finite", out) and re.search(r"│ 4 .*reflection", out), out
    assert "read 5 matrices from" in out and "lines 2-6; header on line 1" in out, out
    assert "non-finite 1 (row 2)" in out and "reflection (det <= 0) 1 (row 4)" in out, out


def test_chunking_changes_no_number(noisy: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Chunks of 64 rows (the last one shorter) give the same JSON as one fit of the whole file."""
    sizes = fit_in_chunks(monkeypatch, 64)
    out_json = tmp_path / "chunked.json"
    assert _run(["fit", str(noisy), "--seq", "ZYX", "--table", "none", "--json", str(out_json)])[0] == 1  # 2 flagged
    assert sizes == chunk_sizes(500, 64), f"expected the 500 rows fitted in chunks of 64, got chunks of {sizes}"
    rows = _strict(out_json.read_text())["rows"]
    whole = run_fit(np.load(noisy), "ZYX")
    assert [r["row"] for r in rows] == list(range(500))
    assert [r["status"] for r in rows] == list(whole.status)
    ok = whole.status == "ok"
    got = np.array([r["angles"] for r, g in zip(rows, ok) if g])
    np.testing.assert_allclose(got, whole.angles[ok], rtol=0, atol=1e-12, err_msg="chunked angles differ")


@pytest.mark.parametrize("seq", ["Z", "XZ", "ZYX"], ids=["one-axis", "two-axis", "three-axis"])
def test_the_last_chunk_is_fitted_as_it_is(seq: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every chunk goes to the fit with its own rows: the last, shorter one is not padded to a whole
    chunk (for any number of axes), and every row is fitted once."""
    sizes = fit_in_chunks(monkeypatch, 64)
    path = tmp_path / "m.npy"
    angles = np.random.default_rng(3).uniform(-1.0, 1.0, (100, len(seq)))
    np.save(path, eulerlab.compose(angles, seq))  # rotations of the sequence's own family: every row converges
    out_json = tmp_path / "r.json"
    assert _run(["fit", str(path), "--seq", seq, "--table", "none", "--json", str(out_json)])[0] == 0
    assert sizes == [64, 36], f"expected chunks of 64 and 36 rows fitted, got {sizes}"
    assert len(_strict(out_json.read_text())["rows"]) == 100


def test_json_fast_rows_equal_the_strict_dict_rows() -> None:
    """The directly formatted rows parse to the same objects as the generic strict-JSON path."""
    from eulerlab._json import strict_json

    m = so3.random_rotations(6, seed=2) + 1e-3
    m[1, 0, 0] = np.inf
    m[3] = so3.project(np.array([[0, 0, 1.0], [0, 1, 0], [-1, 0, 0]]))  # at the lock: infinite stderr
    res = run_fit(m, "ZYX")
    lines, stamps = np.arange(10, 16), np.linspace(0, 1, 6)
    got = [_strict(t) for t in res.json_rows(7, lines=lines, timestamps=stamps)]
    for j, row in enumerate(got):
        ok = res.status[j] == "ok"
        want = strict_json({"row": 7 + j, "line": int(lines[j]), "t": float(stamps[j]), "status": res.status[j],
                            "angles": res.angles[j].tolist() if ok else None,
                            "stderr": res.stderr[j].tolist() if ok else None,
                            "residual": float(res.residual[j]) if ok else None,
                            "locked": bool(res.locked[j]), "converged": bool(res.converged[j])})
        row.pop("identifiable", None)
        assert row == want, f"row {j}: {row} but should be {want}"


BAD_INPUTS = {
    "csv-typo-first-row": ("a.csv", b"1,0,0,0,1,0,0,O,1\n1,0,0,0,1,0,0,0,1\n", "line 1, column 8: 'O' is not a number"),
    "csv-latin1": ("b.csv", b"1,0,0,0,1,0,0,0,1\n1,0,0,0,1,0,0,0\xb01\n", "line 2, byte 16"),
    "csv-empty-cell": ("c.csv", b"1,0,0,0,1,0,0,,1\n", "line 1, column 8: empty cell"),
    "json-bool": ("d.json", b"[[1, 0, 0, 0, 1, 0, 0, 0, false]]", "entry 8: a boolean"),
    "npy-text": ("e.npy", b"1,0,0\n", "not a .npy array file"),
}


@pytest.mark.parametrize("command", ["fit", "posterior"])
@pytest.mark.parametrize("name, data, fragment", BAD_INPUTS.values(), ids=BAD_INPUTS.keys())
def test_reader_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str, name: str,
                                    data: bytes, fragment: str) -> None:
    path = tmp_path / name
    path.write_bytes(data)
    old = tmp_path / "old.json"
    old.write_text('{"old": true}')
    extra = ["--sigma", "0.01"] if command == "posterior" else []
    code = main([command, str(path), "--seq", "ZYX", *extra, "--json", str(old)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, f"expected exit 2 and one error line, got {code}: {err}"
    assert fragment in err[0] and name in err[0], f"the error should name {name} and {fragment!r}: {err[0]!r}"
    assert old.read_text() == '{"old": true}', "a failed run must leave the old --json file as it was"
    assert not list(tmp_path.glob(".old.json.*")), "no temporary file is left behind"


def test_bad_table_option_is_a_usage_error(noisy: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["fit", str(noisy), "--seq", "ZYX", "--table", "some"])
    assert exit_.value.code == 2
    assert "'some'" in capsys.readouterr().err


def test_markup_like_file_name_is_shown_as_is(tmp_path: Path) -> None:
    path = tmp_path / "x[bold]y.csv"
    path.write_text("1,0,0,0,1,0,0,0,1\n")
    code, out = _run(["fit", str(path), "--seq", "ZYX"])
    assert code == 0, out
    flat = "".join(out.split())  # a long temporary path may wrap inside the table's title
    assert flat.count("x[bold]y.csv") >= 2, f"the title and the summary should name the file as is:\n{out}"


def test_profile_says_where_the_time_went(noisy: Path, tmp_path: Path) -> None:
    code, out = _run(["fit", str(noisy), "--seq", "ZYX", "--table", "none", "--json", str(tmp_path / "p.json"),
                      "--profile"])
    assert code == 1, out  # rows 300 and 301 are flagged
    [line] = [ln for ln in out.splitlines() if ln.startswith("profile: ")]
    phases = dict(re.findall(r"([a-z][a-z ]*?) (\d+\.\d+) s", line.split("(total")[0].removeprefix("profile: ")))
    for phase in ("read", "fit", "write", "table", "other"):
        assert phase in phases, f"expected a {phase!r} phase in {line!r}"
    total = float(re.search(r"\(total (\d+\.\d+) s\)", line).group(1))  # type: ignore[union-attr]
    assert sum(map(float, phases.values())) <= total + 0.02, f"the phases add up to more than the total: {line!r}"


# ------------------------------------------------------------------ --json bytes, reader errors
#: an exact rotation at the ZYX lock: fitted, infinite standard errors on a1 and a3
AT_LOCK = so3.project(np.array([[0, 0, 1.0], [0, 1, 0], [-1, 0, 0]]))


def _varied_csv(path: Path, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A CSV of ``n`` rows with every kind of row and line: rows not fitted (NaN, a reflection, far
    from a rotation), at and near the lock, a NaN timestamp, quoted cells, comments, blank lines,
    a quoted header, LF, CRLF and CR line ends, 17 and 9 digits. Returns (matrices, timestamps) as
    read back from the file and the 1-based line of each row (as written)."""
    rng = np.random.default_rng(11)
    m = so3.random_rotations(n, seed=12) + 1e-3 * rng.standard_normal((n, 3, 3))
    m[3] = AT_LOCK
    m[10, 1, 1] = np.nan
    m[11] = -m[11]
    m[12] *= 5.0
    m[n // 2] = AT_LOCK + 1e-3 * rng.standard_normal((3, 3))  # noisy at the lock: flagged near it
    m[n - 1, 2, 0] = np.inf
    t = 0.01 * np.arange(n)
    t[7] = np.nan
    out = [b"# exported by a test\r\n", b'"t","r11",r12,r13,r21,r22,r23,r31,r32,r33\r\n']
    lines = np.empty(n, dtype=np.int64)
    for i in range(n):
        if i % 1777 == 5:
            out.append(b"# a comment between rows\n" if i % 2 else b"\r\n")
        fmt = b"%.17g" if i % 2 else b"%.9g"
        cells = [fmt % t[i]] + [fmt % x for x in m[i].ravel()]
        if i % 613 == 1:
            cells[4] = b'"' + cells[4] + b'"'
        out.append(b",".join(cells) + (b"\n", b"\r\n", b"\r")[i % 3])
        lines[i] = len(out)
    path.write_bytes(b"".join(out))
    back, stamps = read_matrices(path)
    assert stamps is not None and np.isnan(stamps[7])
    return back, stamps, lines


def _number(x: float) -> str:
    return orjson.dumps(float(x)).decode()


def _reference_document(path: Path, m: np.ndarray, t: np.ndarray, lines: np.ndarray, degrees: bool) -> bytes:
    """The ``--json`` document of the file, built row by row: every common row (fitted, finite, not
    near the lock) with its numbers formatted one at a time by orjson, every other row by the
    careful path (:meth:`FitResult._json_row`, the strict-JSON encoder), head and tail from the
    whole file's fit (one fit, no chunks)."""
    res = run_fit(m, "ZYX")
    scale = 180 / np.pi if degrees else 1.0
    angles, stderr = res.angles * scale, res.stderr * scale
    rows = []
    for j in range(len(m)):
        common = (res.status[j] == "ok" and not res.locked[j] and np.isfinite(t[j]) and np.isfinite(res.residual[j])
                  and np.isfinite(angles[j]).all() and np.isfinite(stderr[j]).all())
        if common:
            rows.append(f'{{"row": {j}, "line": {lines[j]}, "t": {_number(t[j])}, "status": "ok", "angles": ['
                        + ", ".join(map(_number, angles[j])) + '], "stderr": [' + ", ".join(map(_number, stderr[j]))
                        + f'], "residual": {_number(res.residual[j])}, "locked": false, "converged": '
                        + ("true}" if res.converged[j] else "false}"))
        else:
            rows.append(res._json_row(j, 0, lines, t, angles, stderr, res.residual, res.locked, res.converged,
                                      res.status, scale))
    fitted = np.isfinite(res.residual)
    reasons: dict[str, int] = {}
    for s in res.status[res.status != "ok"]:
        reasons[str(s).split(":")[0]] = reasons.get(str(s).split(":")[0], 0) + 1
    summary = {"read": len(m), "fitted": int(fitted.sum()), "flagged": int((res.status != "ok").sum()),
               "reasons": reasons, "near_lock": int((res.locked & fitted).sum()),
               "not_converged": int((fitted & ~res.converged).sum())}
    head = FitResult.json_head(file=str(path), kind="matrices", seq="ZYX", unit="deg" if degrees else "rad",
                               sigma=None, loss="l2")
    return (head + ",\n".join(rows) + FitResult.json_tail(summary)).encode()


@pytest.mark.parametrize("degrees", [False, True], ids=["rad", "deg"])
@pytest.mark.parametrize("parser", ["pyarrow", "numpy"])
def test_json_is_byte_for_byte_the_row_by_row_reference(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                         parser: str, degrees: bool) -> None:
    """Every byte of ``--json`` of a varied CSV (rows not fitted, at and near the lock, a NaN
    timestamp, quoted cells, comments, blank lines, CRLF and CR), streamed in chunks with the
    next block read in a thread, is the document built one row at a time by the careful path
    and orjson's text of each number, with either bulk CSV parser."""
    sizes = fit_in_chunks(monkeypatch, 3000)
    path, out = tmp_path / "varied.csv", tmp_path / "out.json"
    m, t, lines = _varied_csv(path, 20_000)
    want = _reference_document(path, m, t, lines, degrees)
    with csv_parser(parser):
        code, text = _run(["fit", str(path), "--seq", "ZYX", "--table", "none", "--json", str(out)]
                          + (["--degrees"] if degrees else []))
    assert code == 1, text  # the varied file has rows that are not fitted
    assert sizes == chunk_sizes(len(m), 3000), f"expected chunks of 3,000 rows, got chunks of {sizes}"
    got = out.read_bytes()
    if got != want:
        at = next(i for i, (a, b) in enumerate(zip(got, want)) if a != b) if len(got) == len(want) else 0
        raise AssertionError(f"--json differs from the row-by-row document near byte {at}: "
                             f"{got[at - 200 : at + 200]!r} vs {want[at - 200 : at + 200]!r}")
    assert b"identifiable" in got and b"stderr_nonfinite" in got and b'"t": null' in got, "the varied rows are there"


@pytest.mark.parametrize("parser", ["pyarrow", "numpy"])
def test_a_bad_line_deep_in_the_file_leaves_no_json(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch, parser: str) -> None:
    """A bad cell found by the reader thread after several chunks were fitted and written: the
    reader's own one-line message, exit 2, the old ``--json`` file as it was and no temporary file;
    also with a new ``--json`` path (nothing is left there)."""
    sizes = fit_in_chunks(monkeypatch, 2048)
    path = tmp_path / "bad.csv"
    _varied_csv(path, 12_000)
    lines = path.read_bytes().splitlines(keepends=True)
    lines[10_500] = lines[10_500].replace(b",", b",0.5x,", 1)
    path.write_bytes(b"".join(lines))
    with csv_parser(parser), pytest.raises(ValueError) as err:
        read_matrices(path)
    assert "line 10501, column 2" in str(err.value), err.value
    old, new = tmp_path / "old.json", tmp_path / "new.json"
    old.write_text('{"old": true}')
    for target in (old, new):
        with csv_parser(parser):
            code = main(["fit", str(path), "--seq", "ZYX", "--table", "none", "--json", str(target)])
        message = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and message == [f"error: {err.value}"], f"expected exit 2 and the reader's error: {message}"
    assert old.read_text() == '{"old": true}', "a failed run must leave the old --json file as it was"
    assert sizes and set(sizes) == {2048}, f"expected whole chunks of 2,048 rows fitted before line 10,501, got {sizes}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv", "old.json"], (
        f"nothing but the input and the old output may be left: {sorted(p.name for p in tmp_path.iterdir())}")


def test_profile_says_how_long_the_reader_thread_ran(tmp_path: Path) -> None:
    path = tmp_path / "m.csv"
    _varied_csv(path, 3000)
    code, out = _run(["fit", str(path), "--seq", "ZYX", "--table", "none", "--profile"])
    assert code == 1, out  # the varied file has rows that are not fitted
    [line] = [ln for ln in out.splitlines() if ln.startswith("profile: ")]
    assert re.search(r"read \d+\.\d\d s waited \(\d+\.\d\d s in a thread beside the rest\)", line), line


@pytest.mark.parametrize(("rows", "seq", "status"), [
    pytest.param("clean", "ZYX", 0, id="every-row-fitted-0"),
    pytest.param("nan-row", "ZYX", 1, id="a-flagged-row-1"),
    pytest.param("clean", "Z", 1, id="rows-not-converged-1"),
    pytest.param("clean", "ZQX", 2, id="usage-2"),
])
def test_the_exit_status_says_whether_every_row_was_fitted(tmp_path: Path, rows: str, seq: str, status: int) -> None:
    """0: every row fitted and converged; 1: a finding (a row flagged or not converged, every row still
    written); 2: a usage error, as for every command (docs/cli.md)."""
    m = so3.random_rotations(20, seed=5)  # random rotations: about one axis most are far from the family
    if rows == "nan-row":
        m[7, 1, 2] = np.nan
    np.save(tmp_path / "m.npy", m)
    out = tmp_path / "r.json"
    try:
        code, text = _run(["fit", str(tmp_path / "m.npy"), "--seq", seq, "--json", str(out)])
    except SystemExit as exc:  # argparse's own usage errors
        code, text = int(exc.code or 0), ""
    assert code == status, f"expected exit {status}, got {code}:\n{text[-1500:]}"
    if status == 1:
        assert len(_strict(out.read_text())["rows"]) == 20, "a fit with findings still writes every row"


# -- standard input: FILE - with --format ---------------------------------------------------------------

_TWO_CSV = "1,0,0,0,1,0,0,0,1\n0,-1,0,1,0,0,0,0,1\n"  # the identity and yaw +90 degrees
_TWO_JSON = json.dumps([np.eye(3).tolist(), eulerlab.compose([np.pi / 2, 0, 0], "ZYX").tolist()])


def _piped(argv: list[str], text: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "eulerlab.cli", *argv], input=text, capture_output=True, text=True,
                          timeout=300)


@pytest.mark.parametrize(("fmt", "text"), [("csv", _TWO_CSV), ("json", _TWO_JSON)], ids=["csv", "json"])
def test_fit_reads_standard_input_in_the_format_given(fmt: str, text: str) -> None:
    proc = _piped(["fit", "-", "--seq", "ZYX", "--format", fmt, "--json", "-"], text)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)  # stdout holds the JSON alone; the table and messages went to stderr
    assert doc["file"] == "-" and [r["status"] for r in doc["rows"]] == ["ok", "ok"], doc
    np.testing.assert_allclose([r["angles"] for r in doc["rows"]], [[0, 0, 0], [np.pi / 2, 0, 0]], atol=1e-15)
    assert "read 2 matrices from standard input" in proc.stderr, proc.stderr


@pytest.mark.parametrize(("argv", "message"), [
    pytest.param(["fit", "-", "--seq", "ZYX"], "FILE - reads standard input, whose format is not guessed: add "
                 "--format csv or --format json", id="no-format"),
    pytest.param(["fit", "examples/imu.npy", "--seq", "ZYX", "--format", "csv"], "--format csv is for FILE - "
                 "(standard input); the format of 'examples/imu.npy' is its suffix", id="format-with-a-file"),
    pytest.param(["fit", "--vectors", "-", "--seq", "ZYX"], "vector observations are read from a file",
                 id="vectors-from-stdin"),
    pytest.param(["fit", "-", "--seq", "ZYX", "--format", "csv", "--scheduler", "tcp://127.0.0.1:9"],
                 "--scheduler fits files", id="scheduler-from-stdin"),
    pytest.param(["fit", "--quaternions", "-", "--layout", "wxyz", "--seq", "ZYX"], "--quaternions - reads standard "
                 "input, whose format is not guessed: add --format csv or --format json", id="quaternions-no-format"),
])
def test_standard_input_without_a_format_or_where_none_is_read_is_one_line(argv: list[str], message: str) -> None:
    proc = subprocess.run([sys.executable, "-m", "eulerlab.cli", *argv], input=_TWO_CSV, capture_output=True,
                          text=True, timeout=300, cwd=Path(__file__).resolve().parents[1])
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and message in lines[0], \
        f"expected exit 2 and one line holding {message!r}, got {proc.returncode}: {proc.stderr}"


def test_posterior_reads_standard_input() -> None:
    proc = _piped(["posterior", "-", "--seq", "ZYX", "--sigma", "0.01", "--format", "csv", "--samples", "2000",
                   "--target-ess", "200", "--json", "-"], _TWO_CSV)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["unit"] == "rad", proc.stdout[:500]


def test_a_json_stream_is_read_up_to_the_limit_and_no_further(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A pipe has no size to check before reading: the reader takes one byte past the limit, then refuses."""
    from eulerlab.io import _readers

    monkeypatch.setattr(_readers, "MAX_JSON_BYTES", 100)
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    writer = threading.Thread(target=lambda: fifo.write_text(_TWO_JSON * 3))  # 600 bytes: within a pipe's buffer
    writer.start()
    with pytest.raises(ValueError, match=r"pipe: more than 100 bytes of JSON"):
        list(_readers.MatrixReader(fifo, kind="json"))
    writer.join(10)
    assert not writer.is_alive(), "the writer should have finished"
