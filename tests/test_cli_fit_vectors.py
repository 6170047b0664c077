"""``eulerlab fit --vectors FILE`` and :func:`eulerlab.io._readers.read_vectors`: every layout (CSV with
and without timestamps, .npy (n, 6k) and (n, k, 2, 3), JSON) gives the numbers ``fit_vectors`` gives
on the same arrays; bad rows are per-row statuses; bad files and options are one-line errors; and
``--loss`` reaches both fits."""

from __future__ import annotations

import io
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

import eulerlab
from eulerlab.cli import main
from eulerlab.fitting import fit_vectors
from eulerlab.io._readers import read_vectors

GRAVITY = np.array([0.0, 0.0, 1.0])
FIELD = np.array([0.5, 0.0, 0.75**0.5])


def _run(argv: list[str]) -> tuple[int, str]:
    buf = io.StringIO()
    code = main(argv, console=Console(file=buf, width=200))
    return code, buf.getvalue()


@pytest.fixture(scope="module")
def recording() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """40 accelerometer + magnetometer rows (body, reference (40, 2, 3), times); row 9 has a NaN,
    row 17 measures the same direction twice (the rotation about it is free)."""
    rng = np.random.default_rng(11)
    rot = eulerlab.compose(np.column_stack([np.linspace(0, 1, 40), np.linspace(0.2, 1.4, 40), np.zeros(40)]), "ZYX")
    reference = np.broadcast_to(np.stack([GRAVITY, FIELD]), (40, 2, 3)).copy()
    body = np.einsum("nji,nkj->nki", rot, reference) + 0.003 * rng.normal(size=(40, 2, 3))
    body[9, 1, 2] = np.nan
    body[17, 1], reference[17, 1] = body[17, 0], reference[17, 0]
    return body, reference, np.arange(40) * 0.01


def _rows(body: np.ndarray, reference: np.ndarray) -> np.ndarray:
    return np.concatenate([body, reference], axis=2).reshape(len(body), -1)  # b1, r1, b2, r2 per row


def _files(tmp: Path, rec: tuple[np.ndarray, np.ndarray, np.ndarray]) -> dict[str, Path]:
    body, reference, t = rec
    rows = _rows(body, reference)
    out = {"csv": tmp / "v.csv", "csv-t": tmp / "vt.csv", "npy-rows": tmp / "v.npy", "npy-k23": tmp / "k.npy",
           "json": tmp / "v.json"}
    np.savetxt(out["csv"], rows, delimiter=",", fmt="%.17g")
    np.savetxt(out["csv-t"], np.column_stack([t, rows]), delimiter=",", fmt="%.17g",
               header="t,bx,by,bz,rx,ry,rz,bx,by,bz,rx,ry,rz", comments="")
    np.save(out["npy-rows"], rows)
    np.save(out["npy-k23"], np.stack([body, reference], axis=2))
    out["json"].write_text(json.dumps({"body": np.where(np.isnan(body), 0, body).tolist(),
                                       "reference": reference.tolist(), "timestamps": t.tolist()}))
    return out


@pytest.mark.parametrize("layout", ["csv", "csv-t", "npy-rows", "npy-k23", "json"])
def test_every_layout_reads_the_same_observations(tmp_path: Path, recording: Any, layout: str) -> None:
    body, reference, t = recording
    got = read_vectors(_files(tmp_path, recording)[layout])
    want = np.where(np.isnan(body), 0, body) if layout == "json" else body  # JSON has no NaN: 0 written
    assert np.array_equal(got.body, want, equal_nan=True), f"{layout}: body differs"
    assert np.array_equal(got.reference, reference), f"{layout}: reference differs"
    has_t = layout in ("csv-t", "json")
    assert (got.timestamps is not None) == has_t and (not has_t or np.array_equal(got.timestamps, t)), layout


def test_cli_rows_equal_fit_vectors(tmp_path: Path, recording: Any) -> None:
    body, reference, _ = recording
    path = _files(tmp_path, recording)["csv-t"]
    code, out = _run(["fit", "--vectors", str(path), "--seq", "ZYX", "--weights", "1,0.09", "--sigma", "0.003",
                      "--json", str(tmp_path / "o.json")])
    assert code == 1, out  # rows 9 and 17 of the recording are flagged
    rows = json.loads((tmp_path / "o.json").read_text())["rows"]
    want = fit_vectors(body, reference, "ZYX", weights=[1, 0.09], sigma=0.003)
    assert len(rows) == 40
    for i, row in enumerate(rows):
        assert row["status"] == want.status[i], f"row {i}: status {row['status']!r} vs {want.status[i]!r}"
        if np.isfinite(want.residual[i]):
            assert row["angles"] == want.angles[i].tolist(), f"row {i}: angles differ from fit_vectors"
    assert rows[9]["angles"] is None and rows[9]["status"] == "non-finite"
    assert rows[17]["status"].startswith("underdetermined (parallel directions)") and rows[17]["angles"] is not None
    assert "fitted 39, flagged 2: non-finite 1 (row 9); underdetermined (parallel directions) 1 (row 17)" in out, out


def test_robust_loss_reaches_both_fits(tmp_path: Path, recording: Any) -> None:
    body, reference, _ = recording
    three = np.concatenate([body, np.broadcast_to([[0.0, 1.0, 0.0]], (40, 1, 3))], axis=1)
    ref3 = np.concatenate([reference, np.broadcast_to([[1.0, 0.0, 0.0]], (40, 1, 3))], axis=1)  # an outlier
    path = tmp_path / "three.npy"
    np.save(path, np.stack([three, ref3], axis=2))
    code, out = _run(["fit", "--vectors", str(path), "--seq", "ZYX", "--loss", "cauchy", "--json",
                      str(tmp_path / "o.json")])
    assert code == 1, out  # rows 9 and 17 of the recording are flagged
    rows = json.loads((tmp_path / "o.json").read_text())["rows"]
    want = fit_vectors(three, ref3, "ZYX", loss="cauchy")
    assert rows[0]["angles"] == want.angles[0].tolist()
    m = eulerlab.compose(np.array([[0.1, 0.2, 0.3]] * 3), "ZYX") + np.array([0.0, 0.0, 0.05])[:, None]
    mpath = tmp_path / "m.npy"
    np.save(mpath, m)
    code, out = _run(["fit", str(mpath), "--seq", "ZYX", "--loss", "huber", "--json", str(tmp_path / "m.json")])
    assert code == 0, out
    head = json.loads((tmp_path / "m.json").read_text())
    assert head["loss"] == "huber" and head["kind"] == "matrices"
    assert head["rows"][0]["angles"] == eulerlab.fitting.fit(m, "ZYX", loss="huber").angles[0].tolist()


@pytest.mark.parametrize(("argv", "message"), [
    (["fit", "--seq", "ZYX"], "got neither"),
    (["fit", "m.npy", "--vectors", "v.csv", "--seq", "ZYX"], "not both"),
    (["fit", "m.npy", "--weights", "1,2", "--seq", "ZYX"], "--weights weighs the directions"),
    (["fit", "--vectors", "VEC", "--weights", "1,2,3", "--seq", "ZYX"], "--weights has 3 values but"),
    (["fit", "--vectors", "VEC", "--seq", "ZYX", "--loss", "huber", "--scale", "-1"], "--scale must be"),
    (["fit", "--vectors", "VEC", "--seq", "ZY"], "three-axis sequence"),
], ids=["neither", "both", "weights-for-matrices", "weights-count", "scale", "two-axes"])
def test_bad_options_are_one_line_errors(tmp_path: Path, recording: Any, capsys: pytest.CaptureFixture[str],
                                         argv: list[str], message: str) -> None:
    vec = _files(tmp_path, recording)["csv"]
    argv = [str(vec) if a == "VEC" else a for a in argv]
    code, out = _run(argv)
    text = out + capsys.readouterr().err
    assert code != 0 and message in text, f"expected an error saying {message!r}, got {text!r}"


@pytest.mark.parametrize(("name", "content", "message"), [
    ("five.csv", "1,2,3,4,5\n", "5 columns; expected 6 numbers per direction"),
    ("word.csv", "0,0,1,0,0,1\n0,0,x,0,0,1\n", "line 2, column 3"),
    ("k.json", '{"body": [[[0, 0, 1]]], "reference": [[[0, 0, 1], [1, 0, 0]]]}',
     "'body' has shape (1, 1, 3) but 'reference' (1, 2, 3)"),
    ("s.json", '{"body": [[[0, 0, "1"]]], "reference": [[[0, 0, 1]]]}', "body[0][0][2] is a string"),
    ("u.json", '{"body": [[[0, 0, 1]]], "reference": [[[0, 0, 1]]], "stars": 1}', "unknown key 'stars'"),
    ("w.json", '{"body": [[[0, 0, 1]]], "reference": [[[0, 0, 1]]], "weights": [1, 2]}', "'weights' has shape (2,)"),
], ids=["five-columns", "bad-cell", "shapes", "string", "unknown-key", "weights-shape"])
def test_bad_files_name_the_problem(tmp_path: Path, name: str, content: str, message: str) -> None:
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(ValueError, match=re.escape(message)):
        read_vectors(path)


def test_bad_npy_shape_says_what_is_expected(tmp_path: Path) -> None:
    path = tmp_path / "bad.npy"
    np.save(path, np.zeros((4, 5)))
    with pytest.raises(ValueError, match=r"expected \(n, k, 2, 3\)"):
        read_vectors(path)
