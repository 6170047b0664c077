"""``eulerlab fit`` streams: every row read is fitted or reported, the table shows the first, the worst
and the flagged rows past a few hundred rows (``--table``), ``--json`` always gets every row as
strict JSON, and chunking changes no number. ``posterior`` gets the same reader errors."""

from __future__ import annotations

import io
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

from eulerlab import so3
from eulerlab.cli import _fit, main
from eulerlab.fitting import fit as run_fit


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
    assert code == 0, out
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
    assert code == 0, out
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
    assert code == 0, out
    assert _table_rows(out) == ["0", "1", "2", "3", "4"], _table_rows(out)
    assert re.search(r"│ 2 .*non-finite", out) and re.search(r"│ 4 .*reflection", out), out
    assert "read 5 matrices from" in out and "lines 2-6; header on line 1" in out, out
    assert "non-finite 1 (row 2)" in out and "reflection (det <= 0) 1 (row 4)" in out, out


def test_chunking_changes_no_number(noisy: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Chunks of 64 rows (the last one shorter) give the same JSON as one fit of the whole file."""
    monkeypatch.setattr(_fit, "CHUNK", 64)
    out_json = tmp_path / "chunked.json"
    assert _run(["fit", str(noisy), "--seq", "ZYX", "--table", "none", "--json", str(out_json)])[0] == 0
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
    sizes: list[int] = []
    real = run_fit

    def counting(matrices: Any, *args: Any, **kwargs: Any) -> Any:
        sizes.append(len(matrices))
        return real(matrices, *args, **kwargs)

    monkeypatch.setattr(_fit, "CHUNK", 64)
    monkeypatch.setattr(_fit, "run_fit", counting)
    path = tmp_path / "m.npy"
    np.save(path, so3.random_rotations(100, seed=3))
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
    assert code == 0, out
    [line] = [ln for ln in out.splitlines() if ln.startswith("profile: ")]
    phases = dict(re.findall(r"([a-z][a-z ]*?) (\d+\.\d+) s", line.split("(total")[0].removeprefix("profile: ")))
    for phase in ("read", "fit", "write", "table", "other"):
        assert phase in phases, f"expected a {phase!r} phase in {line!r}"
    total = float(re.search(r"\(total (\d+\.\d+) s\)", line).group(1))  # type: ignore[union-attr]
    assert sum(map(float, phases.values())) <= total + 0.02, f"the phases add up to more than the total: {line!r}"
