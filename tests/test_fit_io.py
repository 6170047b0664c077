"""Reading measured matrices and the ``eulerlab fit`` command."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from eulerlab import so3
from eulerlab.cli import main
from eulerlab.io._readers import read_matrices


@pytest.fixture
def mats() -> np.ndarray:
    return so3.random_rotations(3, seed=9)


def test_npy_csv_json_round_trip(tmp_path: Path, mats: np.ndarray) -> None:
    np.save(tmp_path / "m.npy", mats)
    rows = "\n".join("%g," % (0.1 * i) + ",".join(repr(float(v)) for v in m.ravel()) for i, m in enumerate(mats))
    (tmp_path / "m.csv").write_text("t,r11,r12,r13,r21,r22,r23,r31,r32,r33\n" + rows + "\n")
    (tmp_path / "m.json").write_text(json.dumps({"matrices": mats.tolist(), "timestamps": [0, 1, 2]}))
    for name in ("m.npy", "m.csv", "m.json"):
        got, stamps = read_matrices(tmp_path / name)
        np.testing.assert_array_equal(got, mats)
        assert (stamps is None) == (name == "m.npy")


@pytest.mark.parametrize("name, text, fragment", [
    ("a.csv", "1,2,3\n", "line 1: 3 columns"),
    ("b.csv", ",".join(["1"] * 9) + "\n" + ",".join(["x"] * 9) + "\n", "line 2, column 1: 'x' is not a number"),
    ("c.json", "[[1, 2]]", "matrix 0 has shape"),
    ("d.json", "[[1, 2,", "line 1, column 8: invalid JSON"),
    ("e.txt.bin", "", "unknown file type"),
], ids=["csv-columns", "csv-text", "json-shape", "json-syntax", "suffix"])
def test_malformed_files_name_the_line(tmp_path: Path, name: str, text: str, fragment: str) -> None:
    (tmp_path / name).write_text(text)
    with pytest.raises(ValueError, match=fragment):
        read_matrices(tmp_path / name)


def test_cli_fit_reports_bad_rows_and_goes_on(tmp_path: Path, mats: np.ndarray,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    m = mats.copy()
    m[1, 0, 0] = np.nan
    m[2] = -m[2]
    np.save(tmp_path / "m.npy", m)
    out = tmp_path / "fit.json"
    assert main(["fit", str(tmp_path / "m.npy"), "--seq", "ZYX", "--sigma", "0.01", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert [r["status"] for r in data["rows"]] == ["ok", "non-finite", "reflection (det <= 0)"]
    assert data["rows"][0]["angles"] is not None and data["rows"][1]["angles"] is None
    assert main(["fit", str(tmp_path / "missing.npy"), "--seq", "ZYX"]) == 2
    assert "no such file" in capsys.readouterr().err
