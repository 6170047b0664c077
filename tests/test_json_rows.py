"""The rows of ``eulerlab fit --json``: the fast path (numbers formatted by orjson, column by
column) and the careful one (rows not fitted, non-finite numbers, near the lock: the strict-JSON
encoder, row by row) give one strict document in row order."""

from __future__ import annotations

import io
import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

from eulerlab import so3
from eulerlab._json import number_bytes, number_texts, strict_json
from eulerlab.cli import main
from eulerlab.fitting import FitResult
from eulerlab.fitting import fit as run_fit

from ._chunks import chunk_sizes, fit_in_chunks

#: an exact rotation at the ZYX lock: fitted ("ok", not flagged locked), infinite stderr on a1 and a3
AT_LOCK = so3.project(np.array([[0, 0, 1.0], [0, 1, 0], [-1, 0, 0]]))


def _strict(text: str) -> Any:
    def refuse(token: str) -> None:
        raise AssertionError(f"the JSON holds the non-strict token {token}")

    return json.loads(text, parse_constant=refuse)


def _spec_rows(res: FitResult, start: int, lines: np.ndarray | None, stamps: np.ndarray | None,
               scale: float = 1.0) -> list[Any]:
    """Every row as the careful path defines it: the row's dict through :func:`strict_json`."""
    out = []
    for j in range(len(res.status)):
        fitted = bool(np.isfinite(res.residual[j]))
        row: dict[str, Any] = {"row": start + j}
        if lines is not None:
            row["line"] = int(lines[j])
        if stamps is not None:
            row["t"] = float(stamps[j])
        row.update(status=res.status[j], angles=(res.angles[j] * scale).tolist() if fitted else None,
                   stderr=(res.stderr[j] * scale).tolist() if fitted else None,
                   residual=float(res.residual[j]) if fitted else None,
                   locked=bool(res.locked[j]), converged=bool(res.converged[j]))
        if res.locked[j] and res.kappa.size:
            row["identifiable"] = res.identifiable(j, degrees=scale != 1.0)
        out.append(json.loads(json.dumps(strict_json(row), allow_nan=False)))
    return out


@pytest.mark.parametrize("careful_rows, extras, scale", [
    ((), True, 1.0), ((0, 1, 2), True, 1.0), ((700,), False, 1.0), ((1998, 1999), True, 180 / math.pi),
    ((0, 5, 6, 999, 1999), True, 1.0), ((0, 5, 6, 999, 1999), False, 180 / math.pi)],
    ids=["none", "first-three", "middle-plain", "last-two-deg", "scattered", "scattered-plain-deg"])
def test_fast_and_careful_rows_give_the_same_document(careful_rows: tuple[int, ...], extras: bool,
                                                      scale: float) -> None:
    """A block with careful rows at its start, middle and end parses to exactly the rows (same
    keys, same order, same float64 values) that the strict-JSON encoder gives for each row."""
    n = 2000
    m = so3.random_rotations(n, seed=5) + 1e-3 * np.random.default_rng(5).standard_normal((n, 3, 3))
    for i, j in enumerate(careful_rows):
        if i % 3 == 0:
            m[j] = AT_LOCK  # fitted, infinite stderr: null + stderr_nonfinite
        elif i % 3 == 1:
            m[j, 1, 2] = np.nan  # not fitted
        else:
            m[j] = -m[j]  # a reflection: not fitted
    res = run_fit(m, "ZYX")
    lines = np.arange(3, n + 3, dtype=np.int64) if extras else None
    stamps = (0.01 * np.arange(n) + 1e-7).astype(np.float64) if extras else None
    text = res.json_text(40, lines=lines, timestamps=stamps, scale=scale)
    assert "\n" not in text.replace(",\n", ""), "a newline inside a row"
    rows = _strict("[" + text + "]")
    assert rows == _spec_rows(res, 40, lines, stamps, scale)
    assert [_strict(t) for t in res.json_rows(40, lines=lines, timestamps=stamps, scale=scale)] == rows
    fast = text.split(",\n")[next(j for j in range(n) if j not in careful_rows)]
    assert fast.startswith('{"row": ') and ', "status": "ok", "angles": [' in fast, "the fast rows keep the layout"


def test_a_nonfinite_value_in_one_row_of_a_large_fit(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """40,000 rows through ``eulerlab fit --json`` (three chunks): the one row with an infinite
    standard error comes out as null with its ``stderr_nonfinite`` sibling, the rows not fitted
    (the first of a chunk, the very last) as nulls, in their places; every other row is finite."""
    sizes = fit_in_chunks(monkeypatch, 16384)
    n = 40_000
    m = so3.random_rotations(n, seed=8) + 1e-3 * np.random.default_rng(8).standard_normal((n, 3, 3))
    m[20_000] = AT_LOCK
    m[16_384, 0, 0] = np.inf
    m[n - 1, 2, 2] = np.nan
    path, out = tmp_path / "m.npy", tmp_path / "r.json"
    np.save(path, m)
    code = main(["fit", str(path), "--seq", "ZYX", "--table", "none", "--json", str(out)],
                console=Console(file=io.StringIO(), width=200))
    assert code == 1, f"rows 16384 and 39999 are not fitted: expected exit 1, got {code}"
    assert sizes == chunk_sizes(n, 16384), f"expected three chunks of 16,384 rows at most, got chunks of {sizes}"
    doc = _strict(out.read_text())
    rows = doc["rows"]
    assert [r["row"] for r in rows] == list(range(n))
    lock = rows[20_000]
    assert lock["status"] == "ok" and lock["stderr"][0] is None and lock["stderr"][2] is None
    assert lock["stderr_nonfinite"] == {"inf": [[0], [2]]}
    assert math.isfinite(lock["stderr"][1]) and all(math.isfinite(a) for a in lock["angles"])
    for j in (16_384, n - 1):
        assert rows[j]["status"] == "non-finite" and rows[j]["angles"] is None and rows[j]["residual"] is None
        assert not any(key.endswith("_nonfinite") for key in rows[j])
    others = [r for j, r in enumerate(rows) if j not in (16_384, 20_000, n - 1)]
    assert all(r["status"] == "ok" and None not in r["angles"] and None not in r["stderr"]
               and not any(key.endswith("_nonfinite") for key in r) for r in others)
    assert doc["summary"]["read"] == n


def test_number_texts_read_back_as_the_same_numbers() -> None:
    """orjson's texts of finite float64 (all magnitudes, subnormals, -0.0) read back bit for bit;
    integers stay integers; rows of a matrix are joined by the separator."""
    rng = np.random.default_rng(1)
    x = rng.standard_normal(5000) * 10.0 ** rng.integers(-300, 300, 5000)
    x[:6] = [0.0, -0.0, 5e-324, 1.7976931348623157e308, 1e-5, 0.1]
    texts = number_texts(x)
    back = np.array([json.loads(t) for t in texts])
    assert np.array_equal(back.view(np.int64), x.view(np.int64))
    assert number_texts(np.array([0, -7, 2**62])) == ["0", "-7", str(2**62)]
    assert [json.loads(f"[{t}]") for t in number_texts(np.array([[1.5, 2.0], [3.0, -0.25]]))] == [[1.5, 2.0],
                                                                                                 [3.0, -0.25]]
    assert number_texts(np.array([[1.5, 2.0]]), sep=",") == ["1.5,2.0"]
    assert number_texts(np.empty(0)) == [] and number_texts(np.empty((2, 0))) == ["", ""]


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_number_texts_refuse_nonfinite_numbers(bad: float) -> None:
    """orjson would write null without saying why: a non-finite number is refused instead."""
    with pytest.raises(ValueError, match="finite numbers only"):
        number_texts(np.array([[1.0, bad]]))


def test_number_texts_refuse_non_numbers() -> None:
    with pytest.raises(TypeError, match="integer or float"):
        number_texts(np.array([True, False]))


def test_number_bytes_are_the_number_texts_as_bytes() -> None:
    """What ``--json`` writes (bytes, no text decoded per row) is the text of :func:`number_texts`."""
    rng = np.random.default_rng(2)
    for values in (rng.standard_normal(300) * 10.0 ** rng.integers(-30, 30, 300), rng.standard_normal((50, 3)),
                   np.arange(-5, 40), np.empty(0), np.empty((3, 0))):
        for sep in (", ", ","):
            assert number_bytes(values, sep=sep.encode()) == [t.encode() for t in number_texts(values, sep=sep)]
    with pytest.raises(ValueError, match="finite numbers only"):
        number_bytes(np.array([1.0, np.nan]))


@pytest.mark.parametrize("careful_rows", [(), (0,), (3, 4, 99), tuple(range(100))],
                         ids=["none", "first", "scattered", "every-row"])
def test_json_bytes_are_the_spec_rows(careful_rows: tuple[int, ...]) -> None:
    """:meth:`FitResult.json_bytes` (what ``--json`` writes) parses to the rows the strict-JSON
    encoder gives, also when some, or all, rows take the careful path, and with rows that did not
    converge (``json_text`` is these bytes decoded, so they need no comparison of their own)."""
    m = so3.random_rotations(100, seed=6) + 1e-3 * np.random.default_rng(6).standard_normal((100, 3, 3))
    for j in careful_rows:
        m[j] = AT_LOCK if j % 2 else -m[j]
    res = run_fit(m, "ZYX")
    lines, stamps = np.arange(2, 102), 0.5 * np.arange(100)
    for variant in (res, replace(res, converged=np.arange(100) % 3 > 0)):
        data = variant.json_bytes(7, lines=lines, timestamps=stamps)
        assert [_strict(r) for r in data.decode().split(",\n")] == _spec_rows(variant, 7, lines, stamps)
