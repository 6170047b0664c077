"""Reading measured matrices and the ``eulerlab fit`` command; the sources of row blocks and the
thread that reads the next block ahead."""

from __future__ import annotations

import argparse
import json
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from eulerlab import so3
from eulerlab.cli import _fit, main
from eulerlab.fitting import fit as run_fit
from eulerlab.io import Chunk, MatrixReader, Prefetch, RowBlock, Source, VectorChunk, read_vectors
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
    code = main(["fit", str(tmp_path / "m.npy"), "--seq", "ZYX", "--sigma", "0.01", "--json", str(out)])
    assert code == 1, f"rows 1 and 2 are flagged: expected exit 1, got {code}"
    data = json.loads(out.read_text())
    assert [r["status"] for r in data["rows"]] == ["ok", "non-finite", "reflection (det <= 0)"]
    assert data["rows"][0]["angles"] is not None and data["rows"][1]["angles"] is None
    assert main(["fit", str(tmp_path / "missing.npy"), "--seq", "ZYX"]) == 2
    assert "no such file" in capsys.readouterr().err


# ------------------------------------------------------------------- sources, blocks, prefetch
def test_every_input_is_a_source_of_row_blocks(tmp_path: Path) -> None:
    """Matrix files (CSV, JSON, .npy) and vector files are :class:`eulerlab.io.Source` s: blocks in
    row order that share :class:`eulerlab.io.RowBlock` (start, size, lines, timestamps, done of
    total), ``describe()``, and ``row_count()`` where the rows are known up front."""
    mats = so3.random_rotations(10, seed=2)
    np.save(tmp_path / "m.npy", mats)
    (tmp_path / "m.csv").write_text("\n".join(",".join(repr(float(v)) for v in m.ravel()) for m in mats) + "\n")
    (tmp_path / "m.json").write_text(json.dumps(mats.tolist()))
    body = np.tile([[[1.0, 0, 0], [0, 1.0, 0]]], (10, 1, 1))
    np.save(tmp_path / "v.npy", np.stack([body, body], axis=2))
    sources: list[tuple[Source, int | None]] = [(MatrixReader(tmp_path / "m.npy", chunk=4), 10),
                                                (MatrixReader(tmp_path / "m.csv", chunk=4), None),
                                                (MatrixReader(tmp_path / "m.json", chunk=4), None),
                                                (read_vectors(tmp_path / "v.npy", chunk=4), 10)]
    for source, known in sources:
        blocks = list(source)
        assert [b.start for b in blocks] == [0, 4, 8] and [b.size for b in blocks] == [4, 4, 2], source.describe()
        assert all(isinstance(b, RowBlock) for b in blocks), [type(b) for b in blocks]
        assert all(isinstance(b, Chunk | VectorChunk) for b in blocks)
        assert blocks[-1].done == blocks[-1].total and source.row_count() == known, source.describe()
        lines = [b.lines for b in blocks]
        assert all(x is None for x in lines) or np.concatenate(lines).tolist() == list(range(1, 11)), lines
        assert source.describe().startswith("read 10 "), source.describe()


def test_prefetch_keeps_the_order_and_reads_at_most_depth_ahead() -> None:
    made: list[int] = []

    def items() -> Iterator[int]:
        for i in range(20):
            made.append(i)
            yield i

    with Prefetch(items(), depth=2) as ahead:
        got = []
        for x in ahead:
            time.sleep(0.002)  # the thread has time to run ahead: no further than depth items
            assert len(made) <= x + 3, f"read {len(made)} items while the caller holds item {x}"
            got.append(x)
    assert got == list(range(20))


def test_prefetch_raises_the_sources_error_after_the_items_before_it() -> None:
    error = ValueError("m.csv: line 7, column 2: 'x' is not a number")

    def items() -> Iterator[int]:
        yield 1
        yield 2
        raise error

    ahead = Prefetch(items())
    assert next(ahead) == 1 and next(ahead) == 2
    with pytest.raises(ValueError) as caught:
        next(ahead)
    assert caught.value is error, "the caller gets the source's own exception"
    with pytest.raises(StopIteration):
        next(ahead)


def test_prefetch_close_stops_the_thread_and_closes_the_source() -> None:
    closed = threading.Event()

    def items() -> Iterator[int]:
        try:
            yield from range(10**9)
        finally:
            closed.set()

    with Prefetch(items()) as ahead:
        assert next(ahead) == 0
    assert closed.is_set(), "leaving the with block should close the source's iterator"
    assert not any(t.name.startswith("eulerlab-prefetch") and t.is_alive() for t in threading.enumerate())


def test_a_lazy_input_is_a_source_of_fitted_blocks(tmp_path: Path) -> None:
    """``eulerlab fit``'s lazy inputs (Parquet here) are sources like the files: row blocks in
    order, already fitted by dask, with the rows known up front."""
    pytest.importorskip("dask.array", reason="lazy inputs need the dask extra")
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    mats = so3.random_rotations(300, seed=4)
    flat = mats.reshape(300, 9)
    pq.write_table(pa.table({f"r{i}": flat[:, i] for i in range(9)}), str(tmp_path / "m.parquet"), row_group_size=120)
    args = argparse.Namespace(file=str(tmp_path / "m.parquet"), vectors=None, quaternions=None, ulog=None,
                              rosbag=None, scheduler=None, sigma=None, loss="l2", scale=None, weights=None)
    source: Source = _fit._LazySource(args, "ZYX")
    blocks = list(source)
    assert [b.start for b in blocks] == [0, 120, 240] and [b.size for b in blocks] == [120, 120, 60]
    assert all(isinstance(b, RowBlock) and b.lines is None for b in blocks) and source.row_count() == 300
    np.testing.assert_allclose(np.concatenate([_fit._fitted(b).angles for b in blocks]),  # type: ignore[arg-type]
                               run_fit(mats, "ZYX").angles, rtol=0, atol=1e-12)
    assert source.describe().startswith("read 300 matrices from"), source.describe()
