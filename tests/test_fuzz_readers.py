"""Fuzz tests of the three readers (CSV, JSON, .npy): arbitrary bytes and near-valid files (a valid
file with one mutation). Each read gives the right result or exactly one one-line ValueError that
names the file; never another exception; the file is never changed.

CSV results are checked against an independent reference parser written from the specification
(:func:`reference_csv`: a regex number grammar, not ``float``/numpy), including the line of the
first error; the block parser is also checked at several chunk sizes (block boundaries) against
the whole-file read. Every CSV test runs with both bulk parsers (:func:`csv_parser`: pyarrow's, and
numpy's as a base install without pyarrow has it), and the two, and the line-by-line parser alone,
give the same values and the same messages on any file."""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eulerlab.io import _readers
from eulerlab.io._readers import iter_matrices, read_matrices

FUZZ = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: the ways the CSV reader can parse the bulk of a file: pyarrow's C parser (where pyarrow is
#: installed), numpy's (the base install, without pyarrow), and none (every line by the careful
#: line-by-line parser, which the bulk parsers must agree with)
CSV_PARSERS = ("pyarrow", "numpy", "lines")


@contextlib.contextmanager
def csv_parser(name: str) -> Iterator[None]:
    """Read CSV files with the bulk parser ``name`` (one of :data:`CSV_PARSERS`) inside the block;
    "numpy" reads as a base install does (pyarrow is not even imported)."""
    if name == "pyarrow" and _readers._pyarrow_csv() is None:
        pytest.skip("pyarrow is not installed (the dask extra)")
    saved = _readers.PYARROW_CSV, _readers._CsvParser._fast
    _readers.PYARROW_CSV = name == "pyarrow"
    if name == "lines":
        _readers._CsvParser._fast = lambda self, text, count: None  # type: ignore[method-assign]
    try:
        yield
    finally:
        _readers.PYARROW_CSV, _readers._CsvParser._fast = saved  # type: ignore[method-assign]


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """The CSV tests of this module run once with each bulk parser."""
    if "csv" in metafunc.function.__name__:
        metafunc.parametrize("bulk_parser", CSV_PARSERS[:2], indirect=True, scope="module")


@pytest.fixture(scope="module", autouse=True)
def bulk_parser(request: pytest.FixtureRequest) -> Iterator[str]:
    """The bulk CSV parser of the CSV tests (:func:`pytest_generate_tests`); the others keep the default."""
    name = getattr(request, "param", None)
    with csv_parser(name) if name is not None else contextlib.nullcontext():
        yield name or "default"

@pytest.mark.parametrize("name", CSV_PARSERS)
def test_the_parser_switch_puts_that_parser_to_work(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The control of every test that reads under :func:`csv_parser`: inside the block the bulk of a
    plain CSV goes through the parser named, and through no other ("lines": through neither)."""
    ran: list[str] = []
    for parser, attribute in (("pyarrow", "_arrow_values"), ("numpy", "_numpy_values")):
        real = getattr(_readers, attribute)

        def spy(*args: Any, _real: Any = real, _parser: str = parser) -> Any:
            ran.append(_parser)
            return _real(*args)

        monkeypatch.setattr(_readers, attribute, spy)
    path = tmp_path / "m.csv"
    path.write_text("".join(",".join(["1", "0", "0", "0", "1", "0", "0", "0", "1"]) + "\n" for _ in range(50)))
    with csv_parser(name):
        m, _ = read_matrices(path)
    assert m.shape == (50, 3, 3), f"expected 50 identities, got an array of shape {m.shape}"
    want = set() if name == "lines" else {name}
    assert set(ran) == want, \
        f"csv_parser({name!r}) should read with {sorted(want) or 'no bulk parser'}, read with {ran}"


_NUMBER = re.compile(r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity)", re.I)
_SPACE = " \t\r\n\f\v"


class Failed(Exception):
    """The reference's verdict: the file is bad at this line (None: no matrices at all)."""

    def __init__(self, line: int | None):
        super().__init__(line)
        self.line = line


def _ref_number(cell: str) -> float | None:
    s = cell.strip(_SPACE)
    if len(s) >= 2 and s[0] == s[-1] == '"':
        s = s[1:-1].strip(" \t\f\v")
    return float(s) if _NUMBER.fullmatch(s) else None


def reference_csv(data: bytes) -> tuple[np.ndarray, np.ndarray | None]:
    """The CSV specification of eulerlab.io._readers, written plainly: lines split at LF, CRLF or CR,
    the line end dropped, a UTF-8 BOM dropped, blank and '#' lines skipped, the first other line a header
    iff none of its cells is a number, every other line 9 or 10 numbers (the same count on every
    line), numbers in ASCII. Raises Failed(line) at the first bad line."""
    rows: list[list[float]] = []
    width = None
    header_done = False
    lines = data.splitlines(keepends=True)  # bytes split at LF, CRLF and CR only
    for i, raw in enumerate(lines, start=1):
        if i == 1 and raw.startswith(b"\xef\xbb\xbf"):
            raw = raw[3:]
        elif i == 1 and raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
            raise Failed(1)
        body = raw.rstrip(b"\r\n")
        if not body.strip(b" \t\f\v") or body.strip(b" \t\f\v").startswith(b"#"):
            continue
        cells_loose = body.decode("utf-8", errors="replace").split(",")
        if not header_done and width is None:
            header_done = True
            if all(_ref_number(c) is None for c in cells_loose):
                continue
        try:
            cells = body.decode("ascii").split(",")
        except UnicodeDecodeError:
            raise Failed(i) from None
        values = [_ref_number(c) for c in cells]
        if any(v is None for v in values) or (width is None and len(values) not in (9, 10)) or (
                width is not None and len(values) != width):
            raise Failed(i)
        width = len(values)
        rows.append([float(v) for v in values])  # type: ignore[arg-type]
    if not rows:
        raise Failed(None)
    a = np.array(rows)
    return (a[:, 1:].reshape(-1, 3, 3), a[:, 0]) if width == 10 else (a.reshape(-1, 3, 3), None)


def _read(data: bytes, suffix: str) -> tuple[Path, Any]:
    """Write ``data`` to a fresh file, read it; returns (path, result or the ValueError). Asserts the
    common contract: only ValueError, one line, naming the file; the file unchanged."""
    # under the session's folder, which conftest removes at the end (thousands of examples a run)
    folder = Path(tempfile.mkdtemp(prefix="fuzz-", dir=os.environ.get("EULERLAB_TEST_SHARED")))
    path = folder / f"in{suffix}"
    path.write_bytes(data)
    try:
        out: Any = read_matrices(path)
    except ValueError as exc:
        out = exc
        message = str(exc)
        assert str(path) in message, f"the error should name the file {str(path)!r}, got {message!r}"
        assert "\n" not in message, f"expected a one-line error, got {message!r}"
    assert path.read_bytes() == data, "the reader changed its input file"
    if not isinstance(out, ValueError):
        mats, stamps = out
        assert mats.dtype == np.float64 and mats.ndim == 3 and mats.shape[1:] == (3, 3) and len(mats), (
            f"expected (n, 3, 3) float64, got {mats.shape} {mats.dtype}")
        assert stamps is None or stamps.shape == (len(mats),), f"timestamps {stamps.shape} for {len(mats)} rows"
    return path, out


def _check_csv(data: bytes) -> None:
    path, out = _read(data, ".csv")
    try:
        want = reference_csv(data)
    except Failed as f:
        assert isinstance(out, ValueError), f"the reference fails at line {f.line}, but the reader returned {out}"
        where = "no matrices" if f.line is None else f"line {f.line}"
        assert where in str(out), f"expected an error at {where!r}, got {str(out)!r}"
        return
    assert not isinstance(out, ValueError), f"the reference reads {len(want[0])} rows, the reader raised {out}"
    np.testing.assert_array_equal(out[0], want[0], err_msg="matrices differ from the reference parser")
    assert (out[1] is None) == (want[1] is None), "timestamps: one has them, the other not"
    if want[1] is not None:
        np.testing.assert_array_equal(out[1], want[1])
    for chunk in (1, 3, 7):  # the block parser at block boundaries agrees with the whole-file read
        got = np.concatenate([c.matrices for c in iter_matrices(path, chunk=chunk)])
        np.testing.assert_array_equal(got, want[0], err_msg=f"chunk={chunk} reads other values")


# ------------------------------------------------------------------------------------------ CSV
_values = st.floats(allow_nan=True, allow_infinity=True, width=64)


@st.composite
def csv_files(draw: st.DrawFn) -> bytes:
    """A valid CSV: optional header, optional timestamps, 1-6 rows of repr'd floats."""
    n = draw(st.integers(1, 6))
    stamped = draw(st.booleans())
    lines = []
    if draw(st.booleans()):
        lines.append(("t," if stamped else "") + ",".join(f"r{i}{j}" for i in range(1, 4) for j in range(1, 4)))
    for _ in range(n):
        cells = [repr(draw(_values)) for _ in range(10 if stamped else 9)]
        lines.append(",".join(cells))
    return ("\n".join(lines) + ("\n" if draw(st.booleans()) else "")).encode()


_INSERTS = [b",", b"\n", b"\r\n", b"\r", b"x", b"\xe9", b"\xef\xbb\xbf", b"#", b" ", b'"', b"\x00", b"e", b"-",
            b".", b"1", b"_", b"nan", b";", b"\t", b"\xe2\x88\x92", b"\xff\xfe", b",,", b"\n\n", b"\x0c", b"\x1c"]


@st.composite
def mutated(draw: st.DrawFn, files: st.SearchStrategy[bytes]) -> bytes:
    """A valid file with one mutation: bytes inserted, a span deleted or replaced, truncated."""
    data = draw(files)
    i = draw(st.integers(0, len(data)))
    kind = draw(st.sampled_from(["insert", "delete", "replace", "truncate"]))
    piece = draw(st.sampled_from(_INSERTS) | st.binary(min_size=1, max_size=3))
    if kind == "insert":
        return data[:i] + piece + data[i:]
    j = draw(st.integers(i, min(len(data), i + 4)))
    if kind == "delete":
        return data[:i] + data[j:]
    if kind == "replace":
        return data[:i] + piece + data[j:]
    return data[:i]


@FUZZ
@given(data=st.binary(max_size=200))
def test_csv_arbitrary_bytes(data: bytes) -> None:
    _check_csv(data)


@FUZZ
@given(data=mutated(csv_files()))
def test_csv_near_valid_agrees_with_the_reference(data: bytes) -> None:
    _check_csv(data)


@FUZZ
@given(data=csv_files())
def test_csv_valid_round_trip(data: bytes) -> None:
    _check_csv(data)
    _check_csv(b"\xef\xbb\xbf" + data)  # a byte-order mark changes nothing
    _check_csv(data.replace(b"\n", b"\r\n"))  # nor CRLF line ends


ROW = b"0.36,0.48,-0.8,-0.8,0.6,0,0.48,0.64,0.6"
NAMED_CSV = {
    "typo-in-first-row": (b"0.36,0.48,-0.8,-O.8,0.6,0,0.48,0.64,0.6\n" + ROW + b"\n", "line 1, column 4"),
    "bom-then-data": (b"\xef\xbb\xbf" + ROW + b"\n" + ROW + b"\n", 2),
    "bom-then-header": (b"\xef\xbb\xbfa,b,c,d,e,f,g,h,i\r\n" + ROW + b"\r\n", 1),
    "empty-cell": (ROW + b"\n" + ROW.replace(b",0,", b",,") + b"\n", "line 2, column 6: empty cell"),
    "trailing-comma": (ROW + b",\n", "line 1, column 10: empty cell"),
    "latin1-in-data": (ROW + b"\n" + ROW.replace(b"0.6", b"0.6\xb0", 1) + b"\n", "line 2, byte 24"),
    "latin1-in-header": ("température,b,c,d,e,f,g,h,i\n".encode("latin-1") + ROW + b"\n", 1),
    "unicode-minus": (ROW + b"\n" + ROW.replace(b"-", "\u2212".encode()) + b"\n", "U+2212"),
    "semicolons": (ROW.replace(b",", b";") + b"\n" + ROW.replace(b",", b";") + b"\n", "separated by ','"),
    "second-header": (b"a,b,c,d,e,f,g,h,i\nunits,,,,,,,,\n" + ROW + b"\n", "line 2, column 1"),
    "extra-column": (ROW + b"\n" + ROW + b",1\n", "line 2: 10 columns, but line 1 has 9"),
    "truncated-line": (ROW + b"\n" + ROW[:20] + b"\n", "line 2"),
    "utf16": ("a,b\n".encode("utf-16"), "UTF-16"),
    "only-header": (b"a,b,c\n", "only a header, on line 1"),
    "only-comments": (b"# nothing\n\n", "only blank and comment lines"),
    "quoted": (b",".join(b'"%s"' % c for c in ROW.split(b",")) + b"\n", 1),
    "lone-cr": (ROW + b"\r" + ROW + b"\r", 2),  # an old Mac export: CR-only line ends
    "underscore-digits": (ROW + b"\n" + ROW.replace(b"0.36", b"0.3_6") + b"\n", "line 2, column 1: '0.3_6'"),
    "hex-float": (ROW + b"\n" + ROW.replace(b"0.36", b"0x1p-2") + b"\n", "line 2, column 1"),
    "nul-byte": (ROW + b"\n" + ROW.replace(b"0.36", b"0.36\x00") + b"\n", "line 2, column 1"),
}


@pytest.mark.parametrize("data, expected", NAMED_CSV.values(), ids=NAMED_CSV.keys())
def test_csv_named_cases(data: bytes, expected: str | int) -> None:
    """Each class of bad (or odd but valid) CSV: the rows (``expected`` = how many) or the error."""
    path, out = _read(data, ".csv")
    if isinstance(expected, int):
        assert not isinstance(out, ValueError), f"expected {expected} rows, got the error {out}"
        assert len(out[0]) == expected, f"expected {expected} rows, got {len(out[0])}"
        np.testing.assert_array_equal(out[0][-1].ravel(), np.array(ROW.decode().split(","), dtype=float))
    else:
        assert isinstance(out, ValueError) and expected in str(out), f"expected an error naming {expected!r}, got {out}"
    _check_csv(data)  # and the reference parser agrees


def _outcome(data: bytes, parser: str) -> Any:
    """What reading ``data`` as CSV with the bulk parser ``parser`` gives, comparable across files:
    (matrices, timestamps, lines, header line), or the error message with the file named FILE."""
    with csv_parser(parser):
        path, out = _read(data, ".csv")
        if isinstance(out, ValueError):
            return str(out).replace(str(path), "FILE")
        reader = _readers.MatrixReader(path, chunk=5)
        chunks = list(reader)
    lines = np.concatenate([c.lines for c in chunks if c.lines is not None])
    return (out[0].tobytes(), None if out[1] is None else out[1].tobytes(), lines.tolist(), reader.header_line,
            reader.describe().replace(str(path), "FILE"))


def _agree(data: bytes) -> None:
    want = _outcome(data, "lines")
    for parser in ("pyarrow", "numpy"):
        if parser == "pyarrow" and _readers._pyarrow_csv() is None:
            continue
        got = _outcome(data, parser)
        assert got == want, f"the {parser} parser reads {got!r}, the line-by-line parser {want!r}"


@FUZZ
@given(data=mutated(csv_files()) | csv_files() | st.binary(max_size=200))
def test_bulk_parsers_agree_with_the_line_parser(data: bytes) -> None:
    """pyarrow's and numpy's parsers read exactly what the line-by-line parser reads (the bits of
    every value, the lines, the header), or fail with exactly its message."""
    _agree(data)


def _many_blocks(rows: int, seed: int) -> bytes:
    """A CSV of ``rows`` data lines (several 1 MiB blocks): a header, then 10 numbers per line in
    every style the reader accepts (exponents, signs, nan and inf, spaces), mixed LF, CRLF and CR
    line ends, and here and there a comment, a blank line, a quoted cell or a form feed."""
    rng = np.random.default_rng(seed)
    values = rng.standard_normal((rows, 10)) * 10.0 ** rng.integers(-8, 8, (rows, 10))
    styles = [b"%.17g", b"%.3e", b"%+.5f", b"%g", b" %.9g ", b"\t%.6E"]
    out = [b"t,r11,r12,r13,r21,r22,r23,r31,r32,r33\n"]
    for i in range(rows):
        cells = [styles[(i + j) % len(styles)] % v for j, v in enumerate(values[i])]
        if i % 1013 == 7:
            cells[3] = b"nan" if i % 2 else b"-Infinity"
        if i % 2011 == 5:
            cells[1] = b'"' + cells[1].strip() + b'"'
        if i % 4001 == 9:
            cells[2] = cells[2].strip() + b"\x0c"
        if i % 3001 == 11:
            out.append(b"# a comment\r\n" if i % 2 else b"\n")
        out.append(b",".join(cells) + (b"\n", b"\r\n", b"\r")[i % 3])
    return b"".join(out)


@pytest.mark.parametrize("damage", [None, (30_001, b",x,"), (12_345, b",\xc3\xa9,"), (20_000, b",,")],
                         ids=["valid", "text-cell", "non-ascii-cell", "empty-cell"])
def test_bulk_parsers_agree_on_a_file_of_many_blocks(damage: tuple[int, bytes] | None) -> None:
    """Over block boundaries and the retries after a refused block: the same values, lines and
    header from every parser, or the same one-line error naming the same line, column and offset."""
    data = _many_blocks(40_000, seed=21)
    if damage is not None:
        line, cell = damage
        lines = data.splitlines(keepends=True)
        lines[line] = lines[line].replace(b",", cell, 1)
        data = b"".join(lines)
    _agree(data)
    if damage is None:
        assert not isinstance(_outcome(data, "numpy"), str), "the valid file should read"


# ----------------------------------------------------------------------------------------- JSON
@st.composite
def json_files(draw: st.DrawFn) -> bytes:
    n = draw(st.integers(1, 4))
    finite = st.floats(allow_nan=False, allow_infinity=False, width=64) | st.integers(-3, 3)
    flat = draw(st.booleans())
    mats = [[draw(finite) for _ in range(9)] for _ in range(n)]
    entries: list[Any] = mats if flat else [[m[0:3], m[3:6], m[6:9]] for m in mats]
    doc: Any = entries
    if draw(st.booleans()):
        doc = {"matrices": entries, "timestamps": [draw(finite) for _ in range(n)]}
    return json.dumps(doc).encode()


def _json_mutations(data: bytes) -> st.SearchStrategy[bytes]:
    return st.sampled_from([
        b"[" * 5000 + data + b"]" * 5000,
        data.replace(b"1", b'"1"', 1), data.replace(b"0", b"true", 1), data.replace(b"0", b"null", 1),
        data.replace(b"0", b"{}", 1), data.replace(b"0", b"1" * 5000, 1), data.replace(b"0", b"1e999", 1),
        data.replace(b"]", b", 1]", 1), data.replace(b'"timestamps"', b'"timestamp"'),
        b"\xef\xbb\xbf" + data, data[: len(data) // 2], data.replace(b" ", b"\xe9", 1), b'{"matrices": 5}',
        b'"text"', b"[]", b"{}", data + b"x",
    ])


@FUZZ
@given(data=st.binary(max_size=120))
def test_json_arbitrary_bytes(data: bytes) -> None:
    _read(data, ".json")


@FUZZ
@given(data=json_files().flatmap(_json_mutations) | mutated(json_files()))
def test_json_near_valid(data: bytes) -> None:
    _path, out = _read(data, ".json")
    if isinstance(out, ValueError):
        return
    doc = json.loads(data.decode("utf-8-sig"), parse_int=float)  # the reader accepted it: it is valid JSON of numbers
    entries = doc["matrices"] if isinstance(doc, dict) else doc
    want = np.array([np.array(m, dtype=float).reshape(9) for m in entries]).reshape(-1, 3, 3)
    np.testing.assert_array_equal(out[0], want)
    for x in np.asarray(want).ravel():
        assert not isinstance(x, bool | str)


@FUZZ
@given(data=json_files())
def test_json_valid_round_trip(data: bytes) -> None:
    _path, out = _read(data, ".json")
    assert not isinstance(out, ValueError), f"a valid file was refused: {out}"
    doc = json.loads(data)
    entries = doc["matrices"] if isinstance(doc, dict) else doc
    np.testing.assert_array_equal(out[0], np.array(entries, dtype=float).reshape(-1, 3, 3))
    assert (out[1] is None) == (not isinstance(doc, dict))


NAMED_JSON = {
    "deep-nesting": (b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
    "string-entry": (b'[[["1", 0, 0], [0, 1, 0], [0, 0, 1]]]', "matrix 0, entry 0: a string '1'"),
    "bool-entry": (b"[[1, 0, 0, 0, true, 0, 0, 0, 1]]", "matrix 0, entry 4: a boolean"),
    "null-entry": (b"[[1, 0, 0, 0, 1, 0, 0, 0, null]]", "matrix 0, entry 8: null"),
    "dict-entry": (b"[[1, 0, 0, 0, 1, 0, 0, 0, 1], {}]", "matrix 1 is an object"),
    "ragged": (b"[[[1, 0], [0, 1, 0], [0, 0, 1]]]", "matrix 0 has shape ragged"),
    "single-matrix": (b"[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "must be inside a list"),
    "not-a-list": (b'{"matrices": 3}', "expected a list"),
    "unknown-key": (b'{"matrices": [[1, 0, 0, 0, 1, 0, 0, 0, 1]], "timestamp": [0]}', "unknown key 'timestamp'"),
    "stamps-length": (b'{"matrices": [[1, 0, 0, 0, 1, 0, 0, 0, 1]], "timestamps": [0, 1]}', "2 timestamps for 1"),
    "stamps-text": (b'{"matrices": [[1, 0, 0, 0, 1, 0, 0, 0, 1]], "timestamps": ["0"]}', "timestamp 0 is a string"),
    "latin1": (b'[[1, 0, 0, 0, 1, 0, 0, 0, 1]] \xe9', "not UTF-8"),
    "empty-list": (b"[]", "no matrices"),
    "syntax": (b"[[1, 2,", "line 1, column 8: invalid JSON"),
}


@pytest.mark.parametrize("data, fragment", NAMED_JSON.values(), ids=NAMED_JSON.keys())
def test_json_named_cases(data: bytes, fragment: str) -> None:
    _path, out = _read(data, ".json")
    assert isinstance(out, ValueError) and fragment in str(out), f"expected an error naming {fragment!r}, got {out!r}"


def test_json_huge_int_and_nan_are_numbers() -> None:
    """A 5000-digit integer is a (huge, non-finite) number, not a parser crash; NaN is kept."""
    _path, out = _read(b"[[" + b"9" * 5000 + b", 0, 0, 0, 1, 0, 0, 0, NaN]]", ".json")
    assert not isinstance(out, ValueError), out
    assert math.isinf(out[0][0, 0, 0]) and math.isnan(out[0][0, 2, 2]), out[0]


# ------------------------------------------------------------------------------------------ .npy
def _npy_bytes(a: np.ndarray) -> bytes:
    import io

    buf = io.BytesIO()
    np.save(buf, a, allow_pickle=True)
    return buf.getvalue()


_GOOD_DTYPES = ["<f8", ">f8", "<f4", "<f2", "<i4", ">i8", "u1"]


@st.composite
def npy_files(draw: st.DrawFn) -> tuple[bytes, np.ndarray]:
    n = draw(st.integers(1, 5))
    shape = draw(st.sampled_from([(n, 3, 3), (n, 9), (3, 3)]))
    dtype = draw(st.sampled_from(_GOOD_DTYPES))
    a = (np.arange(math.prod(shape)) % 7).reshape(shape).astype(dtype)
    if draw(st.booleans()):
        a = np.asfortranarray(a)
    return _npy_bytes(a), a


@FUZZ
@given(item=npy_files())
def test_npy_valid_round_trip(item: tuple[bytes, np.ndarray]) -> None:
    data, a = item
    _path, out = _read(data, ".npy")
    assert not isinstance(out, ValueError), f"a valid {a.dtype} {a.shape} array was refused: {out}"
    np.testing.assert_array_equal(out[0], a.astype(float).reshape(-1, 3, 3))


@FUZZ
@given(item=npy_files(), i=st.integers(0, 200), piece=st.binary(min_size=1, max_size=4),
       kind=st.sampled_from(["replace", "truncate", "append"]))
def test_npy_corrupted(item: tuple[bytes, np.ndarray], i: int, piece: bytes, kind: str) -> None:
    data, a = item
    i = min(i, len(data))
    bad = {"replace": data[:i] + piece + data[i + len(piece):], "truncate": data[:i],
           "append": data + piece}[kind]
    path, out = _read(bad, ".npy")
    if not isinstance(out, ValueError):  # accepted: then it is what numpy itself reads, as floats
        ref = np.load(path, allow_pickle=False)
        np.testing.assert_array_equal(out[0], np.asarray(ref, dtype=float).reshape(-1, 3, 3))


@FUZZ
@given(data=st.binary(max_size=200))
def test_npy_arbitrary_bytes(data: bytes) -> None:
    _read(data, ".npy")
    _read(b"\x93NUMPY" + data, ".npy")


NAMED_NPY = {
    "pickled-objects": (_npy_bytes(np.array([None, 1.0], dtype=object)), "holds Python objects (pickled"),
    "structured": (_npy_bytes(np.zeros(2, dtype=[("a", "f8"), ("b", "i4")])), "structured array"),
    "complex": (_npy_bytes(np.zeros((1, 3, 3), complex)), "complex array"),
    "strings": (_npy_bytes(np.array(["a", "b"])), "string array"),
    "booleans": (_npy_bytes(np.eye(3, dtype=bool)), "boolean array"),
    "shape": (_npy_bytes(np.zeros((2, 4))), "shape (2, 4)"),
    "empty": (_npy_bytes(np.zeros((0, 3, 3))), "no matrices"),
    "truncated": (_npy_bytes(np.zeros((2, 3, 3)))[:-3], "truncated"),
    "trailing-bytes": (_npy_bytes(np.zeros((2, 3, 3))) + b"junk", "bytes after the array data"),
    "text-file": (b"1,0,0,0,1,0,0,0,1\n", "not a .npy array file"),
    "npz": (b"PK\x03\x04rest", ".npz (zip) archive"),
    "header-garbage": (_npy_bytes(np.zeros((2, 3, 3))).replace(b"descr", b"de(cr"), "corrupt .npy header"),
}


@pytest.mark.parametrize("data, fragment", NAMED_NPY.values(), ids=NAMED_NPY.keys())
def test_npy_named_cases(data: bytes, fragment: str) -> None:
    _path, out = _read(data, ".npy")
    assert isinstance(out, ValueError) and fragment in str(out), f"expected an error naming {fragment!r}, got {out!r}"
    assert "allow_pickle" not in str(out), f"numpy's pickle advice leaked: {out}"
