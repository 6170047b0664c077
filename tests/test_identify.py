"""``eulerlab.identify`` and ``eulerlab identify``: name the convention of paired rotations and angles.

Data are made with eulerlab itself from a known convention; identify must list that convention, and
every candidate it lists must really reproduce the data (checked here with ``eulerlab.compose``, not
with identify's own quaternion search)."""

from __future__ import annotations

import io
import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

import eulerlab
from eulerlab._identification import Candidate, Identification, identify
from eulerlab._readings import Reading
from eulerlab.cli import main
from eulerlab.io._readers import read_table

ROOT = Path(__file__).resolve().parents[1]
SCALES = {"radians": 1.0, "degrees": math.pi / 180, "radians read as degrees": 180 / math.pi}
TOL = 1e-6

Key = tuple[str, tuple[int, ...], str, bool, "str | None"]


def _values(rad: np.ndarray, unit: str) -> np.ndarray:
    """What a file in ``unit`` holds for the angles ``rad`` (radians)."""
    return rad / SCALES[unit]


def _matrices(values: np.ndarray, seq: str, order: tuple[int, ...], unit: str, transposed: bool) -> np.ndarray:
    """The rotations of a log whose angle file holds ``values``, by the convention named."""
    m = eulerlab.compose(values[:, list(order)] * SCALES[unit], seq)
    return np.swapaxes(m, -1, -2) if transposed else m


def _rad(n: int, k: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.4, 1.4, (n, k))


def _key(c: Candidate) -> Key:
    return (c.seq, c.order, c.unit, c.transposed, c.layout)


def _twin(key: Key) -> Key:
    seq, order, unit, transposed, layout = key
    return (eulerlab.convention(seq).counterpart.seq, tuple(reversed(order)), unit, transposed, layout)


def _data_matrices(res: Identification, matrices: np.ndarray | None, quats: np.ndarray | None,
                   layout: str | None) -> np.ndarray:
    if matrices is not None:
        return matrices
    assert quats is not None
    return eulerlab.quaternion_to_matrix(quats, scalar_first=layout == "wxyz")


def _assert_every_candidate_reproduces(res: Identification, values: np.ndarray, *, matrices: np.ndarray | None = None,
                                       quats: np.ndarray | None = None) -> None:
    """Each listed candidate, composed independently, matches the data within tol on the rows it claims."""
    for c in res.candidates:
        rows = np.concatenate([np.arange(a, b + 1) for a, b in c.fitted])
        want = _data_matrices(res, matrices, quats, c.layout)[rows]
        got = _matrices(values[rows], c.seq, c.order, c.unit, c.transposed)
        err = float(np.max(np.abs(got - want)))
        # |entry difference| <= the rotation angle between the two, which fits only when <= tol
        assert err <= TOL, f"{c.label} claims rows {c.fitted} but misses them by {err:.3g} > {TOL}"


def _assert_names(res: Identification, truth: Key) -> None:
    keys = {_key(c) for c in res.complete}
    assert truth in keys, f"the generating convention {truth} should fit every row; complete: {sorted(keys)[:6]}"
    strong = {_key(c) for c in res.complete if not c.weaker}
    assert strong == {truth, _twin(truth)}, (
        f"random angles should single out {truth} and its twin, but these fit every row: {sorted(strong)}")


# ------------------------------------------------------------------------------------ matrices
MATRIX_CASES = (
    [(seq, (0, 1, 2), "radians", False) for seq in eulerlab.SEQUENCES if len(seq) == 3]
    + [(seq, order, unit, transposed)
       for seq in ("ZYX", "zxz", "XZY")
       for order in ((0, 1, 2), (2, 1, 0), (1, 0, 2), (0, 2, 1), (1, 2, 0), (2, 0, 1))
       for unit in SCALES
       for transposed in (False, True)]
)


def _case_id(case: tuple[Any, ...]) -> str:
    seq, order, unit, transposed = case[:4]
    rest = "-".join(str(x) for x in case[4:])
    return "-".join([seq, "".join(map(str, order)), unit.replace(" ", "_"), "T" if transposed else "N"]
                    + ([rest] if rest else []))


@pytest.mark.parametrize("case", dict.fromkeys(MATRIX_CASES), ids=_case_id)
def test_names_the_convention_of_matrices(case: tuple[str, tuple[int, ...], str, bool]) -> None:
    seq, order, unit, transposed = case
    values = _values(_rad(64, 3, seed=len(MATRIX_CASES)), unit)
    m = _matrices(values, seq, order, unit, transposed)
    res = identify(values, matrices=m)
    assert res.fits_all and not res.unmatched and not res.bad, f"clean data should fit: {res.summary()}"
    _assert_names(res, (seq, order, unit, transposed, None))
    _assert_every_candidate_reproduces(res, values, matrices=m)


TWO_AXIS = [s for a in "XYZ" for b in "XYZ" if a != b for s in (a + b, (a + b).lower())]


@pytest.mark.parametrize("case", [(seq, order, unit, False) for seq in TWO_AXIS
                                  for order in ((0, 1), (1, 0)) for unit in ("radians", "degrees")], ids=_case_id)
def test_names_two_axis_sequences(case: tuple[str, tuple[int, ...], str, bool]) -> None:
    seq, order, unit, transposed = case
    values = _values(_rad(40, 2, seed=5), unit)
    m = _matrices(values, seq, order, unit, transposed)
    res = identify(values, matrices=m)
    assert res.n_axes == 2 and res.fits_all, res.summary()
    _assert_names(res, (seq, order, unit, transposed, None))
    _assert_every_candidate_reproduces(res, values, matrices=m)


@pytest.mark.parametrize("case", [(seq, (0,), unit, transposed) for seq in "XYZxyz" for unit in SCALES
                                  for transposed in (False, True)], ids=_case_id)
def test_names_one_axis_sequences_from_a_flat_column(case: tuple[str, tuple[int, ...], str, bool]) -> None:
    seq, order, unit, transposed = case
    values = _values(_rad(30, 1, seed=6), unit)
    m = _matrices(values, seq, order, unit, transposed)
    res = identify(values[:, 0], matrices=m.reshape(-1, 9))  # a 1-d angle array and flat matrices
    assert res.n_axes == 1 and res.fits_all, res.summary()
    _assert_names(res, (seq, order, unit, transposed, None))
    _assert_every_candidate_reproduces(res, values, matrices=m)


# --------------------------------------------------------------------------------- quaternions
QUAT_CASES = [(seq, order, unit, transposed, layout)
              for seq, order in (("ZYX", (0, 1, 2)), ("xyx", (2, 0, 1)), ("YZ", (1, 0)))
              for unit in ("radians", "degrees")
              for transposed in (False, True)
              for layout in ("wxyz", "xyzw")]


@pytest.mark.parametrize("case", QUAT_CASES, ids=_case_id)
def test_names_the_convention_and_layout_of_quaternions(case: tuple[str, tuple[int, ...], str, bool, str]) -> None:
    seq, order, unit, transposed, layout = case
    values = _values(_rad(64, len(seq), seed=7), unit)
    q = eulerlab.compose_quaternion(values[:, list(order)] * SCALES[unit], seq, scalar_first=True)
    if transposed:
        q = q * [1, -1, -1, -1]  # the conjugate: the inverse rotation
    q = q * np.where(np.random.default_rng(8).random(64) < 0.5, -1.0, 1.0)[:, None]  # any sign per row
    if layout == "xyzw":
        q = q[:, [1, 2, 3, 0]]
    res = identify(values, quaternions=q)
    assert res.fits_all and res.source == "quaternions", res.summary()
    _assert_names(res, (seq, order, unit, transposed, layout))
    _assert_every_candidate_reproduces(res, values, quats=q)


def test_quaternions_off_unit_norm_are_normalised_with_a_note() -> None:
    values = _rad(20, 3, seed=9)
    q = eulerlab.compose_quaternion(values, "ZYX", scalar_first=True)
    q[[3, 4, 5, 11]] *= 2.0
    res = identify(values, quaternions=q)
    assert res.fits_all, res.summary()
    assert ("ZYX", (0, 1, 2), "radians", False, "wxyz") in {_key(c) for c in res.complete}
    assert any(n.startswith("rows 3-5 and 11: the quaternion's norm is off 1 by up to 1") for n in res.notes), (
        f"the rows normalised should be named: {res.notes}")


# ----------------------------------------------------------------------- mixed and glitched logs
def test_a_glitched_log_names_the_rows_that_fit_none() -> None:
    values = _rad(500, 3, seed=10)
    m = _matrices(values, "ZYX", (0, 1, 2), "radians", False)
    m[120:140] = eulerlab.so3.random_rotations(20, seed=11)
    res = identify(values, matrices=m)
    assert not res.fits_all
    assert res.unmatched == ((120, 139),), f"rows 120-139 were corrupted, got unmatched {res.unmatched}"
    best = res.candidates[0]
    assert (best.seq, best.order) in {("ZYX", (0, 1, 2)), ("xyz", (2, 1, 0))}, best.describe()
    assert best.missed == ((120, 139),) and best.n_fitted == 480, best.describe()
    summary = res.summary()
    assert "rows 120-139 fit none of the candidates" in summary, summary
    assert any(line.startswith("rows 0-119 and 140-499 fit") and "ZYX" in line for line in summary), summary
    _assert_every_candidate_reproduces(res, values, matrices=m)


def test_a_log_that_mixes_two_conventions_is_split_between_them() -> None:
    values = _rad(500, 3, seed=12)
    m = _matrices(values, "ZYX", (0, 1, 2), "radians", False)
    m[300:] = _matrices(values[300:], "XYZ", (0, 1, 2), "degrees", True)
    res = identify(values, matrices=m)
    assert not res.fits_all and not res.unmatched, res.summary()
    parts = [(res.candidates[i], rows) for i, rows in res.cover]
    assert len(parts) == 2, f"two conventions explain the log, got {[(c.label, r) for c, r in parts]}"
    (first, rows0), (second, rows1) = parts
    assert first.intrinsic and (first.seq, first.unit, first.transposed) == ("ZYX", "radians", False), first.label
    assert rows0 == ((0, 299),), rows0
    assert second.intrinsic and (second.seq, second.unit, second.transposed) == ("XYZ", "degrees", True), second.label
    assert rows1 == ((300, 499),), rows1
    _assert_every_candidate_reproduces(res, values, matrices=m)


def test_bad_rows_are_reported_never_dropped() -> None:
    values = _rad(50, 3, seed=13)
    m = _matrices(values, "ZYX", (0, 1, 2), "radians", False)
    m[3] = -m[3]  # a reflection
    m[4, 0, 0] = np.nan
    values[7, 1] = np.inf
    m[9] += 1e-3  # not orthonormal
    res = identify(values, matrices=m)
    reasons = {b.reason.split(" (")[0]: b.rows for b in res.bad}
    assert reasons == {"the angles hold NaN or inf": ((7, 7),), "the matrix holds NaN or inf": ((4, 4),),
                       "the matrix is a reflection": ((3, 3),),
                       "the matrix is not orthonormal within tol 1e-06": ((9, 9),)}, reasons
    assert not res.fits_all, "bad rows fit no convention"
    best = res.candidates[0]
    assert best.missed == ((3, 4), (7, 7), (9, 9)) and best.n_fitted == 46, best.describe()
    assert "row 3 could not be checked: the matrix is a reflection (det < 0), not a rotation" in res.summary()
    assert not res.unmatched, "bad rows are not counted as rows that fit none"


# ----------------------------------------------------------------------- units and ambiguity
def test_tiny_angles_in_degrees_fit_radians_too_and_the_residual_decides() -> None:
    values = np.random.default_rng(14).uniform(-1e-7, 1e-7, (50, 3))  # degrees, tiny
    m = _matrices(values, "ZYX", (0, 1, 2), "degrees", False)
    res = identify(values, matrices=m)
    by_key = {_key(c): c for c in res.complete}
    truth = by_key[("ZYX", (0, 1, 2), "degrees", False, None)]
    radians = by_key.get(("ZYX", (0, 1, 2), "radians", False, None))
    assert radians is not None, "read as radians the tiny angles also fit within the tolerance"
    assert not truth.weaker and radians.weaker, f"the residual should decide: {truth.describe()} / {radians.describe()}"
    assert radians.worst_residual > 100 * truth.worst_residual
    assert all(c.unit == "degrees" for c in res.complete if not c.weaker), "only degree readings are plausible"
    assert any("the residual says degrees" in n for n in res.notes), res.notes
    _assert_every_candidate_reproduces(res, values, matrices=m)


def test_ordinary_degrees_do_not_fit_as_radians() -> None:
    values = np.degrees(_rad(50, 3, seed=15))
    res = identify(values, matrices=_matrices(values, "zyz", (0, 1, 2), "degrees", False))
    assert {c.unit for c in res.candidates if c.n_fitted > 1} == {"degrees"}, [c.label for c in res.candidates]


def test_special_rows_that_fit_several_conventions_are_named() -> None:
    values = _rad(40, 3, seed=16)
    values[[5, 6, 7, 30], 2] = 0.0  # a zero third angle: ZYX(a1, a2, 0) == ZYZ(a1, a2, 0) == ...
    m = _matrices(values, "ZYX", (0, 1, 2), "radians", False)
    res = identify(values, matrices=m)
    _assert_names(res, ("ZYX", (0, 1, 2), "radians", False, None))
    assert res.ambiguous == ((5, 7), (30, 30)), f"rows 5-7 and 30 fit other conventions too, got {res.ambiguous}"
    assert any(line.startswith("rows 5-7 and 30 also fit other conventions") for line in res.summary()), res.summary()
    zyz = [c for c in res.candidates if (c.seq, c.order, c.unit, c.transposed) == ("ZYZ", (0, 1, 2), "radians", False)]
    assert zyz and zyz[0].fitted == ((5, 7), (30, 30)), [c.describe() for c in zyz]
    _assert_every_candidate_reproduces(res, values, matrices=m)


def test_when_no_row_tells_conventions_apart_all_are_listed_and_why() -> None:
    values = _rad(30, 3, seed=17)
    values[:, 2] = 0.0  # every row: the third axis is never seen
    m = _matrices(values, "ZYX", (0, 1, 2), "radians", False)
    res = identify(values, matrices=m)
    strong = {(c.seq, c.order) for c in res.complete if not c.weaker and c.intrinsic}
    assert {("ZYX", (0, 1, 2)), ("ZYZ", (0, 1, 2))} <= strong, f"both fit every row: {sorted(strong)}"
    assert res.ambiguous == ((0, 29),), res.ambiguous
    assert "no row tells them apart" in res.summary()[0], res.summary()
    assert any("column a3 is 0 on every row" in n for n in res.notes), res.notes
    _assert_every_candidate_reproduces(res, values, matrices=m)


def test_gimbal_lock_rows_with_a_zero_angle_are_ambiguous() -> None:
    values = _rad(20, 3, seed=18)
    values[:, 1] = math.pi / 2
    values[:, 2] = 0.0
    m = _matrices(values, "ZYX", (0, 1, 2), "radians", False)
    res = identify(values, matrices=m)
    assert any("are at the gimbal lock of" in n for n in res.notes), res.notes
    _assert_every_candidate_reproduces(res, values, matrices=m)


def test_json_is_strict_and_complete() -> None:
    values = _rad(30, 3, seed=19)
    m = _matrices(values, "ZYX", (0, 1, 2), "radians", False)
    m[10] = -m[10]
    data = identify(values, matrices=m).to_json()
    text = json.dumps(data, allow_nan=False)
    back = json.loads(text)
    assert back["fits_all"] is False and back["bad"][0]["rows"] == [[10, 10]], back["bad"]
    first = back["candidates"][0]
    assert first["seq"] in ("ZYX", "xyz") and first["missed"] == [[10, 10]] and first["rows_fitted"] == 29, first


def test_a_candidate_composes_the_data() -> None:
    values = _rad(12, 3, seed=25)
    m = _matrices(values, "yzy", (1, 2, 0), "degrees", True)
    best = identify(values, matrices=m).complete[0]
    err = float(np.max(np.abs(best.compose(values) - m)))
    assert err <= 1e-14, f"{best.label}.compose should rebuild the matrices, off by {err:.3g}"
    assert best.scale == SCALES[best.unit]


def test_a_candidate_is_a_reading_of_the_data() -> None:
    values = _rad(12, 3, seed=26)
    m = _matrices(values, "ZXY", (2, 0, 1), "degrees", False)
    best = identify(values, matrices=m).complete[0]
    assert isinstance(best.reading, Reading), f"expected a Reading, got {type(best.reading).__name__}"
    got = (best.reading.seq, best.reading.order, best.reading.unit, best.reading.transposed, best.reading.layout)
    assert got == _key(best), f"the candidate's fields {_key(best)} should be its reading's, got {got}"
    twin = best.reading.counterpart()
    assert (twin.seq, twin.order) == best.twin, f"twin {best.twin}, but the reading's counterpart is {twin}"


def test_identify_loads_neither_hypothesis_nor_the_engine() -> None:
    code = ("import sys, numpy as np, eulerlab; a = np.random.default_rng(0).uniform(-1, 1, (5, 3)); "
            "r = eulerlab.identify(a, matrices=eulerlab.compose(a, 'ZYX')); assert r.fits_all; "
            "print(' '.join(sorted(m for m in sys.modules if m.split('.')[0] in ('hypothesis', 'eulerlab'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120).stdout
    loaded = out.split()
    assert "eulerlab._identification" in loaded, f"eulerlab.identify should have run, loaded {loaded}"
    heavy = [m for m in loaded if m == "hypothesis" or m.startswith(("hypothesis.", "eulerlab.properties",
                                                                     "eulerlab.targets"))]
    assert not heavy, f"import eulerlab; eulerlab.identify(...) should load no engine, targets or Hypothesis: {heavy}"


# ------------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("kwargs, fragment", [
    ({"angles": np.zeros((3, 3)), "matrices": np.tile(np.eye(3), (4, 1, 1))},
     "4 rows of matrices but 3 rows of angles"),
    ({"angles": np.zeros((3, 3))}, "exactly one of matrices= and quaternions=.*got neither"),
    ({"angles": np.zeros((3, 3)), "matrices": np.tile(np.eye(3), (3, 1, 1)), "quaternions": np.zeros((3, 4))},
     "got both"),
    ({"angles": np.zeros((3, 4)), "matrices": np.tile(np.eye(3), (3, 1, 1))}, "1, 2 or 3 columns"),
    ({"angles": np.zeros((3, 3)), "matrices": np.zeros((3, 4, 4))}, r"matrices must have shape \(n, 3, 3\)"),
    ({"angles": np.zeros((3, 3)), "quaternions": np.zeros((3, 3))}, "quaternions must have shape"),
    ({"angles": np.zeros((3, 3)), "matrices": np.tile(np.eye(3), (3, 1, 1)), "tol": -1.0}, "tol must be"),
    ({"angles": np.zeros((3, 3)), "matrices": np.tile(np.eye(3), (3, 1, 1)), "tol": math.nan}, "tol must be"),
    ({"angles": np.zeros((0, 3)), "matrices": np.zeros((0, 3, 3))}, "no rows"),
    ({"angles": [["a", "b", "c"]], "matrices": np.eye(3)[None]}, "angles must hold real numbers"),
], ids=["row-counts", "neither", "both", "four-columns", "matrix-shape", "quat-shape", "tol-negative", "tol-nan",
        "empty", "text"])
def test_bad_arguments_name_the_value(kwargs: dict[str, Any], fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        identify(**kwargs)


def test_zero_and_nan_quaternions_are_bad_rows() -> None:
    values = _rad(6, 3, seed=20)
    q = eulerlab.compose_quaternion(values, "ZYX", scalar_first=True)
    q[1] = 0.0
    q[2, 3] = np.nan
    res = identify(values, quaternions=q)
    assert {b.reason: b.rows for b in res.bad} == {"the quaternion holds NaN or inf": ((2, 2),),
                                                    "the quaternion is zero": ((1, 1),)}, res.bad


# ------------------------------------------------------------------------------------ the readers
@pytest.mark.parametrize("name, text, widths, fragment", [
    ("a.csv", "1,2,3,4,5\n", (1, 2, 3, 4), "line 1: 5 columns; expected 1 to 3"),
    ("b.csv", "t,a\n1,2\n1,2,3\n", (1, 2, 3, 4), "line 3: 3 columns, but line 2 has 2"),
    ("c.csv", "1,2\n1,x\n", (2,), "line 2, column 2: 'x' is not a number"),
    ("d.json", "[[1, 2], [3]]", (2,), "row 1 has 1 numbers, but row 0 has 2"),
    ("e.json", '{"angles": [[1, "2"]]}', (2,), "row 0, entry 1: a string"),
    ("f.json", '{"rows": [[1]]}', (1,), "unknown key 'rows'"),
    ("g.csv", "t,a,b\n", (2, 3), "no angles found (only a header, on line 1)"),
], ids=["csv-width", "csv-ragged", "csv-text", "json-ragged", "json-text", "json-key", "csv-header-only"])
def test_read_table_names_the_problem(tmp_path: Path, name: str, text: str, widths: tuple[int, ...],
                                      fragment: str) -> None:
    (tmp_path / name).write_text(text)
    with pytest.raises(ValueError, match=re.escape(fragment)) as err:
        read_table(tmp_path / name, widths=widths, name="angles", expected="expected 1 to 3 angles")
    assert str(err.value).startswith(str(tmp_path / name)), f"the message should start with the file: {err.value}"


def test_read_table_reads_csv_json_npy_alike(tmp_path: Path) -> None:
    rows = np.array([[0.0, 1.5, -2.0, 3.25], [0.1, 0.5, 1e-3, -7.0]])
    (tmp_path / "q.csv").write_text("t,x,y,z\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n")
    (tmp_path / "q.json").write_text(json.dumps({"quaternions": rows.tolist()}))
    np.save(tmp_path / "q.npy", rows)
    for name in ("q.csv", "q.json", "q.npy"):
        table = read_table(tmp_path / name, widths=(4, 5), name="quaternions", expected="4 or 5")
        np.testing.assert_array_equal(table.values, rows, err_msg=name)
    table = read_table(tmp_path / "q.csv", widths=(4,), name="quaternions", expected="4")
    assert table.header == ("t", "x", "y", "z") and table.header_line == 1
    assert table.lines is not None and list(table.lines) == [2, 3], table.lines
    np.save(tmp_path / "one.npy", np.arange(3.0))
    assert read_table(tmp_path / "one.npy", widths=(1, 2), name="angles", expected="1").values.shape == (3, 1)
    np.save(tmp_path / "bad.npy", np.zeros((3, 7)))
    with pytest.raises(ValueError, match=r"array of shape \(3, 7\); expected \(n, w\) with w in 1, 2"):
        read_table(tmp_path / "bad.npy", widths=(1, 2), name="angles", expected="1")


# ------------------------------------------------------------------------------------------ CLI
def _run(argv: list[str]) -> tuple[int, str]:
    buf = io.StringIO()
    code = main(argv, console=Console(file=buf, width=400))
    return code, buf.getvalue()


def _write_csv(path: Path, header: str, rows: np.ndarray, first: np.ndarray | None = None) -> Path:
    lines = [header] if header else []
    for i, r in enumerate(rows.reshape(len(rows), -1)):
        cells = ([repr(float(first[i]))] if first is not None else []) + [repr(float(v)) for v in r]
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def log(tmp_path: Path) -> tuple[Path, Path, np.ndarray]:
    """A 60-row log: matrices and 't,roll,pitch,yaw' in degrees, matrices = ZYX(yaw, pitch, roll)."""
    t = np.arange(60) / 10
    deg = np.degrees(_rad(60, 3, seed=21))
    m = _matrices(deg, "ZYX", (2, 1, 0), "degrees", False)
    mats = _write_csv(tmp_path / "m[1].csv", "t," + ",".join(f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)), m, t)
    angles = _write_csv(tmp_path / "a.csv", "t,roll,pitch,yaw", deg, t)
    return mats, angles, m


def test_cli_header_and_time_column(log: tuple[Path, Path, np.ndarray], tmp_path: Path) -> None:
    mats, angles, _ = log
    out_json = tmp_path / "id.json"
    code, out = _run(["identify", "--matrices", str(mats), "--angles", str(angles), "--json", str(out_json)])
    assert code == 0, out
    assert f"read 60 matrices from {mats}" in out, "the file name (with brackets) is printed as is"
    assert "the first column is an index or time (4 columns), the angles are the other 3" in out, out
    # ZYX on (yaw, pitch, roll) = extrinsic xyz on (roll, pitch, yaw): the spelling with the columns in order first
    assert "extrinsic xyz, in degrees fits all 60 rows" in out, out
    assert "the same rotations as intrinsic ZYX with the angles in the order (a3, a2, a1), in degrees" in out, out
    data = json.loads(out_json.read_text(), parse_constant=lambda token: pytest.fail(f"non-strict JSON {token}"))
    assert data["fits_all"] is True and data["time_column"] is True and data["angle_columns"] == 3
    assert {(c["seq"], tuple(c["order"])) for c in data["candidates"] if c["fits_all"]} == {
        ("ZYX", (2, 1, 0)), ("xyz", (0, 1, 2))}, data["candidates"][:2]


def test_cli_time_column_named_by_the_header(tmp_path: Path) -> None:
    rad = _rad(20, 2, seed=22)
    m = _matrices(rad, "XZ", (0, 1), "radians", False)
    mats = _write_csv(tmp_path / "m.csv", "", m)
    angles = _write_csv(tmp_path / "a.csv", "time,a,b", rad, np.arange(20.0))
    code, out = _run(["identify", "--matrices", str(mats), "--angles", str(angles)])
    assert code == 0, out
    assert "the header calls it 'time'" in out and "intrinsic XZ, in radians fits all 20 rows" in out, out
    plain = _write_csv(tmp_path / "b.csv", "", rad, np.arange(20.0))  # no header: 3 columns are 3 angles
    code, out = _run(["identify", "--matrices", str(mats), "--angles", str(plain)])
    assert code == 1 and "pass --angle-columns 2" in out, out
    code, out = _run(["identify", "--matrices", str(mats), "--angles", str(plain), "--angle-columns", "2"])
    assert code == 0, out


def test_cli_notes_time_columns_that_differ(log: tuple[Path, Path, np.ndarray], tmp_path: Path) -> None:
    mats, _, _ = log
    deg = np.degrees(_rad(60, 3, seed=21))
    shifted = _write_csv(tmp_path / "late.csv", "t,roll,pitch,yaw", deg, np.arange(60) / 10 + 0.05)
    code, out = _run(["identify", "--matrices", str(mats), "--angles", str(shifted)])
    assert code == 0, out
    assert "note: the files' time columns differ on 60 rows (first: row 0, 0 vs 0.05)" in out, out


def test_cli_quaternions_with_a_time_column(tmp_path: Path) -> None:
    rad = _rad(25, 3, seed=23)
    q = eulerlab.compose_quaternion(rad, "zyx", scalar_first=False)
    t = np.arange(25) * 0.01
    quats = _write_csv(tmp_path / "q.csv", "t,qx,qy,qz,qw", q, t)
    angles = _write_csv(tmp_path / "a.csv", "", rad, t)  # 4 columns: time first
    code, out = _run(["identify", "--quaternions", str(quats), "--angles", str(angles)])
    assert code == 0, out
    assert "extrinsic zyx, in radians, quaternions stored x, y, z, w fits all 25 rows" in out, out


def test_cli_glitched_log_exits_1_and_names_the_rows(log: tuple[Path, Path, np.ndarray], tmp_path: Path) -> None:
    mats, angles, m = log
    bad = m.copy()
    bad[40:45] = eulerlab.so3.random_rotations(5, seed=24)
    glitched = _write_csv(tmp_path / "g.csv", "", bad, np.arange(60) / 10)
    code, out = _run(["identify", "--matrices", str(glitched), "--angles", str(angles)])
    assert code == 1, out
    assert "rows 40-44 fit none of the candidates" in out, out
    assert "rows 0-39 and 45-59 fit extrinsic xyz, in degrees" in out, out


@pytest.mark.parametrize("problem, fragment", [
    ("rows", "has 59 rows of matrices but"),
    ("cell", "line 2, column 2: 'x' is not a number"),
    ("columns", "line 2: 5 columns; expected 1 to 3 angles"),
    ("missing", "no such file"),
    ("same", "are the same file"),
    ("tol", "--tol must be a finite real number > 0, got -1.0"),
], ids=lambda v: v if " " not in v else None)
def test_cli_bad_input_is_one_line_and_exit_2(log: tuple[Path, Path, np.ndarray], tmp_path: Path, problem: str,
                                              fragment: str, capsys: pytest.CaptureFixture[str]) -> None:
    mats, angles, m = log
    argv = ["identify", "--matrices", str(mats), "--angles", str(angles)]
    if problem == "rows":
        argv[2] = str(_write_csv(tmp_path / "short.csv", "", m[:59]))
    elif problem == "cell":
        (tmp_path / "x.csv").write_text("1,2,3\n4,x,6\n")
        argv[4] = str(tmp_path / "x.csv")
        argv[2] = str(_write_csv(tmp_path / "two.csv", "", m[:2]))
    elif problem == "columns":
        (tmp_path / "w.csv").write_text("h1,h2,h3,h4,h5\n1,2,3,4,5\n")
        argv[4] = str(tmp_path / "w.csv")
    elif problem == "missing":
        argv[4] = str(tmp_path / "nope.csv")
    elif problem == "same":
        argv[4] = argv[2]
    else:
        argv += ["--tol", "-1"]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert fragment in " ".join(err.split()) and "Traceback" not in err, err
    if problem == "rows":
        assert "59 rows of matrices" in err and "60 rows of angles" in err, "both counts are named"


def test_cli_reflection_and_nan_rows(log: tuple[Path, Path, np.ndarray], tmp_path: Path) -> None:
    _, angles, m = log
    bad = m.copy()
    bad[2] = -bad[2]
    bad[5, 1, 1] = np.nan
    path = tmp_path / "bad.npy"
    np.save(path, bad)
    code, out = _run(["identify", "--matrices", str(path), "--angles", str(angles)])
    assert code == 1, out
    assert "row 2 could not be checked: the matrix is a reflection" in out, out
    assert "row 5 could not be checked: the matrix holds NaN or inf" in out, out


# ------------------------------------------------------------------------------------- examples
def test_example_pair_is_what_its_script_writes(tmp_path: Path) -> None:
    shutil.copy(ROOT / "examples" / "identify_make.py", tmp_path)
    subprocess.run([sys.executable, str(tmp_path / "identify_make.py")], check=True, timeout=120)
    for name in ("identify_matrices.csv", "identify_angles.csv"):
        assert (tmp_path / name).read_text() == (ROOT / "examples" / name).read_text(), (
            f"examples/{name} is not what examples/identify_make.py writes; rerun the script")


def test_example_pair_is_identified() -> None:
    code, out = _run(["identify", "--matrices", str(ROOT / "examples" / "identify_matrices.csv"),
                      "--angles", str(ROOT / "examples" / "identify_angles.csv")])
    assert code == 0, out
    assert "extrinsic xyz transposed (a passive rotation, or the matrix stored column-major), in degrees fits all " \
           "40 rows" in out, out


# ------------------------------------------------------------------- the tolerance the data call for
def _imu_log(n: int = 2000, seed: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """(angles in degrees, ZYX matrices), yaw and roll over the whole turn, pitch to +-89.9 and every
    25th row within 0.01 deg of the lock: an IMU's attitude log, before it is written."""
    rng = np.random.default_rng(seed)
    deg = np.column_stack([rng.uniform(-180, 180, n), rng.uniform(-89.9, 89.9, n), rng.uniform(-180, 180, n)])
    deg[::25, 1] = 89.99 + rng.uniform(0, 0.0099, len(deg[::25]))
    return deg, eulerlab.compose(deg, "ZYX", degrees=True)


def _written(x: np.ndarray, fmt: str) -> np.ndarray:
    """``x`` as a text file holds it, read back: every value formatted with ``fmt`` and parsed."""
    return np.array([float(format(v, fmt)) for v in x.ravel()]).reshape(x.shape)


@pytest.mark.parametrize("store, kind", [
    (lambda x: _written(x, ".7g"), "7 significant digits"),
    (lambda x: _written(x, ".6g"), "6 significant digits"),
    (lambda x: _written(x, ".5f"), "5 decimals"),
    (lambda x: x.astype(np.float32), "float32"),
    (lambda x: x, "full float64 precision"),
], ids=["7-digits", "6-digits", "5-decimals", "float32", "float64"])
def test_the_tolerance_is_the_datas_own(store: Any, kind: str) -> None:
    deg, m = _imu_log()
    res = identify(store(deg), matrices=store(m))
    assert res.fits_all and res.complete[0].seq in ("ZYX", "xyz"), res.summary()
    assert res.tol_why.startswith("inferred:") and f"written with {kind}" in res.tol_why, res.tol_why
    assert any(line.startswith(f"tol {res.tol:.3g} rad, inferred:") for line in res.summary()), res.summary()
    assert res.tol >= 1e-6 and (res.tol < 1e-4 or kind == "5 decimals"), f"{kind}: tol {res.tol:g} is not tight"


def test_seven_digits_did_not_fit_at_the_old_default() -> None:
    """The case from the field: a 7-digit log fit no candidate at the old fixed 1e-6 (rows within
    rounding of it "fit none"); the tolerance it carries fits every row."""
    deg, m = _imu_log()
    a7, m7 = _written(deg, ".7g"), _written(m, ".7g")
    fixed = identify(a7, matrices=m7, tol=1e-6)
    assert not fixed.fits_all and fixed.tol_why == "given", fixed.summary()
    assert identify(a7, matrices=m7).fits_all


def test_glitches_still_fail_the_inferred_tolerance() -> None:
    deg, m = _imu_log()
    m[700:710] = eulerlab.so3.random_rotations(10, seed=31)
    deg[900, 0] += 0.05  # a twentieth of a degree: far above 7 digits' rounding
    res = identify(_written(deg, ".7g"), matrices=_written(m, ".7g"))
    assert res.unmatched == ((700, 709), (900, 900)), f"the glitched rows should fit none: {res.summary()}"
    assert res.tol < 1e-4, f"the glitches must not loosen the tolerance: {res.tol_why}"


def test_cli_infers_the_tolerance_of_a_seven_digit_log(tmp_path: Path) -> None:
    deg, m = _imu_log(400)
    (tmp_path / "m.csv").write_text("\n".join(",".join(f"{v:.7g}" for v in row) for row in m.reshape(-1, 9)) + "\n")
    (tmp_path / "a.csv").write_text("\n".join(",".join(f"{v:.7g}" for v in row) for row in deg) + "\n")
    code, out = _run(["identify", "--matrices", str(tmp_path / "m.csv"), "--angles", str(tmp_path / "a.csv")])
    text = " ".join(out.split())
    assert code == 0 and "fits all 400 rows" in text, text
    assert "inferred: the angles are written with 7 significant digits" in text, text
