"""Reading measured matrices: ``.npy``, CSV (9 columns row-major, optional leading timestamp) and
JSON (a list of 3 x 3 lists, or ``{"matrices": [...], "timestamps": [...]}``). Malformed files raise
ValueError naming the line (CSV) or the entry (JSON); NaN entries are kept (the fit reports them)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

__all__ = ["read_matrices"]


def read_matrices(path: str | Path) -> tuple[np.ndarray, np.ndarray | None]:
    """(matrices (n, 3, 3), timestamps (n,) or None) from a file."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"no such file: {str(p)!r}; expected a .npy, .csv or .json file of rotation matrices")
    suffix = p.suffix.lower()
    if suffix == ".npy":
        return _from_array(np.load(p, allow_pickle=False), str(p)), None
    if suffix == ".json":
        return _read_json(p)
    if suffix in (".csv", ".txt"):
        return _read_csv(p)
    raise ValueError(f"{str(p)!r}: unknown file type {suffix!r}; expected .npy, .csv or .json")


def _from_array(a: np.ndarray, where: str) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.shape == (3, 3):
        return a[None]
    if a.ndim == 2 and a.shape[1] == 9:
        return a.reshape(-1, 3, 3)
    if a.ndim == 3 and a.shape[1:] == (3, 3):
        return a
    raise ValueError(f"{where}: array of shape {a.shape}; expected (n, 3, 3), (n, 9) or (3, 3)")


def _read_csv(p: Path) -> tuple[np.ndarray, np.ndarray | None]:
    rows: list[list[float]] = []
    width = None
    with open(p, newline="") as fh:
        for lineno, fields in enumerate(csv.reader(fh), start=1):
            fields = [f.strip() for f in fields if f.strip() != ""]
            if not fields or fields[0].startswith("#"):
                continue
            try:
                values = [float(f) for f in fields]
            except ValueError:
                if lineno == 1:  # a header line
                    continue
                raise ValueError(f"{p}: line {lineno}: not a number in {fields!r}") from None
            if len(values) not in (9, 10):
                raise ValueError(f"{p}: line {lineno}: {len(values)} columns; expected 9 (a row-major matrix) "
                                 "or 10 (a timestamp, then the matrix)")
            if width is not None and len(values) != width:
                raise ValueError(f"{p}: line {lineno}: {len(values)} columns, but the lines before have {width}")
            width = len(values)
            rows.append(values)
    if not rows:
        raise ValueError(f"{p}: no matrices found")
    a = np.array(rows)
    if width == 10:
        return a[:, 1:].reshape(-1, 3, 3), a[:, 0]
    return a.reshape(-1, 3, 3), None


def _read_json(p: Path) -> tuple[np.ndarray, np.ndarray | None]:
    try:
        data = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{p}: line {exc.lineno}: invalid JSON ({exc.msg})") from None
    stamps = None
    if isinstance(data, dict):
        if "matrices" not in data:
            raise ValueError(f"{p}: a JSON object needs a 'matrices' list (and optionally 'timestamps')")
        stamps = data.get("timestamps")
        data = data["matrices"]
    if not isinstance(data, list) or not data:
        raise ValueError(f"{p}: expected a non-empty list of 3 x 3 matrices")
    mats = []
    for i, m in enumerate(data):
        try:
            a = np.array(m, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{p}: matrix {i} is not numeric: {m!r}") from None
        if a.shape not in ((3, 3), (9,)):
            raise ValueError(f"{p}: matrix {i} has shape {a.shape}; expected 3 x 3 (or 9 numbers)")
        mats.append(a.reshape(3, 3))
    ts = None
    if stamps is not None:
        ts = np.asarray(stamps, dtype=float)
        if ts.shape != (len(mats),):
            raise ValueError(f"{p}: {ts.size} timestamps for {len(mats)} matrices")
    return np.array(mats), ts
