"""Reading measured matrices that never guesses: ``.npy``, CSV and JSON.

* CSV: 9 comma-separated numbers per line (a row-major matrix), or 10 (a timestamp, then the
  matrix). Blank lines and lines starting with ``#`` are skipped. The first other line is a header
  only if *none* of its cells is a number; a line with some numbers and one bad cell is an error
  naming the line and the column. A UTF-8 byte-order mark and CRLF line ends are accepted; cells
  may be quoted (``"0.5"``). Numbers are ASCII: an empty cell, a non-ASCII character or a byte
  that is not UTF-8 in a data line is an error naming the line, the column (or byte) and the
  problem. Header and comment lines may hold any bytes (they are never used). Lines end with LF,
  CRLF or a lone CR (old Mac exports), mixed freely; each counts as one line end. The file is read
  in blocks of :data:`CSV_BLOCK` bytes and parsed with a C parser, pyarrow's where pyarrow is
  installed (:data:`PYARROW_CSV`), else numpy's; a block either parser refuses is re-read in pieces
  and line by line, which reads what they do not (comments, quotes, blank lines) and names the
  first bad cell, so the values and the messages are the same with either. Memory is bounded by a
  block and a chunk whatever the line ends; a line longer than :data:`MAX_LINE` bytes is an error
  naming the line, found without reading the rest of it.
* JSON: a list of matrices (3 lists of 3 numbers, or 9 numbers each), or
  ``{"matrices": [...], "timestamps": [...]}``. Strings, booleans, nulls, objects, ragged lists,
  unknown keys, a key given twice in one object and deep nesting are errors naming the entry (or
  the line). Parsed whole, so a file over :data:`MAX_JSON_BYTES` is refused before it is read (use
  CSV, .npy or Zarr for files of millions of rows).
* ``.npy``: a float or integer array of shape (n, 3, 3), (n, 9) or (3, 3), memory-mapped so big
  files stream. Not-an-npy files, pickled object arrays, structured, complex, boolean or string
  dtypes, other shapes, a corrupt header and truncated or over-long data are errors.

Other numeric tables (angles, quaternions: rows of a few numbers) are read by :func:`read_table`
with the same rules and messages, and vector observations by :func:`read_vectors`.

Every error is one ``ValueError`` whose message starts with the file name. NaN and infinite
entries are kept: the fit reports those rows as bad.
"""

from __future__ import annotations

import functools
import io
import json
import math
import sys
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO, NamedTuple

import numpy as np

from .._extras import needs

__all__ = ["DEFAULT_CHUNK", "PYARROW_CSV", "QUATERNION_WIDTHS", "STDIN", "STREAM_KINDS", "Chunk", "MatrixReader",
           "QuaternionChunk", "QuaternionFile", "QuaternionReader", "RowBlock", "Table", "VectorChunk", "VectorFile",
           "iter_matrices", "read_matrices", "read_quaternions", "read_rosbag", "read_table", "read_ulog",
           "read_vectors"]

#: the formats a stream (standard input, a pipe) can be read in: ``--format`` with ``-``
STREAM_KINDS = ("csv", "json")
#: where ``-`` (standard input) is read from
STDIN = "/dev/stdin"

#: Rows per chunk by default: a size class of the fit (2**14, no padding, compiled once).
DEFAULT_CHUNK = 16384
#: The longest CSV line accepted, in bytes with its line end (1 MiB). A matrix row is 9 or 10
#: numbers (under 300 bytes even with 17 digits, quotes and spaces) and a vector row at most
#: 6 * 256 + 1 numbers (about 40 kB); a longer "line" is not a table of rows (a file with no line
#: ends, binary data), and holding it would make memory grow with the line.
MAX_LINE = 1 << 20
#: Bytes read from a CSV file at a time (1 MiB): memory holds one block of lines plus a chunk of values.
CSV_BLOCK = 1 << 20
#: The largest JSON file read, in bytes (16 MiB: about 160 000 matrices of 6-digit numbers). JSON is
#: parsed whole into Python objects, about 8 times the file's size in memory for such numbers and up
#: to 30 times for files of small integers (peak RSS of ``eulerlab fit``: about 170 MiB, at worst
#: about 550 MiB), so a larger file is refused before it is read, with a pointer to the formats that
#: stream in bounded memory (CSV, .npy, Zarr, Parquet).
MAX_JSON_BYTES = 16 << 20

_BOM = b"\xef\xbb\xbf"
_CSV_WIDTHS = "expected 9 (a row-major matrix) or 10 (a timestamp, then the matrix)"
_NPY_MAGIC = b"\x93NUMPY"
#: the longest .npy header read (numpy's own default, 10,000 bytes, is for untrusted files too; a
#: header of an (n, 3, 3) array is under 200)
_NPY_MAX_HEADER = 1 << 20


@dataclass(frozen=True, kw_only=True)
class RowBlock:
    """What every block of consecutive rows of a source holds besides the rows themselves (an
    :class:`eulerlab.io.Block`): :class:`Chunk` (matrices), :class:`VectorChunk` (vector
    observations) and the fitted blocks of ``eulerlab fit``'s lazy inputs add the rows and ``size``.

    Attributes:
        timestamps: (k,) float64, or None when the source has none.
        lines: (k,) int64: the 1-based CSV line of each row, or None (JSON, .npy, stores).
        start: the 0-based index of the block's first row in the source.
        done: progress after this block, in units of ``total``.
        total: the size of the work: bytes (CSV, JSON) or rows (.npy, vector files, stores).
    """

    timestamps: np.ndarray | None
    lines: np.ndarray | None
    start: int
    done: int
    total: int

    @property
    def size(self) -> int:
        """The number of rows in the block (each kind of block counts its own rows)."""
        raise NotImplementedError(f"{type(self).__name__} does not say how many rows it holds")


@dataclass(frozen=True, kw_only=True)
class Chunk(RowBlock):
    """A block of consecutive rows of a matrix file: ``matrices`` (k, 3, 3) float64, and the
    fields of :class:`RowBlock` (timestamps, lines, start, done, total)."""

    matrices: np.ndarray

    @property
    def size(self) -> int:
        """The number of rows in the block."""
        return len(self.matrices)


class _ReadSoFar:
    """What a reader that streams has read so far, for its one-line account: ``rows``, the CSV lines
    of the first and last row and of the header, whether the rows had timestamps, and the file's
    rows where its format says them before the end (``row_count()``)."""

    def __init__(self) -> None:
        self.rows = 0
        self.header_line: int | None = None
        self.first_line: int | None = None
        self.last_line: int | None = None
        self.has_timestamps = False
        self._known_rows: int | None = None

    def _advance(self, start: int, count: int, lines: np.ndarray | None, stamped: bool) -> None:
        """Note a block of ``count`` rows from row ``start``, with its CSV ``lines`` (or None)."""
        self.rows = start + count
        self.has_timestamps = stamped
        if lines is not None and len(lines):
            self.first_line = int(lines[0]) if self.first_line is None else self.first_line
            self.last_line = int(lines[-1])

    def _account(self, stamped: bool | None = None) -> str:
        """`` (lines 2-61; header on line 1; with timestamps)``, as far as read (``stamped``: whether
        to say "with timestamps", default: whether the rows had them)."""
        return _account(self.first_line, self.last_line, self.header_line,
                        self.has_timestamps if stamped is None else stamped)

    def row_count(self) -> int | None:
        """The number of rows of the whole file once its first chunk is read, where the format says
        it before the end (.npy: its header; JSON: parsed whole, for quaternions); None where it is
        known only at the end (CSV)."""
        return self._known_rows


class MatrixReader(_ReadSoFar):
    """Iterate over the matrices of a file in chunks of ``chunk`` rows (the last may be shorter).

    After (or during) iteration: ``rows`` (rows read so far), ``first_line`` / ``last_line`` (CSV
    line numbers of the first and last row), ``header_line`` (CSV: the header's line, or None),
    ``kind`` ("csv", "json" or "npy"), ``describe()`` (a one-line account of what was read) and
    ``row_count()`` (.npy: the rows of the file, known from its header). A source
    (:class:`eulerlab.io.Source`) of :class:`Chunk` s.

    Raises (while iterating):
        ValueError: one line naming the file and the problem (line and column, entry, dtype...).
    """

    def __init__(self, path: str | Path, *, chunk: int = DEFAULT_CHUNK, kind: str | None = None):
        if int(chunk) < 1:
            raise ValueError(f"chunk must be a positive number of rows, got {chunk!r}")
        super().__init__()
        self.path = Path(path)
        self.chunk = int(chunk)
        p = self.path
        if p.is_dir():
            raise ValueError(f"{str(p)!r} is a folder; expected a .npy, .csv or .json file of rotation matrices")
        if kind is not None:  # given (standard input, a pipe): read as a stream, never guessed
            if kind not in STREAM_KINDS:
                raise ValueError(f"{str(p)!r}: {kind!r} cannot be read as a stream; expected one of "
                                 f"{', '.join(STREAM_KINDS)} (a .npy is read by offset: save it to a file)")
            if not p.exists():
                raise ValueError(f"no such file: {str(p)!r}; expected a {kind} stream of rotation matrices")
            self.kind = kind
        elif not p.is_file():
            raise ValueError(f"no such file: {str(p)!r}; expected a .npy, .csv or .json file of rotation matrices")
        else:
            suffix = p.suffix.lower()
            kinds = {".npy": "npy", ".json": "json", ".csv": "csv", ".txt": "csv"}
            if suffix not in kinds:
                raise ValueError(f"{str(p)!r}: unknown file type {suffix!r}; expected .npy, .csv or .json")
            self.kind = kinds[suffix]

    def __iter__(self) -> Iterator[Chunk]:
        source = {"npy": self._npy, "json": self._json, "csv": self._csv}[self.kind]()
        for ch in source:
            self._advance(ch.start, len(ch.matrices), ch.lines, ch.timestamps is not None)
            yield ch
        if self.rows == 0:
            raise ValueError(f"{self.path}: no matrices found{self._empty_reason}")

    _empty_reason = ""

    def read(self) -> tuple[np.ndarray, np.ndarray | None]:
        """Every row: (matrices (n, 3, 3) float64, timestamps (n,) or None), read chunk by chunk."""
        chunks = list(self)
        mats = np.concatenate([c.matrices for c in chunks])
        stamps = None if chunks[0].timestamps is None else np.concatenate(
            [c.timestamps for c in chunks if c.timestamps is not None])
        return mats, stamps

    def row(self, i: int) -> np.ndarray | None:
        """The matrix (3, 3) of row ``i`` (0-based), or None past the last row; the whole file is
        read (and checked), one chunk at a time, keeping only that row."""
        found = None
        for ch in self:
            if ch.start <= i < ch.start + len(ch.matrices):
                found = ch.matrices[i - ch.start].copy()
        return found

    def describe(self) -> str:
        """E.g. ``read 60 matrices from imu.csv (lines 2-61; header on line 1; with timestamps)``."""
        where = "standard input" if str(self.path) == STDIN else str(self.path)
        return f"read {self.rows} matrices from {where}{self._account()}"

    # ----------------------------------------------------------------------------------- .npy
    def _npy(self) -> Iterator[Chunk]:
        p = self.path
        shape, fortran, dtype, offset = _npy_header(p)
        _npy_check(p, shape, dtype, offset)
        n = 1 if len(shape) == 2 and shape == (3, 3) else shape[0]
        if n == 0:
            self._empty_reason = f" (an array of shape {shape})"
            return
        self._known_rows = n
        if shape == (3, 3):  # one matrix: a batch of one
            shape = (1, 3, 3)
        for block, start, stop in _npy_chunks(p, shape, fortran, dtype, offset, self.chunk):
            yield Chunk(matrices=block.reshape(-1, 3, 3), timestamps=None, lines=None, start=start, done=stop, total=n)

    # ----------------------------------------------------------------------------------- JSON
    def _json(self) -> Iterator[Chunk]:
        mats, stamps = _read_json(self.path)
        total = self.path.stat().st_size
        n = len(mats)
        for start in range(0, n, self.chunk):
            stop = min(n, start + self.chunk)
            yield Chunk(matrices=mats[start:stop], timestamps=None if stamps is None else stamps[start:stop],
                        lines=None, start=start, done=total if stop == n else int(total * stop / n), total=total)

    # ------------------------------------------------------------------------------------ CSV
    def _csv(self) -> Iterator[Chunk]:
        parser = _CsvParser(self.path)
        for values, lines, start, done, total in _chunked_csv(parser, self.chunk):
            self.header_line = parser.header_line
            yield self._csv_chunk(values, lines, start, done, total)
        self.header_line = parser.header_line
        self._empty_reason = f" ({parser.why_empty()})"

    def _csv_chunk(self, values: np.ndarray, lines: np.ndarray, start: int, done: int, total: int) -> Chunk:
        stamped = values.shape[1] == 10
        return Chunk(matrices=(values[:, 1:] if stamped else values).reshape(-1, 3, 3),
                     timestamps=values[:, 0].copy() if stamped else None, lines=lines, start=start, done=done,
                     total=total)


def _account(first_line: int | None, last_line: int | None, header_line: int | None, stamped: bool) -> str:
    """What a reader's one-line account adds after the file: `` (lines 2-61; header on line 1; with
    timestamps)``, each part where it applies (nothing where none does)."""
    parts = [*([f"lines {first_line}-{last_line}"] if first_line is not None else []),
             *([f"header on line {header_line}"] if header_line is not None else []),
             *(["with timestamps"] if stamped else [])]
    return f" ({'; '.join(parts)})" if parts else ""


def _npy_chunks(p: Path, shape: tuple[int, ...], fortran: bool, dtype: np.dtype[Any], offset: int,
                chunk: int) -> Iterator[tuple[np.ndarray, int, int]]:
    """The rows of a checked ``.npy`` file (memory-mapped), ``chunk`` at a time: (a float64 copy of the
    rows, the first row's index, the index past the last). Memory is bounded by a chunk."""
    data = np.memmap(p, dtype=dtype, mode="r", offset=offset, shape=shape, order="F" if fortran else "C")
    n = shape[0]
    for start in range(0, n, chunk):
        yield np.array(data[start : start + chunk], dtype=np.float64), start, min(n, start + chunk)


def _chunked_csv(parser: _CsvParser, chunk: int) -> Iterator[tuple[np.ndarray, np.ndarray, int, int, int]]:
    """The data rows of ``parser``'s file in blocks of ``chunk`` rows (the last may be shorter), read
    a block of bytes at a time: (values (k, width), 1-based lines (k,), the 0-based index of the
    first row, bytes read so far (the size, for the last block), the file's size in bytes (0 for a
    stream)). Memory is bounded by a block of bytes and a chunk of values."""
    p = parser.path
    total = p.stat().st_size
    done = start = have = 0
    values: list[np.ndarray] = []
    lines: list[np.ndarray] = []
    with open(p, "rb") as fh:
        for text, count in _csv_texts(fh, p):
            done += len(text)
            v, ln = parser.parse(text, count)
            if len(v):
                values.append(v)
                lines.append(ln)
                have += len(v)
            while have >= chunk:
                v, ln = (values[0], lines[0]) if len(values) == 1 else (np.concatenate(values), np.concatenate(lines))
                yield v[:chunk], ln[:chunk], start, done, total
                start += chunk
                have -= chunk
                values, lines = ([v[chunk:]], [ln[chunk:]]) if have else ([], [])
    if have:
        yield np.concatenate(values), np.concatenate(lines), start, total, total


def iter_matrices(path: str | Path, *, chunk: int = DEFAULT_CHUNK) -> Iterator[Chunk]:
    """The file's matrices in :class:`Chunk` s of ``chunk`` rows; memory is bounded by a chunk
    (CSV, .npy) or by the file (JSON). See :class:`MatrixReader` for what was read."""
    return iter(MatrixReader(path, chunk=chunk))


def read_matrices(path: str | Path) -> tuple[np.ndarray, np.ndarray | None]:
    """(matrices (n, 3, 3) float64, timestamps (n,) or None) from a ``.npy``, CSV or JSON file.

    Args:
        path: a ``.npy`` ((n, 3, 3), (n, 9) or (3, 3)), CSV (9 numbers per line, or 10 with a timestamp
            first) or JSON file.

    Returns:
        (matrices (n, 3, 3) float64, timestamps (n,) or None).

    Raises:
        ValueError: one line naming the file and the problem (see the module docstring).

    Examples:
        >>> import tempfile, pathlib
        >>> from eulerlab.fitting import read_matrices
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "m.csv"
        >>> _ = path.write_text("t,r11,r12,r13,r21,r22,r23,r31,r32,r33\\n0.5,1,0,0,0,1,0,0,0,1\\n")
        >>> m, t = read_matrices(path)
        >>> m.shape, t.tolist()
        ((1, 3, 3), [0.5])
    """
    return MatrixReader(path).read()


# ---------------------------------------------------------------------------------------- CSV
def _count_lines(data: bytes) -> int:
    """How many lines ``data`` holds as :meth:`bytes.splitlines` counts them (LF, CRLF and a lone CR
    each end one; a last line without a line end counts too), without making the lines."""
    n = data.count(b"\n")
    if b"\r" in data:
        n += data.count(b"\r") - data.count(b"\r\n")
    return n + (1 if data and data[-1] not in b"\r\n" else 0)


def _first_line_length(data: bytes) -> int:
    """The length in bytes of the first line of ``data`` with its line end (all of ``data`` if none)."""
    lf, cr = data.find(b"\n"), data.find(b"\r")
    if cr < 0 or 0 <= lf < cr:
        return lf + 1 if lf >= 0 else len(data)
    return cr + 2 if data[cr + 1 : cr + 2] == b"\n" else cr + 1


def _csv_texts(fh: BinaryIO, p: Path, *, block: int = CSV_BLOCK,
               max_line: int = MAX_LINE) -> Iterator[tuple[bytes, int]]:
    """The binary file ``fh`` in pieces of complete lines, (the bytes, how many lines), about ``block``
    bytes each: every piece ends with a line end (LF, CRLF or a lone CR) except the file's last line,
    which may have none. Memory is bounded by ``block + max_line`` bytes whatever the line ends: a
    CR-only file streams like an LF one. The lines themselves are not made.

    Raises:
        ValueError: naming the line and its length (so far) when a line is over ``max_line``
            bytes; found after reading at most ``block + max_line`` bytes of it.
    """
    pending = b""  # the start of a line whose end has not been read yet (or a CR that may be CRLF's)
    lineno = 0  # complete lines handed out so far
    while data := fh.read(block):
        fresh = len(data)
        if pending:
            data = pending + data
        cut = max(data.rfind(b"\n"), data.rfind(b"\r", 0, len(data) - 1)) + 1  # a last CR may be half a CRLF
        text, pending = data[:cut], data[cut:]
        if len(text) > max_line:  # only then can a complete line be too long
            # every line but the first (which holds what was pending) lies inside the bytes just read
            lines = text.splitlines(keepends=True) if fresh > max_line else [text[: _first_line_length(text)]]
            for i, line in enumerate(lines):
                if len(line) > max_line:
                    raise ValueError(f"{p}: line {lineno + i + 1} is {len(line)} bytes long; expected lines of at "
                                     f"most {max_line} bytes (rows of a few comma-separated numbers)")
        count = _count_lines(text)
        if len(pending) > max_line:
            raise ValueError(f"{p}: line {lineno + count + 1} is longer than {max_line} bytes ({len(pending)} "
                             "bytes so far without a line end); expected rows of a few comma-separated numbers, "
                             "one per line")
        lineno += count
        if text:
            yield text, count
    if pending:
        yield pending, 1


def _number(cell: str) -> float | None:
    """The value of one CSV cell, or None if it is not an ASCII number (surrounding spaces and
    one pair of double quotes allowed; no underscores, no hex)."""
    s = cell.strip(" \t\r\n\f\v")
    if len(s) >= 2 and s[0] == s[-1] == '"':
        s = s[1:-1].strip(" \t\f\v")
    if not s or not s.isascii() or "_" in s or not s.isprintable():
        return None
    try:
        return float(s)
    except ValueError:
        return None


@functools.cache
def _pyarrow_csv() -> tuple[Any, Any] | None:
    """(``pyarrow``, ``pyarrow.csv``) where pyarrow is installed (the dask extra), else None (numpy's
    parser reads the bulk then); imported on the first CSV block (the import takes 0.05-0.1 s and
    about 45 MB), not by reading JSON or .npy."""
    try:
        import pyarrow
        import pyarrow.csv
    except ImportError:
        return None
    return pyarrow, pyarrow.csv


@functools.cache
def _arrow_options(pa: Any, csv: Any, width: int) -> tuple[list[str], Any, Any]:
    """pyarrow.csv's column names, parse and convert options for rows of ``width`` numbers, read as
    :func:`_number` reads them or refused: no quotes, escapes, null values or skipped blank lines,
    every column float64."""
    names = [f"c{j}" for j in range(width)]
    parse = csv.ParseOptions(delimiter=",", quote_char=False, double_quote=False, escape_char=False,
                             newlines_in_values=False, ignore_empty_lines=False)
    convert = csv.ConvertOptions(column_types={name: pa.float64() for name in names}, null_values=[],
                                 strings_can_be_null=False, quoted_strings_can_be_null=False, check_utf8=False)
    return names, parse, convert


def _arrow_values(modules: tuple[Any, Any], text: bytes, width: int) -> np.ndarray | None:
    """The lines of ``text`` (ASCII, no quotes or comments) through pyarrow's CSV parser (``modules``:
    :func:`_pyarrow_csv`): (k, width) float64, or None if it refuses a line (a blank line, a cell
    that is not a number, another number of cells). The GIL is released while it parses."""
    pa, csv = modules
    names, parse, convert = _arrow_options(pa, csv, width)
    # one block, parsed in this thread (the caller may be a reader thread beside the fit)
    read = csv.ReadOptions(column_names=names, use_threads=False, block_size=max(len(text), 1 << 16) + 1)
    try:
        table = csv.read_csv(pa.py_buffer(text), read_options=read, parse_options=parse, convert_options=convert)
    except Exception:  # noqa: BLE001 - any refusal: the line-by-line parser names it
        return None
    if table.num_columns != width:
        return None
    out = np.empty((table.num_rows, width))
    for j, column in enumerate(table.columns):
        if column.null_count or column.type != pa.float64():
            return None
        at = 0
        for piece in column.chunks:  # the values buffer as it is: pyarrow's to_numpy imports pandas (40 MB)
            out[at : at + len(piece), j] = np.frombuffer(piece.buffers()[1], dtype=np.float64, count=len(piece),
                                                         offset=8 * piece.offset)
            at += len(piece)
    return out


def _numpy_values(text: bytes) -> np.ndarray | None:
    """The lines of ``text`` (ASCII, no quotes or comments) through numpy's C parser (``np.loadtxt``):
    (k, columns) float64, or None if it refuses them."""
    if b"\r" in text:  # CRLF or lone CR line ends: LF for numpy
        text = text.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "input contained no data": a blank piece, handled by the caller
            values: np.ndarray = np.loadtxt(io.StringIO(text.decode("ascii")), delimiter=",", comments=None,
                                            dtype=np.float64, ndmin=2, quotechar=None)
    except Exception:  # noqa: BLE001 - any failure: the line-by-line parser names it
        return None
    return values


#: Use pyarrow's CSV parser for the bulk of CSV data where pyarrow is installed (about 5 times as fast
#: as numpy's, and it releases the GIL); False: numpy's only. Both read exactly the numbers that the
#: line-by-line parser reads (anything else goes to it, which names the first bad cell), so the values
#: and the errors are the same either way; the tests run both.
PYARROW_CSV = True
#: Lines handed to the bulk parser at a time after it refused a whole piece of the file.
_RETRY_LINES = 256


class _CsvParser:
    """Turns pieces of the file (complete lines) into (values (k, width), line numbers (k,)), keeping
    the state between pieces: the line count, the header and the width."""

    def __init__(self, path: Path, widths: tuple[int, ...] = (9, 10), widths_text: str = _CSV_WIDTHS):
        self.path = path
        self.widths, self.widths_text = widths, widths_text  # the allowed numbers of columns, and how to say so
        self.lineno = 0  # lines consumed so far
        self.offset = 0  # bytes consumed so far
        self.width: int | None = None
        self.width_line = 0
        self.header_line: int | None = None
        self.header: tuple[str, ...] | None = None  # the header's cells, stripped (never used as numbers)
        self.lines_seen = False

    def parse(self, text: bytes, count: int) -> tuple[np.ndarray, np.ndarray]:
        """(values (k, width) float64, 1-based line numbers (k,)) of the data lines among the ``count``
        lines of ``text`` (a piece of :func:`_csv_texts`). The lines go to a bulk C parser all at once;
        if it refuses them, in pieces of :data:`_RETRY_LINES`, and a refused piece line by line (which
        skips blank and comment lines, reads quoted cells and names the first bad cell)."""
        parts: list[np.ndarray] = []
        lines: list[np.ndarray] = []
        block: list[bytes] | None = None
        if self.width is None:  # up to the first data line (the header, the width): line by line
            block = text.splitlines(keepends=True)
            i = 0
            while self.width is None and i < len(block):
                self._slow(block[i : i + 1], parts, lines)
                i += 1
            block = block[i:]
            text, count = b"".join(block), len(block)
        if count:
            values = self._fast(text, count)
            if values is not None:
                self._take(values, len(text), parts, lines)
            else:
                block = text.splitlines(keepends=True) if block is None else block
                for i in range(0, len(block), _RETRY_LINES):
                    piece = block[i : i + _RETRY_LINES]
                    data = b"".join(piece)
                    values = self._fast(data, len(piece))
                    if values is not None:
                        self._take(values, len(data), parts, lines)
                    else:
                        self._slow(piece, parts, lines)
        if not parts:
            return np.empty((0, self.width or 9)), np.empty(0, dtype=np.int64)
        if len(parts) == 1:
            return parts[0], lines[0]
        return np.concatenate(parts), np.concatenate(lines)

    def why_empty(self) -> str:
        """Why a file of no data lines has none: ``only a header, on line 1``, ``only blank and
        comment lines`` or ``the file is empty``."""
        if self.header_line is not None:
            return f"only a header, on line {self.header_line}"
        return "only blank and comment lines" if self.lines_seen else "the file is empty"

    def _take(self, values: np.ndarray, size: int, parts: list[np.ndarray], lines: list[np.ndarray]) -> None:
        """Keep the bulk parser's ``values`` of the next ``len(values)`` lines (``size`` bytes)."""
        parts.append(values)
        lines.append(np.arange(self.lineno + 1, self.lineno + 1 + len(values), dtype=np.int64))
        self.lineno += len(values)
        self.offset += size

    def _slow(self, piece: list[bytes], parts: list[np.ndarray], lines: list[np.ndarray]) -> None:
        rows: list[list[float]] = []
        numbers: list[int] = []
        for raw in piece:
            self.lineno += 1
            values = self._line(raw)
            self.offset += len(raw)
            if values is not None:
                rows.append(values)
                numbers.append(self.lineno)
        if rows:
            parts.append(np.array(rows, dtype=np.float64))
            lines.append(np.array(numbers, dtype=np.int64))

    def _fast(self, text: bytes, count: int) -> np.ndarray | None:
        """The ``count`` lines of ``text`` through a C parser (pyarrow's where installed and
        :data:`PYARROW_CSV` is set, else numpy's), or None if they hold anything these parsers do
        not read exactly like :meth:`_line` (non-ASCII, comments, quotes, blank lines, errors, and
        ``nan(...)``, which pyarrow reads as NaN but Python's ``float`` refuses)."""
        if not text.isascii() or b"#" in text or b'"' in text or b"_" in text or b"(" in text:
            return None
        width = self.width or 9
        modules = _pyarrow_csv() if PYARROW_CSV else None
        values = _numpy_values(text) if modules is None else _arrow_values(modules, text, width)
        if values is None or values.shape != (count, width):
            return None
        return values

    def _line(self, raw: bytes) -> list[float] | None:
        """The numbers of one line; None for a blank, comment or header line."""
        p, lineno = self.path, self.lineno
        if lineno == 1 and raw.startswith(_BOM):
            raw = raw[len(_BOM):]
            self.offset += len(_BOM)
        elif lineno == 1 and raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
            raise ValueError(f"{p}: line 1: the file is UTF-16 text (byte-order mark {raw[:2].hex(' ')}); "
                             "expected ASCII or UTF-8 CSV")
        body = raw.rstrip(b"\r\n")
        stripped = body.strip(b" \t\f\v")
        self.lines_seen = True
        if not stripped or stripped.startswith(b"#"):
            return None
        if self.width is None and self.header_line is None:
            cells = body.decode("utf-8", errors="replace").split(",")
            if all(_number(c) is None for c in cells):
                self.header_line = lineno
                self.header = tuple(c.strip(" \t\r\n\f\v\ufeff").strip('"').strip() for c in cells)
                return None
        try:
            text = body.decode("utf-8")
        except UnicodeDecodeError as exc:
            byte = body[exc.start]
            raise ValueError(f"{p}: line {lineno}, byte {exc.start + 1} (file offset {self.offset + exc.start}): "
                             f"byte 0x{byte:02X} is not UTF-8 (Latin-1 or another 8-bit encoding?); "
                             "expected ASCII numbers") from None
        cells = text.split(",")
        values = []
        for col, cell in enumerate(cells, start=1):
            v = _number(cell)
            if v is None:
                raise ValueError(f"{p}: line {lineno}, column {col}: {_why_not_a_number(cell)}")
            values.append(v)
        if self.width is None:
            if len(values) not in self.widths:
                raise ValueError(f"{p}: line {lineno}: {len(values)} columns; {self.widths_text}")
            self.width, self.width_line = len(values), lineno
        elif len(values) != self.width:
            raise ValueError(f"{p}: line {lineno}: {len(values)} columns, but line {self.width_line} has "
                             f"{self.width}; {self.widths_text}")
        return values


def _why_not_a_number(cell: str) -> str:
    s = cell.strip()
    if not s:
        return "empty cell; expected a number"
    odd = next((ch for ch in s if not ch.isascii() or not ch.isprintable()), None)
    if odd is not None:
        return f"{_short(s)} has the character {odd!r} (U+{ord(odd):04X}); expected an ASCII number"
    hint = ""
    if ";" in s or "\t" in s or " " in s.strip('"'):
        hint = " (cells are separated by ',')"
    return f"{_short(s)} is not a number{hint}"


def _short(s: str, n: int = 40) -> str:
    return repr(s) if len(s) <= n else repr(s[:n]) + "..."


# --------------------------------------------------------------------------------------- JSON
class _DuplicateKey(Exception):
    """A JSON object names ``key`` twice (raised by :func:`_unique_keys`)."""

    def __init__(self, key: str, start: int | None = None):
        super().__init__(key)
        self.key, self.start = key, start


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """The ``object_pairs_hook`` of the JSON readers: a dict, or :class:`_DuplicateKey` for a key
    given twice (``json`` would silently keep the last value)."""
    out = dict(pairs)
    if len(out) != len(pairs):
        seen: set[str] = set()
        for key, _ in pairs:
            if key in seen:
                raise _DuplicateKey(key)
            seen.add(key)
    return out


def _duplicate_at(text: str) -> int | None:
    """The offset of the first object (``{``) of ``text`` that names a key twice; None if it cannot
    be found. Only run after the fast parse found a duplicate: parses again with the pure-Python
    scanner (whose object parser sees offsets), handing each array and object to the C scanner
    first, so only the values that hold the duplicate are parsed in Python."""
    untyped: Any = json  # the pure-Python parts of json are not in its type stubs
    plain: Any = json.JSONDecoder(parse_int=float, object_pairs_hook=_unique_keys)
    fast = plain.scan_once  # the C scanner where there is one

    def parse_object(s_and_end: tuple[str, int], strict: bool, scan_once: Any, object_hook: Any,
                     pairs_hook: Any, memo: Any = None) -> tuple[Any, int]:
        start = s_and_end[1] - 1
        try:
            result: tuple[Any, int] = fast(s_and_end[0], start)
            return result
        except _DuplicateKey:
            pass

        def hook(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
            try:
                return _unique_keys(pairs)
            except _DuplicateKey as exc:
                raise _DuplicateKey(exc.key, start) from None

        result = untyped.decoder.JSONObject(s_and_end, strict, scan_once, object_hook, hook, memo)
        return result

    def parse_array(s_and_end: tuple[str, int], scan_once: Any) -> tuple[Any, int]:
        try:
            result: tuple[Any, int] = fast(s_and_end[0], s_and_end[1] - 1)
            return result
        except _DuplicateKey:
            pass
        result = untyped.decoder.JSONArray(s_and_end, scan_once)
        return result

    decoder: Any = json.JSONDecoder(parse_int=float, object_pairs_hook=_unique_keys)
    decoder.parse_object, decoder.parse_array = parse_object, parse_array
    decoder.scan_once = untyped.scanner.py_make_scanner(decoder)
    try:
        decoder.decode(text)
    except _DuplicateKey as exc:
        return exc.start
    except (ValueError, RecursionError):
        return None
    return None


def _load_json(p: Path, expected: str = "a list of 3 x 3 matrices") -> Any:
    """The parsed JSON of ``p`` (integers read as floats); a ValueError naming the file, the line and
    the column (or the byte) for text that is not UTF-8 JSON or an object that names a key twice,
    and for a file over :data:`MAX_JSON_BYTES` (before reading it). ``expected`` says what the file
    should hold."""
    size = p.stat().st_size
    with open(p, "rb") as fh:  # read at most one byte past the limit: a pipe has no size to check first
        raw = b"" if size > MAX_JSON_BYTES else fh.read(MAX_JSON_BYTES + 1)
    if size > MAX_JSON_BYTES or len(raw) > MAX_JSON_BYTES:
        said = f"{size} bytes" if size > MAX_JSON_BYTES else f"more than {MAX_JSON_BYTES} bytes"
        raise ValueError(f"{p}: {said} of JSON ({max(size, len(raw)) / 2**20:.0f} MiB); JSON files are read whole, "
                         f"up to {MAX_JSON_BYTES} bytes ({MAX_JSON_BYTES >> 20} MiB): write larger data as .npy, CSV "
                         "or Zarr, which are read in chunks")
    try:
        text = raw.decode(json.detect_encoding(raw))
    except UnicodeDecodeError as exc:
        raise ValueError(f"{p}: byte {exc.start} (0x{raw[exc.start]:02X}) is not {exc.encoding.upper()}; "
                         "expected UTF-8 JSON") from None
    del raw
    if text.startswith("\ufeff"):
        text = text[1:]
    try:
        return json.loads(text, parse_int=float, object_pairs_hook=_unique_keys)
    except _DuplicateKey as exc:
        start = _duplicate_at(text)
        where = "a JSON object" if start is None else (
            f"the JSON object at line {text.count(chr(10), 0, start) + 1}, "
            f"column {start - text.rfind(chr(10), 0, start)}")
        raise ValueError(f"{p}: {where} gives the key {_short(exc.key)} twice; expected each key once (a JSON "
                         "reader would silently keep the last value)") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{p}: line {exc.lineno}, column {exc.colno}: invalid JSON ({exc.msg})") from None
    except RecursionError:
        raise ValueError(f"{p}: JSON nested too deeply (over {sys.getrecursionlimit()} levels); "
                         f"expected {expected}") from None
    except ValueError as exc:  # e.g. a number the float parser refuses
        raise ValueError(f"{p}: invalid JSON ({str(exc).splitlines()[0][:100]})") from None


def _read_json(p: Path) -> tuple[np.ndarray, np.ndarray | None]:
    data = _load_json(p)
    stamps: Any = None
    if isinstance(data, dict):
        unknown = sorted(set(data) - {"matrices", "timestamps"})
        if unknown:
            raise ValueError(f"{p}: unknown key {unknown[0]!r}; a JSON object holds 'matrices' and optionally "
                             "'timestamps'")
        if "matrices" not in data:
            raise ValueError(f"{p}: a JSON object needs a 'matrices' list (and optionally 'timestamps')")
        stamps = data.get("timestamps")
        data = data["matrices"]
    if not isinstance(data, list):
        raise ValueError(f"{p}: the matrices are {_kind(data)}; expected a list of 3 x 3 matrices")
    if not data:
        raise ValueError(f"{p}: no matrices found (an empty list)")
    flat = np.empty((len(data), 9))
    for i, m in enumerate(data):
        flat[i] = _json_matrix(p, i, m)
    return flat.reshape(-1, 3, 3), _json_stamps(p, stamps, len(data), "matrices")


def _json_stamps(p: Path, stamps: Any, n: int, what: str) -> np.ndarray | None:
    """The ``timestamps`` list of a JSON file (None when absent): n numbers, one per row of ``what``."""
    if stamps is None:
        return None
    if not isinstance(stamps, list):
        raise ValueError(f"{p}: 'timestamps' is {_kind(stamps)}; expected a list of {n} numbers")
    if len(stamps) != n:
        raise ValueError(f"{p}: {len(stamps)} timestamps for {n} {what}")
    for i, t in enumerate(stamps):
        if type(t) is not float:
            raise ValueError(f"{p}: timestamp {i} is {_kind(t)}; expected a number")
    return np.array(stamps, dtype=np.float64)


def _json_matrix(p: Path, i: int, m: Any) -> list[float]:
    """The 9 numbers of JSON entry ``i`` (3 lists of 3 numbers, or 9 numbers)."""
    if isinstance(m, list) and len(m) == 3 and all(isinstance(r, list) and len(r) == 3 for r in m):
        flat = [x for r in m for x in r]
    elif isinstance(m, list) and len(m) == 9 and not any(isinstance(x, list) for x in m):
        flat = m
    elif not isinstance(m, list):
        raise ValueError(f"{p}: matrix {i} is {_kind(m)}; expected 3 x 3 numbers (or 9 numbers)")
    else:
        raise ValueError(f"{p}: matrix {i} has shape {_shape(m)}; expected 3 x 3 (or 9 numbers)"
                         + (" (a single matrix must be inside a list: [[[...], [...], [...]]])" if i == 0 and
                            _shape(m) == "(3,)" else ""))
    for j, x in enumerate(flat):
        if type(x) is not float:
            raise ValueError(f"{p}: matrix {i}, entry {j}: {_kind(x)}; expected a number")
    return flat


def _shape(m: Any) -> str:
    if all(isinstance(r, list) for r in m) and m:
        lengths = sorted({len(r) for r in m})
        if len(lengths) == 1:
            return f"({len(m)}, {lengths[0]})"
        return f"ragged ({len(m)} rows of lengths {', '.join(str(len(r)) for r in m[:5])})"
    return f"({len(m)},)"


def _kind(x: Any) -> str:
    """A short description of a JSON value: ``a string 'abc'``, ``a boolean (true)``, ``null``..."""
    if x is None:
        return "null"
    if isinstance(x, bool):
        return f"a boolean ({str(x).lower()})"
    if isinstance(x, str):
        return f"a string {_short(x)}"
    if isinstance(x, dict):
        return f"an object with {len(x)} keys"
    if isinstance(x, list):
        return f"a list of {len(x)} items"
    if isinstance(x, float):
        return f"the number {x!r}"
    return type(x).__name__


# ---------------------------------------------------------------------------------------- .npy
def _npy_header(p: Path) -> tuple[tuple[int, ...], bool, np.dtype[Any], int]:
    """(shape, fortran order, dtype, data offset) from a .npy header, read by numpy's own header
    reader (:mod:`numpy.lib.format`, which never unpickles anything), its errors turned into one
    ValueError naming the file."""
    fmt = np.lib.format
    with open(p, "rb") as fh:
        head = fh.read(len(_NPY_MAGIC) + 2)
        if not head.startswith(_NPY_MAGIC):
            what = "a .npz (zip) archive" if head.startswith(b"PK\x03\x04") else "not a .npy array file"
            raise ValueError(f"{p}: {what} (it does not start with the .npy magic string \\x93NUMPY); "
                             "expected an array written by numpy.save")
        if len(head) < len(_NPY_MAGIC) + 2:
            raise ValueError(f"{p}: truncated .npy header ({len(head)} bytes)")
        fh.seek(0)
        version = fmt.read_magic(fh)
        if version not in ((1, 0), (2, 0), (3, 0)):
            raise ValueError(f"{p}: .npy format version {version[0]}.{version[1]} is not supported; expected 1.0, "
                             "2.0 or 3.0")
        read = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
        try:
            shape, fortran, dtype = read(fh, max_header_size=_NPY_MAX_HEADER)
        except Exception as exc:  # noqa: BLE001 - numpy's reader raises several types for a damaged header
            text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            if text.startswith("EOF"):
                raise ValueError(f"{p}: truncated .npy header ({text})") from None
            if "max_header_size" in str(exc):
                raise ValueError(f"{p}: corrupt .npy header (it claims more than {_NPY_MAX_HEADER} bytes)") from None
            raise ValueError(f"{p}: corrupt .npy header ({_short(text, 80)})") from None
        return tuple(shape), bool(fortran), dtype, fh.tell()


def _npy_check(p: Path, shape: tuple[int, ...], dtype: np.dtype[Any], offset: int, *,
               widths: tuple[int, ...] | None = None, what: str = "3 x 3 matrices") -> None:
    """Refuse a .npy array that is not a plain real array of ``what`` of the right shape and size:
    (n, 3, 3), (n, 9) or (3, 3) matrices, or with ``widths`` a table (n, w) with w in ``widths``
    ((n,) too when 1 is in ``widths``)."""
    if dtype.hasobject:
        raise ValueError(f"{p}: holds Python objects (pickled, dtype {dtype}), expected a float array")
    if dtype.names is not None or dtype.subdtype is not None:
        raise ValueError(f"{p}: a structured array (dtype {dtype}); expected a plain float array of {what}")
    if dtype.kind not in "fiu":
        names = {"c": "complex", "b": "boolean", "U": "string", "S": "bytes", "M": "datetime", "m": "timedelta",
                 "V": "raw bytes"}
        raise ValueError(f"{p}: a {names.get(dtype.kind, dtype.kind)} array (dtype {dtype}); expected a float array")
    if widths is not None:
        if not ((len(shape) == 2 and shape[1] in widths) or (len(shape) == 1 and 1 in widths)):
            raise ValueError(f"{p}: array of shape {shape}; expected (n, w) with w in {', '.join(map(str, widths))}"
                             f" ({what})")
    elif not (shape == (3, 3) or (len(shape) == 3 and shape[1:] == (3, 3)) or (len(shape) == 2 and shape[1] == 9)):
        raise ValueError(f"{p}: array of shape {shape}; expected (n, 3, 3), (n, 9) or (3, 3)")
    expected = offset + math.prod(shape) * dtype.itemsize
    size = p.stat().st_size
    if size < expected:
        raise ValueError(f"{p}: truncated: {size - offset} bytes of data, but shape {shape} of {dtype} needs "
                         f"{expected - offset}")
    if size > expected:
        raise ValueError(f"{p}: {size - expected} bytes after the array data (shape {shape} of {dtype}); "
                         "the header and the data disagree")


# --------------------------------------------------------------------------------------- tables
class Table(NamedTuple):
    """The rows of a numeric table file, read by :func:`read_table`.

    Attributes:
        values: (n, width) float64: every column of the file, in file order (NaN and inf kept).
        timestamps: (n,) float64 from a JSON object's ``"timestamps"``, or None (CSV and .npy
            timestamps are a column of ``values``: the caller knows the widths that carry one).
        lines: (n,) int: the 1-based line of each row (CSV), or None (JSON, .npy).
        header: the CSV header's cells (stripped), or None.
        header_line: the CSV header's line, or None.
        path: the file read.
    """

    values: np.ndarray
    timestamps: np.ndarray | None
    lines: np.ndarray | None
    header: tuple[str, ...] | None
    header_line: int | None
    path: Path

    def describe(self, noun: str = "rows") -> str:
        """E.g. ``read 500 rows of 4 columns from a.csv (lines 2-501; header on line 1)``."""
        n, w = self.values.shape
        first, last = (None, None) if self.lines is None else (int(self.lines[0]), int(self.lines[-1]))
        extra = _account(first, last, self.header_line, self.timestamps is not None)
        return f"read {n} {noun} of {w} column{'s' if w != 1 else ''} from {self.path}{extra}"


def read_table(path: str | Path, *, widths: tuple[int, ...], name: str, expected: str,
               kind: str | None = None) -> Table:
    """A numeric table (rows of ``w`` numbers, the same ``w`` for every row, ``w`` in ``widths``)
    from a CSV, JSON or ``.npy`` file, with the checks and messages of the matrix readers.

    * CSV: ``w`` comma-separated numbers per line; header, comments, BOM, CRLF and quotes as for
      matrices (see the module docstring).
    * JSON: a list of rows (lists of ``w`` numbers; a bare number is a row of one when 1 is in
      ``widths``), or ``{name: [...], "timestamps": [...]}``.
    * ``.npy``: a real array of shape (n, w) (or (n,) when 1 is in ``widths``).

    Args:
        path: the file (``.csv``, ``.txt``, ``.json`` or ``.npy``).
        widths: the allowed numbers of columns.
        name: what the rows are, plural (``"angles"``): the JSON object's key and the noun of the
            messages.
        expected: the end of the message for a wrong number of columns (``"expected 1 to 3 angles"``).
        kind: ``"csv"`` or ``"json"``: read ``path`` as that, whatever its name (a stream:
            :data:`STDIN`, a pipe); None: as its suffix says.

    Raises:
        ValueError: one line naming the file and the problem (line and column, row and entry, shape).
    """
    p = Path(path)
    read = {"npy": lambda: _npy_table(p, widths, name), "json": lambda: _json_table(p, widths, name, expected),
            "csv": lambda: _csv_table(p, widths, name, expected)}
    return read[_table_kind(p, kind, name)]()


def _table_kind(p: Path, kind: str | None, name: str) -> str:
    """How to read the table ``p`` of ``name``: ``kind`` where given (a stream, checked), else as its
    suffix says: ``"npy"``, ``"json"`` or ``"csv"``; ValueError for a folder, a missing file or an
    unknown suffix."""
    if kind is not None:  # given (standard input, a pipe): never guessed
        if kind not in STREAM_KINDS:
            raise ValueError(f"{str(p)!r}: {kind!r} cannot be read as a stream; expected one of "
                             f"{', '.join(STREAM_KINDS)}")
        if not p.exists():
            raise ValueError(f"no such file: {str(p)!r}; expected a {kind} stream of {name}")
        return kind
    if p.is_dir():
        raise ValueError(f"{str(p)!r} is a folder; expected a .npy, .csv or .json file of {name}")
    if not p.is_file():
        raise ValueError(f"no such file: {str(p)!r}; expected a .npy, .csv or .json file of {name}")
    kinds = {".npy": "npy", ".json": "json", ".csv": "csv", ".txt": "csv"}
    suffix = p.suffix.lower()
    if suffix not in kinds:
        raise ValueError(f"{str(p)!r}: unknown file type {suffix!r}; expected .npy, .csv or .json")
    return kinds[suffix]


def _csv_table(p: Path, widths: tuple[int, ...], name: str, expected: str) -> Table:
    parser = _CsvParser(p, widths, expected)
    blocks = list(_chunked_csv(parser, sys.maxsize))
    if not blocks:
        raise ValueError(f"{p}: no {name} found ({parser.why_empty()})")
    values, lines = blocks[0][:2]
    return Table(values, None, lines, parser.header, parser.header_line, p)


def _json_table(p: Path, widths: tuple[int, ...], name: str, expected: str) -> Table:
    data = _load_json(p, f"a list of rows of {name}")
    stamps: Any = None
    if isinstance(data, dict):
        unknown = sorted(set(data) - {name, "timestamps"})
        if unknown:
            raise ValueError(f"{p}: unknown key {unknown[0]!r}; a JSON object holds {name!r} and optionally "
                             "'timestamps'")
        if name not in data:
            raise ValueError(f"{p}: a JSON object needs a {name!r} list (and optionally 'timestamps')")
        stamps = data.get("timestamps")
        data = data[name]
    if not isinstance(data, list):
        raise ValueError(f"{p}: the {name} are {_kind(data)}; expected a list of rows of numbers")
    if not data:
        raise ValueError(f"{p}: no {name} found (an empty list)")
    rows: list[list[float]] = []
    for i, row in enumerate(data):
        if type(row) is float and 1 in widths:
            row = [row]
        if not isinstance(row, list):
            raise ValueError(f"{p}: row {i} is {_kind(row)}; expected a list of numbers")
        if i == 0 and len(row) not in widths:
            raise ValueError(f"{p}: row 0 has {len(row)} numbers; {expected}")
        if i and len(row) != len(rows[0]):
            raise ValueError(f"{p}: row {i} has {len(row)} numbers, but row 0 has {len(rows[0])}; {expected}")
        for j, x in enumerate(row):
            if type(x) is not float:
                raise ValueError(f"{p}: row {i}, entry {j}: {_kind(x)}; expected a number")
        rows.append(row)
    ts = _json_stamps(p, stamps, len(rows), f"rows of {name}")
    return Table(np.array(rows, dtype=np.float64).reshape(len(rows), -1), ts, None, None, None, p)


def _npy_table(p: Path, widths: tuple[int, ...], name: str) -> Table:
    shape, fortran, dtype, offset = _npy_header(p)
    _npy_check(p, shape, dtype, offset, widths=widths, what=name)
    if shape[0] == 0:
        raise ValueError(f"{p}: no {name} found (an array of shape {shape})")
    data = np.memmap(p, dtype=dtype, mode="r", offset=offset, shape=shape, order="F" if fortran else "C")
    values = np.array(data, dtype=np.float64).reshape(shape[0], -1)
    return Table(values, None, None, None, None, p)


# ------------------------------------------------------------------------------ vector observations
#: the most directions per row a vector file may hold
MAX_DIRECTIONS = 256
_VECTOR_WIDTHS = tuple(w for k in range(1, MAX_DIRECTIONS + 1) for w in (6 * k, 6 * k + 1))
_VECTOR_EXPECTED = ("expected 6 numbers per direction (body x, y, z, then reference x, y, z), optionally a "
                    "timestamp first: 6 k or 6 k + 1 columns")


@dataclass(frozen=True, kw_only=True)
class VectorChunk(RowBlock):
    """A block of consecutive rows of a vector file: ``body`` and ``reference`` (m, k, 3),
    ``weights`` (m, k) or None, and the fields of :class:`RowBlock` (progress in rows)."""

    body: np.ndarray
    reference: np.ndarray
    weights: np.ndarray | None

    @property
    def size(self) -> int:
        """The number of rows in the block."""
        return len(self.body)


@dataclass(frozen=True)
class VectorFile:
    """The vector observations of a file (:func:`read_vectors`): ``body`` and ``reference``
    (n, k, 3) float64, ``weights`` (n, k) (JSON only) or None, ``timestamps`` (n,) or None,
    ``lines`` (CSV) or None, the CSV header's line or None, and the path. Read whole; a source
    (:class:`eulerlab.io.Source`) of :class:`VectorChunk` s of ``chunk`` rows."""

    body: np.ndarray
    reference: np.ndarray
    weights: np.ndarray | None
    timestamps: np.ndarray | None
    lines: np.ndarray | None
    header_line: int | None
    path: Path
    chunk: int = DEFAULT_CHUNK

    def __iter__(self) -> Iterator[VectorChunk]:
        """The rows in blocks of :attr:`chunk` rows (the last may be shorter)."""
        return self.chunks(self.chunk)

    def chunks(self, size: int) -> Iterator[VectorChunk]:
        """The rows in blocks of ``size`` (progress in rows)."""
        n = len(self.body)
        for start in range(0, n, size):
            stop = min(n, start + size)
            part = slice(start, stop)
            yield VectorChunk(body=self.body[part], reference=self.reference[part],
                              weights=None if self.weights is None else self.weights[part],
                              timestamps=None if self.timestamps is None else self.timestamps[part],
                              lines=None if self.lines is None else self.lines[part], start=start, done=stop, total=n)

    def describe(self) -> str:
        """E.g. ``read 400 rows of 2 directions from imu.csv (lines 2-401; header on line 1)``."""
        n, k = self.body.shape[:2]
        parts = []
        if self.lines is not None:
            parts.append(f"lines {int(self.lines[0])}-{int(self.lines[-1])}")
        if self.header_line is not None:
            parts.append(f"header on line {self.header_line}")
        if self.timestamps is not None:
            parts.append("with timestamps")
        extra = f" ({'; '.join(parts)})" if parts else ""
        return f"read {n} rows of {k} direction{'s' if k != 1 else ''} from {self.path}{extra}"

    def row_count(self) -> int:
        """The number of rows (the file is read whole)."""
        return len(self.body)


@dataclass(frozen=True, kw_only=True)
class QuaternionChunk(RowBlock):
    """A block of consecutive rows of a quaternion file: ``quaternions`` (m, 4) float64 in the file's
    order of components, and the fields of :class:`RowBlock` (progress in rows)."""

    quaternions: np.ndarray

    @property
    def size(self) -> int:
        """The number of rows in the block."""
        return len(self.quaternions)


#: what a quaternion table's rows may hold
QUATERNION_WIDTHS = "expected 4 (a quaternion) or 5 (an index or time, then the quaternion)"


@dataclass(frozen=True)
class QuaternionFile:
    """The quaternions of a file (:func:`read_quaternions`, :func:`read_ulog`, :func:`read_rosbag`):
    ``quaternions`` (n, 4) float64 in the file's order of components, ``timestamps`` (n,) or None,
    ``lines`` (CSV) or None, what was read, and ``layout``: the order the format defines (``"wxyz"``
    for a ULog, ``"xyzw"`` for a ROS message), None where the file does not say (CSV, JSON, .npy).
    Read whole; a source (:class:`eulerlab.io.Source`) of :class:`QuaternionChunk` s."""

    quaternions: np.ndarray
    timestamps: np.ndarray | None
    lines: np.ndarray | None
    text: str
    chunk: int = DEFAULT_CHUNK
    layout: str | None = None

    def __iter__(self) -> Iterator[QuaternionChunk]:
        """The rows in blocks of :attr:`chunk` rows (the last may be shorter; progress in rows)."""
        n = len(self.quaternions)
        for start in range(0, n, self.chunk):
            stop = min(n, start + self.chunk)
            part = slice(start, stop)
            yield QuaternionChunk(quaternions=self.quaternions[part],
                                  timestamps=None if self.timestamps is None else self.timestamps[part],
                                  lines=None if self.lines is None else self.lines[part], start=start, done=stop,
                                  total=n)

    def describe(self) -> str:
        """E.g. ``read 500 quaternions of 5 columns from q.csv (lines 2-501); the first column is an
        index or time``."""
        return self.text

    def row_count(self) -> int:
        """The number of rows (the file is read whole)."""
        return len(self.quaternions)


#: a block of a table read in chunks: (values (k, width), timestamps (k,) or None, 1-based CSV lines (k,)
#: or None, the index of its first row, progress done, progress total)
_TableBlock = tuple[np.ndarray, np.ndarray | None, np.ndarray | None, int, int, int]


class QuaternionReader(_ReadSoFar):
    """Iterate over the quaternions of a CSV, JSON or ``.npy`` file (4 numbers a row in the file's
    order of components, after an optional index or time column: 5 columns) in
    :class:`QuaternionChunk` s of ``chunk`` rows, the last maybe shorter. CSV and ``.npy`` are read a
    block at a time, so memory is bounded by a chunk, not by the file; JSON is parsed whole. The
    checks and the one-line messages are :func:`read_table`'s; ``kind`` (``"csv"``, ``"json"``) reads
    ``path`` as that whatever its name (standard input: :data:`STDIN`). A source
    (:class:`eulerlab.io.Source`); ``layout`` is None: the file does not say its order.

    Raises (while iterating):
        ValueError: one line naming the file and the problem (line and column, row and entry, shape).
    """

    layout: str | None = None

    def __init__(self, path: str | Path, *, chunk: int = DEFAULT_CHUNK, kind: str | None = None):
        if int(chunk) < 1:
            raise ValueError(f"chunk must be a positive number of rows, got {chunk!r}")
        super().__init__()
        self.path = Path(path)
        self.chunk = int(chunk)
        self.kind = _table_kind(self.path, kind, "quaternions")
        self.width: int | None = None

    def __iter__(self) -> Iterator[QuaternionChunk]:
        blocks = {"npy": self._npy, "json": self._json, "csv": self._csv}[self.kind]()
        for values, stamps, lines, start, done, total in blocks:
            self.width = values.shape[1]
            timed = self.width == 5
            self._advance(start, len(values), lines, timed or stamps is not None)
            yield QuaternionChunk(quaternions=values[:, -4:], timestamps=values[:, 0].copy() if timed else stamps,
                                  lines=lines, start=start, done=done, total=total)

    def describe(self) -> str:
        """E.g. ``read 500 quaternions of 5 columns from q.csv (lines 2-501; header on line 1); the
        first column is an index or time``."""
        extra = self._account(self.has_timestamps and self.width == 4)  # a time column is said below
        where = "standard input" if str(self.path) == STDIN else str(self.path)
        noun = "quaternion" if self.rows == 1 else "quaternions"
        timed = "; the first column is an index or time" if self.width == 5 else ""
        return f"read {self.rows} {noun} of {self.width} columns from {where}{extra}{timed}"

    def _csv(self) -> Iterator[_TableBlock]:
        parser = _CsvParser(self.path, (4, 5), QUATERNION_WIDTHS)
        for values, lines, start, done, total in _chunked_csv(parser, self.chunk):
            self.header_line = parser.header_line
            yield values, None, lines, start, done, total
        if not self.rows:
            raise ValueError(f"{self.path}: no quaternions found ({parser.why_empty()})")

    def _json(self) -> Iterator[_TableBlock]:
        table = _json_table(self.path, (4, 5), "quaternions", QUATERNION_WIDTHS)
        n = self._known_rows = len(table.values)
        for start in range(0, n, self.chunk):
            part = slice(start, min(n, start + self.chunk))
            yield (table.values[part], None if table.timestamps is None else table.timestamps[part], None, start,
                   part.stop, n)

    def _npy(self) -> Iterator[_TableBlock]:
        p = self.path
        shape, fortran, dtype, offset = _npy_header(p)
        _npy_check(p, shape, dtype, offset, widths=(4, 5), what="quaternions")
        n = self._known_rows = shape[0]
        if n == 0:
            raise ValueError(f"{p}: no quaternions found (an array of shape {shape})")
        for block, start, stop in _npy_chunks(p, shape, fortran, dtype, offset, self.chunk):
            yield block, None, None, start, stop, n


def read_quaternions(path: str | Path, *, chunk: int = DEFAULT_CHUNK, kind: str | None = None) -> QuaternionFile:
    """Quaternions (4 numbers a row, in the order the file holds them), optionally after an index or
    time column, from a CSV (4 or 5 columns), JSON (a list of rows, or ``{"quaternions": [...],
    "timestamps": [...]}``) or ``.npy`` ((n, 4) or (n, 5)) file, with the checks and messages of
    :func:`read_table`; ``kind`` (``"csv"``, ``"json"``) reads ``path`` as that whatever its name
    (standard input: :data:`STDIN`). The file is read whole; iterating over the result gives blocks
    of ``chunk`` rows.

    Raises:
        ValueError: one line naming the file and the problem (line and column, row and entry, shape).
    """
    if int(chunk) < 1:
        raise ValueError(f"chunk must be a positive number of rows, got {chunk!r}")
    table = read_table(path, widths=(4, 5), name="quaternions", expected=QUATERNION_WIDTHS, kind=kind)
    values = table.values
    timed = values.shape[1] == 5
    text = table.describe("quaternions") + ("; the first column is an index or time" if timed else "")
    if str(path) == STDIN:
        text = text.replace(f"from {table.path}", "from standard input", 1)
    return QuaternionFile(values[:, -4:].copy(), values[:, 0].copy() if timed else table.timestamps, table.lines,
                          text, int(chunk))


def _log_file(path: str | Path, what: str) -> Path:
    p = Path(path)
    if not p.exists():
        raise ValueError(f"no such file: {str(p)!r}; expected {what}")
    return p


def read_ulog(path: str | Path, *, topic: str = "vehicle_attitude", instance: int = 0,
              chunk: int = DEFAULT_CHUNK) -> QuaternionFile:
    """The attitude quaternions of a PX4 ULog file (with pyulog, the ``ulog`` extra): the field ``q``
    of ``topic`` (default ``vehicle_attitude``: (w, x, y, z), Hamilton's, body FRD to earth NED),
    its ``timestamp`` as seconds since boot.

    Raises:
        ValueError: no such file, not a ULog, no such topic or instance (the message lists the topics
            that have a ``q``), or a topic without one.
        MissingLibrary: pyulog is not installed (``pip install 'eulerlab[ulog]'``).
    """
    p = _log_file(path, "a PX4 ULog file (.ulg)")
    with needs("ulog", f"reading the ULog {p.name}"):
        from pyulog import ULog  # noqa: PLC0415 - an optional extra's library, imported where it is used
    try:
        log = ULog(str(p), [topic])
    except Exception as exc:  # noqa: BLE001 - pyulog raises anything on a file that is not a ULog
        raise ValueError(f"{p}: not a ULog file pyulog can read ({type(exc).__name__}: {exc})") from None
    sets = [d for d in log.data_list if d.name == topic]
    if not sets:  # read the whole log, to say which topics it has
        having = sorted({d.name for d in ULog(str(p)).data_list if "q[0]" in d.data})
        raise ValueError(f"{p}: no topic {topic!r}; the topics with a quaternion q are: {', '.join(having) or 'none'}")
    chosen = next((d for d in sets if d.multi_id == instance), None)
    if chosen is None:
        raise ValueError(f"{p}: {topic!r} has instances {sorted(d.multi_id for d in sets)}, not {instance}")
    if "q[0]" not in chosen.data:
        raise ValueError(f"{p}: {topic!r} has no quaternion field q; its fields are {', '.join(chosen.data)}")
    q = np.column_stack([np.asarray(chosen.data[f"q[{i}]"], dtype=np.float64) for i in range(4)])
    stamps = np.asarray(chosen.data["timestamp"], dtype=np.float64) * 1e-6
    return QuaternionFile(q, stamps, None, f"read {len(q)} quaternions of {topic} (instance {instance}) from {p}",
                          int(chunk), layout="wxyz")


def read_rosbag(path: str | Path, *, topic: str | None = None, chunk: int = DEFAULT_CHUNK) -> QuaternionFile:
    """The orientations of the ``sensor_msgs/msg/Imu`` messages of a ROS 2 bag (a folder, or its
    .db3 / .mcap file; with rosbags, the ``ros`` extra): (x, y, z, w) as ROS writes them, the
    header stamps as seconds. ``topic``: which Imu topic (None: the only one).

    Raises:
        ValueError: no such bag, none readable, no Imu topic, several without ``topic``, or an
            unknown ``topic`` (the message lists the Imu topics).
        MissingLibrary: rosbags is not installed (``pip install 'eulerlab[ros]'``).
    """
    p = _log_file(path, "a ROS 2 bag (its folder, or the .db3 / .mcap file in it)")
    with needs("ros", f"reading the ROS 2 bag {p.name}"):
        from rosbags.highlevel import AnyReader  # noqa: PLC0415 - an optional extra's library
        from rosbags.typesys import Stores, get_typestore  # noqa: PLC0415
    bag = p.parent if p.is_file() else p
    imu = "sensor_msgs/msg/Imu"
    try:
        with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            topics = sorted({c.topic for c in reader.connections if c.msgtype == imu})
            if topic is None and len(topics) != 1:
                raise ValueError(f"{bag}: {len(topics)} {imu} topics ({', '.join(topics) or 'none'}); "
                                 + ("name one with --topic" if topics else "expected one"))
            chosen = topic if topic is not None else topics[0]
            if chosen not in topics:
                raise ValueError(f"{bag}: no {imu} topic {chosen!r}; its {imu} topics are: "
                                 f"{', '.join(topics) or 'none'}")
            rows, stamps = [], []
            wanted = [c for c in reader.connections if c.topic == chosen]
            for conn, _, raw in reader.messages(connections=wanted):
                msg: Any = reader.deserialize(raw, conn.msgtype)
                o = msg.orientation
                rows.append((o.x, o.y, o.z, o.w))
                stamps.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)
    except ValueError:
        raise
    except Exception as exc:  # noqa: BLE001 - rosbags raises its own errors for a folder that is no bag
        raise ValueError(f"{bag}: not a ROS 2 bag rosbags can read ({type(exc).__name__}: {exc})") from None
    if not rows:
        raise ValueError(f"{bag}: the topic {chosen!r} holds no messages")
    return QuaternionFile(np.array(rows, dtype=np.float64), np.array(stamps), None,
                          f"read {len(rows)} orientations of {chosen} from {bag}", int(chunk), layout="xyzw")


def read_vectors(path: str | Path, *, chunk: int = DEFAULT_CHUNK) -> VectorFile:
    """Vector observations (body directions and the reference directions they correspond to) for
    :func:`~eulerlab.fitting.fit_vectors`, from a CSV, JSON or ``.npy`` file. The file is read whole;
    iterating over the result gives blocks of ``chunk`` rows.

    * CSV (and ``.npy`` of shape (n, 6 k) or (n, 6 k + 1)): one row per time, 6 numbers per
      direction (``b_x, b_y, b_z, r_x, r_y, r_z``), optionally a timestamp first; header, comments,
      BOM, CRLF and quotes as for matrices.
    * ``.npy`` of shape (n, k, 2, 3): ``[..., 0, :]`` body, ``[..., 1, :]`` reference.
    * JSON: ``{"body": [[[x, y, z], ...], ...], "reference": [...], "weights": [...],
      "timestamps": [...]}`` (body and reference (n, k, 3); weights optional, (k,) or (n, k)).

    Raises:
        ValueError: one line naming the file and the problem (line and column, entry, shape).
    """
    if int(chunk) < 1:
        raise ValueError(f"chunk must be a positive number of rows, got {chunk!r}")
    p, chunk = Path(path), int(chunk)
    name = "vector observations"
    if p.suffix.lower() == ".json" and p.is_file():
        return _json_vectors(p, chunk)
    if p.suffix.lower() == ".npy" and p.is_file():
        shape, fortran, dtype, offset = _npy_header(p)
        if len(shape) == 4 and shape[2:] == (2, 3):
            _npy_check(p, (shape[0], 6 * shape[1]), dtype, offset, widths=(6 * shape[1],), what=name)
            if shape[0] == 0 or shape[1] == 0:
                raise ValueError(f"{p}: no {name} found (an array of shape {shape})")
            data = np.memmap(p, dtype=dtype, mode="r", offset=offset, shape=shape, order="F" if fortran else "C")
            both = np.array(data, dtype=np.float64)
            return VectorFile(both[:, :, 0].copy(), both[:, :, 1].copy(), None, None, None, None, p, chunk)
        if not (len(shape) == 2 and shape[1] in _VECTOR_WIDTHS):
            raise ValueError(f"{p}: array of shape {shape}; expected (n, k, 2, 3) (body, reference) or (n, 6 k) / "
                             f"(n, 6 k + 1) rows as in CSV, k = 1 .. {MAX_DIRECTIONS}")
    table = read_table(p, widths=_VECTOR_WIDTHS, name=name, expected=_VECTOR_EXPECTED)
    values = table.values
    stamps = values[:, 0].copy() if values.shape[1] % 6 == 1 else None
    groups = values[:, values.shape[1] % 6:].reshape(len(values), -1, 2, 3)
    return VectorFile(groups[:, :, 0].copy(), groups[:, :, 1].copy(), None, stamps, table.lines,
                      table.header_line, p, chunk)


def _json_vectors(p: Path, chunk: int) -> VectorFile:
    data = _load_json(p, "an object with 'body' and 'reference' lists")
    if not isinstance(data, dict):
        raise ValueError(f"{p}: the file holds {_kind(data)}; expected an object with 'body' and 'reference' "
                         "((n, k, 3) lists) and optionally 'weights' and 'timestamps'")
    unknown = sorted(set(data) - {"body", "reference", "weights", "timestamps"})
    if unknown:
        raise ValueError(f"{p}: unknown key {unknown[0]!r}; expected 'body', 'reference', 'weights', 'timestamps'")
    for key in ("body", "reference"):
        if key not in data:
            raise ValueError(f"{p}: a vector file needs a {key!r} list ((n, k, 3): n rows of k directions)")
    body = _json_array(p, "body", data["body"], 3)
    reference = _json_array(p, "reference", data["reference"], 3)
    if body.shape != reference.shape:
        raise ValueError(f"{p}: 'body' has shape {body.shape} but 'reference' {reference.shape}; expected the same")
    if len(body) == 0 or body.shape[1] == 0:
        raise ValueError(f"{p}: no vector observations found ('body' has shape {body.shape})")
    weights = None
    if "weights" in data:
        weights = _json_array(p, "weights", data["weights"], 2 if isinstance(data["weights"], list) and
                              data["weights"] and isinstance(data["weights"][0], list) else 1)
        if weights.shape not in ((body.shape[1],), body.shape[:2]):
            raise ValueError(f"{p}: 'weights' has shape {weights.shape}; expected ({body.shape[1]},) or "
                             f"{body.shape[:2]} (one per direction)")
        weights = np.broadcast_to(weights, body.shape[:2]).copy()
    stamps = _json_stamps(p, data.get("timestamps"), len(body), "rows")
    return VectorFile(body, reference, weights, stamps, None, None, p, chunk)


def _json_array(p: Path, key: str, value: Any, depth: int) -> np.ndarray:
    """A JSON value as a float64 array: nested lists ``depth`` deep (3: (n, k, 3), 2: (n, k), 1: (k,)),
    rectangular, of numbers; a ValueError naming the first bad entry, e.g. ``body[4][1][2]``."""
    def walk(x: Any, where: str, level: int) -> Any:
        if level == 0:
            if type(x) is not float:
                raise ValueError(f"{p}: {where} is {_kind(x)}; expected a number")
            return x
        if not isinstance(x, list):
            raise ValueError(f"{p}: {where} is {_kind(x)}; expected a list")
        return [walk(v, f"{where}[{i}]", level - 1) for i, v in enumerate(x)]

    nested = walk(value, key, depth)
    try:
        out = np.array(nested, dtype=np.float64)
    except ValueError:
        out = None
    if out is None or out.ndim != depth or (depth == 3 and out.shape[2:] != (3,)):
        shape = "ragged" if out is None else f"shape {out.shape}"
        raise ValueError(f"{p}: {key!r} is {shape}; expected " + {3: "(n, k, 3): n rows of k directions",
                                                                 2: "(n, k)", 1: "(k,)"}[depth])
    return out
