"""Faults of the readers and of ``--out`` (the review "Nothing lost, nothing destroyed"):

* CSV memory is bounded by a block and a chunk whatever the line ends or the line lengths: measured
  for real (peak RSS of an ``eulerlab fit`` subprocess, from ``os.wait4``) on 1e6-row LF and CR-only
  files, a file of one 300 MB line (refused after reading about 2 MiB of it) and a JSON file over
  the size limit (refused before it is read). LF, CRLF, CR and mixed line ends read alike, at every
  block boundary, with either bulk parser (pyarrow's, numpy's).
* A JSON object that gives a key twice is refused, naming the key and the object's line, in every
  JSON reader (matrices, tables, vectors).
* A Zarr chunk that is missing (its fill value would be fitted) or corrupt, an empty store, a store
  of 0 rows, a truncated, corrupt or empty Parquet file: one line and exit 2.
* ``--out`` never removes or replaces what is not its own earlier result: not the input (by any
  spelling, through a symbolic link), nothing inside or around it, not a foreign folder or file.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

from eulerlab.cli import main
from eulerlab.fitting import fit
from eulerlab.io._readers import (
    CSV_BLOCK,
    MAX_JSON_BYTES,
    MAX_LINE,
    _csv_texts,
    read_matrices,
    read_table,
    read_vectors,
)

from .test_fuzz_readers import csv_parser

pytest.importorskip("dask.array", reason="the store paths need the dask extra (pip install 'eulerlab[dask]')")
zarr = pytest.importorskip("zarr")
pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

from eulerlab.io._stores import RESULTS_MARK, ResultWriter, check_output  # noqa: E402

MiB = 1 << 20
RSS_LIMIT_MIB = 200  # the target: `eulerlab fit FILE.csv --seq ZYX` of any CSV stays under this
ROW = b"0.36,0.48,-0.8,-0.8,0.6,0,0.48,0.64,0.6"  # a rotation matrix, row-major
ROT = np.array(ROW.decode().split(","), dtype=float).reshape(3, 3)


# ------------------------------------------------------------------------------------- helpers
#: the tests that read CSV values: each runs once with each bulk parser (pyarrow's, numpy's)
_CSV_READS = {"test_line_ends_read_alike", "test_a_line_just_under_the_cap_is_read",
              "test_a_line_over_the_cap_is_one_error_naming_it", "test_pieces_count_their_lines_like_splitlines"}


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if metafunc.function.__name__ in _CSV_READS:
        metafunc.parametrize("bulk_parser", ["pyarrow", "numpy"], indirect=True, scope="module")


@pytest.fixture(scope="module", autouse=True)
def bulk_parser(request: pytest.FixtureRequest) -> Any:
    """The bulk CSV parser of the tests in :data:`_CSV_READS`; the others keep the default."""
    name = getattr(request, "param", None)
    with csv_parser(name) if name is not None else contextlib.nullcontext():
        yield name or "default"


#: Runs the command in argv[2:] and writes its peak RSS (KiB) to argv[1]. A process keeps the peak
#: RSS of its parent at fork time (Linux carries it across exec), so the measured process is forked
#: from this small wrapper, never from the (large) test process.
_RSS_WRAPPER = ("import resource, subprocess, sys; code = subprocess.call(sys.argv[2:]); "
                "open(sys.argv[1], 'w').write(str(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)); "
                "sys.exit(code)")


def _fit_rss(argv: list[str], tmp: Path) -> tuple[int, str, float]:
    """Run ``eulerlab <argv>`` in a fresh process: (exit code, stdout + stderr, its peak RSS in MiB,
    from ``getrusage(RUSAGE_CHILDREN)`` in a wrapper process that does nothing else)."""
    out, rss = tmp / "child.out", tmp / "child.rss"
    with open(out, "wb") as fh:
        code = subprocess.call([sys.executable, "-c", _RSS_WRAPPER, str(rss), sys.executable, "-c",
                                "import sys; from eulerlab.cli import main; sys.exit(main(sys.argv[1:]))", *argv],
                               stdout=fh, stderr=subprocess.STDOUT, env={**os.environ, "COLUMNS": "200"})
    text = out.read_text(errors="replace")
    peak = int(rss.read_text()) / 1024  # ru_maxrss is in KiB on Linux
    out.unlink()
    rss.unlink()
    return code, text, peak


def _cli(argv: list[Any]) -> tuple[int, str]:
    """``eulerlab <argv>`` in this process: (exit code, everything printed)."""
    buf = io.StringIO()
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main([str(a) for a in argv], console=Console(file=buf, width=300))
    return code, buf.getvalue() + err.getvalue()


def _error_line(text: str) -> str:
    lines = [ln for ln in text.splitlines() if "error" in ln]
    assert len(lines) == 1, f"expected exactly one error line, got {text!r}"
    return lines[0]


def _tree(path: Path) -> dict[str, bytes]:
    """Every file under ``path`` (or the file itself) and its bytes: to check nothing changed."""
    if path.is_file():
        return {"": path.read_bytes()}
    return {str(f.relative_to(path)): f.read_bytes() for f in sorted(path.rglob("*")) if f.is_file()}


def _matrices(n: int, seed: int = 0) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.random(n, random_state=seed).as_matrix()


# ------------------------------------------------------------------------ CSV: memory, measured
def _write_rows(path: Path, n: int, end: bytes) -> None:
    with open(path, "wb") as fh:
        block = (ROW + end) * 10_000
        for _ in range(n // 10_000):
            fh.write(block)


@pytest.mark.slow  # 10-20 s each, nearly all of it the fit of 1e6 rows
@pytest.mark.parametrize("end", [b"\n", b"\r"], ids=["lf-1e6-rows", "cr-only-1e6-rows"])
def test_fit_of_a_million_rows_stays_under_the_memory_target(tmp_path: Path, end: bytes) -> None:
    path = tmp_path / "export.csv"
    _write_rows(path, 1_000_000, end)
    code, text, rss = _fit_rss(["fit", str(path), "--seq", "ZYX", "--table", "none"], tmp_path)
    path.unlink()
    assert code == 0, f"expected exit 0, got {code}: {text[-500:]!r}"
    assert "read 1000000 matrices" in text and "lines 1-1000000" in text, (
        f"expected all 1e6 rows on lines 1-1000000, got {text[-500:]!r}")
    assert rss < RSS_LIMIT_MIB, f"expected a peak RSS under {RSS_LIMIT_MIB} MiB, got {rss:.0f} MiB"


@pytest.mark.slow  # 5-20 s, nearly all of it the fit of 3e6 rows
def test_fit_of_three_million_quaternions_stays_under_the_memory_target(tmp_path: Path) -> None:
    """The quaternion reader streams as the matrix reader does: 3e6 rows of 5 columns (a 70 MB file)
    in 112 MiB, where reading the file whole took 367 MiB (measured 2026-12-25)."""
    path = tmp_path / "attitude.csv"
    with open(path, "wb") as fh:
        block = b"".join(b"%d,0.5,0.5,-0.5,0.5\n" % i for i in range(10_000))
        for _ in range(300):
            fh.write(block)
    code, text, rss = _fit_rss(["fit", "--quaternions", str(path), "--layout", "wxyz", "--seq", "ZYX", "--sigma",
                                "0.01", "--table", "none"], tmp_path)
    path.unlink()
    assert code == 0, f"expected exit 0, got {code}: {text[-500:]!r}"
    assert "read 3000000 quaternions of 5 columns" in text and "lines 1-3000000" in text, (
        f"expected all 3e6 rows on lines 1-3000000, got {text[-500:]!r}")
    assert rss < RSS_LIMIT_MIB, f"expected a peak RSS under {RSS_LIMIT_MIB} MiB, got {rss:.0f} MiB"


def test_a_300_mb_line_is_refused_in_bounded_memory(tmp_path: Path) -> None:
    path = tmp_path / "one-line.csv"
    with open(path, "wb") as fh:
        fh.write(ROW + b"\r\n" + ROW + b"\n")
        piece = b"1," * (8 * MiB)  # 16 MiB per write
        for _ in range(300 * MiB // len(piece)):
            fh.write(piece)
    code, text, rss = _fit_rss(["fit", str(path), "--seq", "ZYX"], tmp_path)
    path.unlink()
    line = _error_line(text)
    assert code == 2, f"expected exit 2, got {code}: {text!r}"
    assert "line 3 is longer than" in line and "bytes so far without a line end" in line, (
        f"expected the error to name line 3 and its length so far, got {line!r}")
    assert rss < RSS_LIMIT_MIB, f"expected a peak RSS under {RSS_LIMIT_MIB} MiB, got {rss:.0f} MiB"


def test_a_json_file_over_the_limit_is_refused_before_it_is_read(tmp_path: Path) -> None:
    path = tmp_path / "big.json"
    with open(path, "wb") as fh:
        fh.truncate(MAX_JSON_BYTES + 1)  # sparse: the size is checked before any byte is read
    code, text, rss = _fit_rss(["fit", str(path), "--seq", "ZYX"], tmp_path)
    line = _error_line(text)
    assert code == 2, f"expected exit 2, got {code}: {text!r}"
    assert f"{MAX_JSON_BYTES + 1} bytes of JSON" in line and ".npy, CSV or Zarr" in line, (
        f"expected the size and the formats to use instead, got {line!r}")
    assert rss < RSS_LIMIT_MIB, f"expected a peak RSS under {RSS_LIMIT_MIB} MiB, got {rss:.0f} MiB"


@pytest.mark.parametrize("reader", ["matrices", "table", "vectors"])
def test_every_json_reader_refuses_a_file_over_the_limit(tmp_path: Path, reader: str) -> None:
    path = tmp_path / "big.json"
    with open(path, "wb") as fh:
        fh.truncate(MAX_JSON_BYTES + 1)
    read = {"matrices": read_matrices, "vectors": read_vectors,
            "table": lambda p: read_table(p, widths=(3,), name="angles", expected="expected 3 angles")}[reader]
    with pytest.raises(ValueError) as err:
        read(path)
    assert f"{MAX_JSON_BYTES + 1} bytes of JSON" in str(err.value), f"expected the size named, got {err.value}"


# ------------------------------------------------------------------------------ CSV: line ends
LINE_ENDS = {"lf": [b"\n"], "crlf": [b"\r\n"], "cr": [b"\r"], "mixed": [b"\n", b"\r\n", b"\r"]}


@pytest.mark.parametrize("ends", LINE_ENDS.values(), ids=LINE_ENDS.keys())
@pytest.mark.parametrize("last", [True, False], ids=["ends-with-a-line-end", "no-final-line-end"])
def test_line_ends_read_alike(tmp_path: Path, ends: list[bytes], last: bool) -> None:
    rows = [ROW.replace(b"0.36", str(0.36 + i / 1000).encode()) for i in range(7)]
    text = b"# comment" + ends[0] + b"a,b,c,d,e,f,g,h,i" + ends[-1]
    text += b"".join(r + ends[i % len(ends)] for i, r in enumerate(rows))
    path = tmp_path / "m.csv"
    path.write_bytes(text if last else text.rstrip(b"\r\n"))
    mats, stamps = read_matrices(path)
    want = np.array([r.decode().split(",") for r in rows], dtype=float).reshape(-1, 3, 3)
    assert np.array_equal(mats, want), f"expected the 7 rows, got {mats.shape}: {mats[:, 0, 0]}"
    table = read_table(path, widths=(9,), name="rows", expected="expected 9")
    assert table.lines is not None and table.lines.tolist() == list(range(3, 10)), (
        f"expected the rows on lines 3-9, got {table.lines}")
    assert table.header_line == 2, f"expected the header on line 2, got {table.header_line}"


@pytest.mark.parametrize("block", [1, 2, 3, 5, 64], ids=lambda b: f"block-{b}")
def test_blocks_split_lines_like_splitlines_at_every_boundary(tmp_path: Path, block: int) -> None:
    data = b"1,2\r\n3\r\r\n\n4\r5\n\r\n6,7,8\r"
    path = tmp_path / "x.csv"
    path.write_bytes(data)
    with open(path, "rb") as fh:
        got = [line for text, _ in _csv_texts(fh, path, block=block, max_line=64)
               for line in text.splitlines(keepends=True)]
    assert got == data.splitlines(keepends=True), f"expected {data.splitlines(keepends=True)}, got {got}"


@pytest.mark.parametrize("block", [1, 2, 3, 5, 64, 1 << 20], ids=lambda b: f"block-{b}")
def test_pieces_count_their_lines_like_splitlines(tmp_path: Path, block: int) -> None:
    """The pieces the parser gets hold whole lines (never half a CRLF) and say how many: together
    they are the file, and each count is what ``bytes.splitlines`` finds in the piece. A file of
    CRLF, blank and CR-only lines reads every row."""
    data = b"1,2\r\n3\r\r\n\n4\r5\n\r\n6,7,8\r" + (ROW + b"\r\n") * 40 + (ROW + b"\r") * 40 + ROW
    path = tmp_path / "x.csv"
    path.write_bytes(data)
    with open(path, "rb") as fh:
        pieces = list(_csv_texts(fh, path, block=block, max_line=1 << 20))
    assert b"".join(text for text, _ in pieces) == data, "the pieces should be the file, in order"
    for text, count in pieces:
        found = len(text.splitlines())
        assert count == found, f"{text[:80]!r}: counted {count} lines, bytes.splitlines finds {found}"
    assert all(not a.endswith(b"\r") or not b.startswith(b"\n") for (a, _), (b, _) in zip(pieces, pieces[1:])), (
        "a CRLF was split between two pieces")
    path.write_bytes((ROW + b"\r\n") * 50 + b"\n" + (ROW + b"\r") * 50)
    mats, _ = read_matrices(path)
    assert mats.shape == (100, 3, 3) and np.array_equal(mats[-1], ROT), f"expected 100 rows, got {mats.shape}"


def test_a_cr_only_file_streams_in_blocks(tmp_path: Path) -> None:
    path = tmp_path / "cr.csv"
    path.write_bytes((ROW + b"\r") * (3 * CSV_BLOCK // len(ROW)))
    with open(path, "rb") as fh:
        sizes = [len(text) for text, _ in _csv_texts(fh, path)]
    assert len(sizes) >= 3 and max(sizes) <= CSV_BLOCK + MAX_LINE, (
        f"expected blocks of at most {CSV_BLOCK + MAX_LINE} bytes, got {len(sizes)} blocks, the largest {max(sizes)}")


LONG = {
    "no-line-end": (ROW + b"\n" + b"1," * (MAX_LINE // 2 + 10), "line 2 is longer than"),
    "ended-long-line": (ROW + b"\r" + b"1," * (MAX_LINE // 2 + 10) + b"\r" + ROW, "line 2 is 10"),
    "long-header": (b"h" * (MAX_LINE + 1) + b"\n" + ROW, "line 1 is 10"),
}


@pytest.mark.parametrize("data, message", LONG.values(), ids=LONG.keys())
def test_a_line_over_the_cap_is_one_error_naming_it(tmp_path: Path, data: bytes, message: str) -> None:
    path = tmp_path / "long.csv"
    path.write_bytes(data)
    with pytest.raises(ValueError) as err:
        read_matrices(path)
    text = str(err.value)
    assert message in text and str(MAX_LINE) in text and "\n" not in text and str(path) in text, (
        f"expected one line naming {message!r} and the cap {MAX_LINE}, got {text!r}")


def test_a_line_just_under_the_cap_is_read(tmp_path: Path) -> None:
    path = tmp_path / "wide.csv"
    pad = b" " * (MAX_LINE - len(ROW) - 1)  # spaces around a cell are allowed
    path.write_bytes(ROW + b"\n" + ROW + pad + b"\n")
    mats, _ = read_matrices(path)
    assert mats.shape == (2, 3, 3) and np.array_equal(mats[1], ROT), f"expected 2 rows, got {mats.shape}"


# ----------------------------------------------------------------------------- JSON: duplicates
DUPLICATES = {
    "matrices-top": ('{"matrices": [[1,0,0,0,1,0,0,0,1]],\n "matrices": [[1,0,0,0,1,0,0,0,1]]}', "matrices",
                     "'matrices'", "line 1, column 1"),
    "matrices-timestamps": ('{"timestamps": [0],\n"matrices": [[1,0,0,0,1,0,0,0,1]], "timestamps": [1]}',
                            "matrices", "'timestamps'", "line 1, column 1"),
    "nested": ('[\n [1,0,0,0,1,0,0,0,1],\n  {"a": 1, "a": 2}]', "matrices", "'a'", "line 3, column 3"),
    "table": ('{"angles": [[1, 2, 3]], "angles": [[4, 5, 6]]}', "table", "'angles'", "line 1, column 1"),
    "vectors": ('{"body": [[[1,0,0]]], "reference": [[[1,0,0]]],\n"body": [[[0,1,0]]]}', "vectors", "'body'",
                "line 1, column 1"),
    "vectors-weights": ('{"body": [[[1,0,0]]], "reference": [[[1,0,0]]], "weights": [1], "weights": [2]}',
                        "vectors", "'weights'", "line 1, column 1"),
}


@pytest.mark.parametrize("text, reader, key, where", DUPLICATES.values(), ids=DUPLICATES.keys())
def test_a_key_given_twice_is_refused_by_every_json_reader(tmp_path: Path, text: str, reader: str, key: str,
                                                           where: str) -> None:
    path = tmp_path / "dup.json"
    path.write_text(text)
    read = {"matrices": read_matrices, "vectors": read_vectors,
            "table": lambda p: read_table(p, widths=(3,), name="angles", expected="expected 3 angles")}[reader]
    with pytest.raises(ValueError) as err:
        read(path)
    message = str(err.value)
    assert f"gives the key {key} twice" in message and where in message and str(path) in message, (
        f"expected the key {key} and {where!r} named, got {message!r}")


def test_json_without_duplicates_still_reads(tmp_path: Path) -> None:
    path = tmp_path / "ok.json"
    path.write_text('{"matrices": [[[1,0,0],[0,1,0],[0,0,1]]], "timestamps": [0.5]}')
    mats, stamps = read_matrices(path)
    assert np.array_equal(mats[0], np.eye(3)) and stamps is not None and stamps.tolist() == [0.5], (
        f"expected the identity at t=0.5, got {mats}, {stamps}")


# ------------------------------------------------------------------------------- Zarr and Parquet
N = 10


def _zarr_store(path: Path, *, fmt: int = 3, stamps: bool = True) -> np.ndarray:
    m = _matrices(N)
    group = zarr.open_group(str(path), mode="w", zarr_format=fmt)
    group.create_array("matrices", shape=m.shape, chunks=(4, 3, 3), dtype="f8")[:] = m
    if stamps:
        group.create_array("timestamps", shape=(N,), chunks=(4,), dtype="f8")[:] = np.arange(N) + 1.0
    return m


def _chunk_file(store: Path, array: str, i: int, fmt: int = 3) -> Path:
    ndim = 3 if array == "matrices" else 1
    key = ("c/" + "/".join([str(i)] + ["0"] * (ndim - 1))) if fmt == 3 else ".".join([str(i)] + ["0"] * (ndim - 1))
    path = store / array / key
    assert path.is_file(), f"expected the chunk file {path}"
    return path


def _expect_refusal(argv: list[Any], *needles: str | tuple[str, ...]) -> str:
    code, text = _cli(argv)
    line = _error_line(text)
    assert code == 2, f"expected exit 2, got {code}: {text!r}"
    missing = [n for n in needles if not any(alt in line for alt in ((n,) if isinstance(n, str) else n))]
    assert not missing, f"expected the error to name {missing}, got {line!r}"
    return line


def test_the_zarr_store_itself_fits(tmp_path: Path) -> None:
    m = _zarr_store(tmp_path / "m.zarr")
    code, text = _cli(["fit", tmp_path / "m.zarr", "--seq", "ZYX", "--out", tmp_path / "r.zarr", "--table", "none"])
    assert code == 0, f"expected exit 0, got {code}: {text!r}"
    angles = zarr.open_group(str(tmp_path / "r.zarr"), mode="r")["angles"][:]
    assert np.allclose(angles, fit(m, "ZYX").angles), "expected the angles of fit() in r.zarr"


MISSING = {
    "matrices-v3": ("matrices", 1, 3, "chunk 1 (rows 4-7)"),
    "last-chunk": ("matrices", 2, 3, "chunk 2 (rows 8-9)"),
    "timestamps": ("timestamps", 0, 3, "chunk 0 (rows 0-3)"),
    "matrices-v2": ("matrices", 1, 2, "chunk 1 (rows 4-7)"),
}


@pytest.mark.parametrize("array, i, fmt, rows", MISSING.values(), ids=MISSING.keys())
def test_a_missing_zarr_chunk_is_refused_not_fitted(tmp_path: Path, array: str, i: int, fmt: int, rows: str) -> None:
    store = tmp_path / "m.zarr"
    _zarr_store(store, fmt=fmt)
    _chunk_file(store, array, i, fmt).unlink()
    _expect_refusal(["fit", store, "--seq", "ZYX"], str(store), f"array '{array}'", rows, "missing")


def test_a_missing_chunk_of_vectors_is_refused(tmp_path: Path) -> None:
    store = tmp_path / "v.zarr"
    group = zarr.open_group(str(store), mode="w")
    body = np.tile([[[1.0, 0, 0], [0, 1.0, 0]]], (N, 1, 1))
    for name in ("body", "reference"):
        group.create_array(name, shape=body.shape, chunks=(5, 2, 3), dtype="f8")[:] = body
    (store / "reference" / "c" / "1" / "0" / "0").unlink()
    _expect_refusal(["fit", "--vectors", store, "--seq", "ZYX"], "array 'reference'", "chunk 1 (rows 5-9)")


CORRUPT = {
    "garbage": lambda b: b"\x28\xb5\x2f\xfd" + b"\x00" * 40,
    "truncated": lambda b: b[: len(b) // 2],
    "bit-flips": lambda b: b[:8] + bytes(x ^ 0x5A for x in b[8:]),
}


@pytest.mark.parametrize("damage", CORRUPT.values(), ids=CORRUPT.keys())
@pytest.mark.parametrize("array", ["matrices", "timestamps"])
def test_a_corrupt_zarr_chunk_is_one_line(tmp_path: Path, damage: Any, array: str) -> None:
    store = tmp_path / "m.zarr"
    _zarr_store(store)
    chunk = _chunk_file(store, array, 1)
    chunk.write_bytes(damage(chunk.read_bytes()))
    _expect_refusal(["fit", store, "--seq", "ZYX", "--table", "none"], str(store), f"array '{array}'",
                    "chunk 1 (rows 4-7)", "cannot be read")


def _empty_folder(p: Path) -> None:
    p.mkdir()


def _group_without_arrays(p: Path) -> None:
    zarr.open_group(str(p), mode="w")


def _zero_rows(p: Path) -> None:
    zarr.open_group(str(p), mode="w").create_array("matrices", shape=(0, 3, 3), chunks=(4, 3, 3), dtype="f8")


def _never_written(p: Path) -> None:
    zarr.open_group(str(p), mode="w").create_array("matrices", shape=(8, 3, 3), chunks=(4, 3, 3), dtype="f8")


EMPTY = {
    "empty-folder": (_empty_folder, "not a Zarr array or group"),
    "no-arrays": (_group_without_arrays, "needs a 'matrices' array"),
    "zero-rows": (_zero_rows, "has no rows"),
    "never-written": (_never_written, "chunk 0 (rows 0-3) is missing"),
}


@pytest.mark.parametrize("make, message", EMPTY.values(), ids=EMPTY.keys())
def test_an_empty_zarr_store_is_an_error(tmp_path: Path, make: Any, message: str) -> None:
    make(tmp_path / "e.zarr")
    _expect_refusal(["fit", tmp_path / "e.zarr", "--seq", "ZYX"], message)


def _parquet(path: Path, n: int = 600, group: int = 150) -> None:
    m = _matrices(n).reshape(n, 9)
    pq.write_table(pa.table({f"m{j}": m[:, j] for j in range(9)}), str(path), row_group_size=group,
                   compression="zstd", write_page_checksum=True)


def _flip_middle(path: Path) -> None:
    data = bytearray(path.read_bytes())
    for i in range(len(data) // 3, len(data) // 3 + 64):
        data[i] ^= 0xFF
    path.write_bytes(bytes(data))


def _zero_middle(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 4: len(data) // 2] = bytes(len(data) // 2 - len(data) // 4)
    path.write_bytes(bytes(data))


PARQUET = {
    "truncated": (lambda p: p.write_bytes(p.read_bytes()[: p.stat().st_size // 2]), "not a Parquet file"),
    "empty-file": (lambda p: p.write_bytes(b""), "not a Parquet file"),
    "bit-flips-in-a-page": (_flip_middle, "cannot be read"),
    "zeroed-pages": (_zero_middle, "cannot be read"),
    "zero-rows": (lambda p: pq.write_table(pa.table({f"m{j}": pa.array([], pa.float64()) for j in range(9)}), str(p)),
                  "no rows"),
}


@pytest.mark.parametrize("damage, message", PARQUET.values(), ids=PARQUET.keys())
def test_a_damaged_parquet_file_is_one_line(tmp_path: Path, damage: Any, message: str) -> None:
    path = tmp_path / "m.parquet"
    _parquet(path)
    damage(path)
    _expect_refusal(["fit", path, "--seq", "ZYX", "--table", "none"], str(path), message)


# ---------------------------------------------------------------------------------------- --out
@pytest.fixture
def store(tmp_path: Path) -> Path:
    _zarr_store(tmp_path / "m.zarr")
    return tmp_path / "m.zarr"


def _foreign_folder(p: Path) -> Path:
    p.mkdir()
    (p / "thesis.txt").write_text("four years of work")
    (p / "sub").mkdir()
    (p / "sub" / "data.bin").write_bytes(b"\x00\x01")
    return p


def _unrelated_parquet(p: Path) -> Path:
    pq.write_table(pa.table({"x": [1.0, 2.0]}), str(p))
    return p


def _old_unmarked_results(p: Path) -> Path:
    zarr.open_group(str(p), mode="w").create_array("angles", shape=(2, 3), dtype="f8")
    return p


OUT_REFUSED = {
    # without inputs= from the CLI the store is refused as unmarked; with them, as the input
    "out-is-the-input": (lambda t, s: s, ("not an eulerlab zarr results store", "is the input")),
    "foreign-folder-zarr": (lambda t, s: _foreign_folder(t / "x.zarr"), "thesis.txt"),
    "foreign-folder-parquet": (lambda t, s: _foreign_folder(t / "x.parquet"), "folder"),
    "unrelated-parquet": (lambda t, s: _unrelated_parquet(t / "x.parquet"),
                          "not an eulerlab parquet results store"),
    "file-named-zarr": (lambda t, s: ((t / "x.zarr").write_text("notes"), t / "x.zarr")[1], "existing file"),
    "symlink-to-input": (lambda t, s: ((t / "l.zarr").symlink_to(s), t / "l.zarr")[1],
                         ("symbolic link", "is the input")),
    "symlink-elsewhere": (lambda t, s: ((t / "l.zarr").symlink_to(t / "nowhere"), t / "l.zarr")[1], "symbolic link"),
    "old-unmarked-results": (lambda t, s: _old_unmarked_results(t / "old.zarr"),
                             "not an eulerlab zarr results store"),
}


@pytest.mark.parametrize("make, message", OUT_REFUSED.values(), ids=OUT_REFUSED.keys())
def test_out_never_replaces_what_is_not_its_own_result(tmp_path: Path, store: Path, make: Any, message: str) -> None:
    out = make(tmp_path, store)
    before, input_before = _tree(out), _tree(store)
    _expect_refusal(["fit", store, "--seq", "ZYX", "--out", out, "--table", "none"], message)
    assert _tree(out) == before, f"expected {out} unchanged"
    assert _tree(store) == input_before, f"expected the input {store} unchanged"
    assert not list(tmp_path.glob(".*.tmp")), "a temporary output was left behind"


def _same_by_another_spelling(t: Path, s: Path) -> Path:
    (t / "sub").mkdir()
    return t / "sub" / ".." / s.name


REFUSED_INPUTS = {
    "the-input": (lambda t, s: s, "is the input"),
    "another-spelling": (_same_by_another_spelling, "is the input"),
    "symlink-to-input": (lambda t, s: ((t / "l.zarr").symlink_to(s), t / "l.zarr")[1], "is the input"),
    "inside-the-input": (lambda t, s: s / "r.zarr", "is inside the input"),
    "holds-the-input": (lambda t, s: t / "r.zarr", "holds the input"),
}


@pytest.mark.parametrize("make, message", REFUSED_INPUTS.values(), ids=REFUSED_INPUTS.keys())
def test_the_writer_refuses_the_input_by_any_path(tmp_path: Path, store: Path, make: Any, message: str) -> None:
    inputs = [store]
    if message == "holds the input":  # an input inside the output folder
        (tmp_path / "r.zarr").mkdir()
        inputs = [tmp_path / "r.zarr" / "m.parquet"]
        _parquet(inputs[0])
    out = make(tmp_path, store)
    before = _tree(inputs[0])
    with pytest.raises(ValueError) as err:
        ResultWriter(out, N, 3, False, 4, inputs=inputs)
    assert message in str(err.value) and str(out) in str(err.value), (
        f"expected {message!r} naming {out}, got {err.value}")
    assert _tree(inputs[0]) == before, "expected the input unchanged"


def test_a_relative_spelling_of_the_input_is_refused(tmp_path: Path, store: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path / "m.zarr")
    with pytest.raises(ValueError) as err:
        check_output("../m.zarr", inputs=[store])
    assert "is the input" in str(err.value), f"expected '../m.zarr' seen as the input {store}, got {err.value}"


@pytest.mark.parametrize("name", ["r.zarr", "r.parquet"])
def test_an_earlier_result_and_an_empty_folder_may_be_replaced(tmp_path: Path, store: Path, name: str) -> None:
    out = tmp_path / name
    if name.endswith(".zarr"):
        out.mkdir()  # an empty folder: nothing to lose
    for run in ("first", "again"):
        code, text = _cli(["fit", store, "--seq", "ZYX", "--out", out, "--table", "none"])
        assert code == 0, f"{run}: expected exit 0, got {code}: {text!r}"
    if name.endswith(".zarr"):
        mark = zarr.open_group(str(out), mode="r").attrs["eulerlab"]
    else:
        import json

        mark = json.loads(pq.read_schema(str(out)).metadata[b"eulerlab"])
    assert mark == RESULTS_MARK, f"expected the results mark {RESULTS_MARK}, got {mark}"
    assert not list(tmp_path.glob(".*.tmp")) and not list(tmp_path.glob(".*.old")), "temporary files were left"


def test_a_foreign_store_put_in_place_during_the_fit_is_not_replaced(tmp_path: Path) -> None:
    out = tmp_path / "r.zarr"
    writer = ResultWriter(out, 2, 3, False, 4)
    _foreign_folder(out)  # appears while the fit runs
    with pytest.raises(ValueError) as err:
        writer.close()
    assert "thesis.txt" in str(err.value), f"expected the refusal to name what is there, got {err.value}"
    assert (out / "thesis.txt").read_text() == "four years of work", "expected the foreign folder untouched"
    assert not list(tmp_path.glob(".*.tmp")), "expected the temporary result removed"


def test_a_parquet_input_given_as_its_own_out_is_untouched(tmp_path: Path) -> None:
    path = tmp_path / "m.parquet"
    _parquet(path)
    before = path.read_bytes()
    _expect_refusal(["fit", path, "--seq", "ZYX", "--out", path, "--table", "none"], str(path))
    assert path.read_bytes() == before, "expected the input Parquet file unchanged"
    with pytest.raises(ValueError) as err:
        ResultWriter(path, 600, 3, False, 150, inputs=[path])
    assert "is the input" in str(err.value), f"expected the writer to refuse its input, got {err.value}"
