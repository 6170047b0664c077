"""Strict JSON: the one encoding of eulerlab's results (reports, fits, identifications).

:func:`strict_json` and :func:`dumps` never write the ``NaN`` / ``Infinity``
tokens, which strict parsers reject. A non-finite number becomes ``null`` and a sibling field
``<key>_nonfinite`` says what it was:

- a number: ``{"max_error": null, "max_error_nonfinite": "inf"}`` (one of ``"nan"``, ``"inf"``,
  ``"-inf"``);
- an array (nested lists): the non-finite entries become ``null`` and the sibling maps each kind to
  the index paths of those entries, ``{"error": [0.1, null, null], "error_nonfinite": {"inf": [[1]],
  "nan": [[2]]}}``; an index path is the list of indices from the array down to the entry (``[i, j]``
  for a matrix entry).

A ``null`` without a ``_nonfinite`` sibling is a plain ``None`` ("not measured", "not applicable").
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeAlias

import numpy as np
import orjson
from numpy.typing import ArrayLike

__all__ = ["NONFINITE_SUFFIX", "JsonObject", "JsonValue", "dumps", "number_bytes", "number_texts", "strict_json",
           "strict_object"]

NONFINITE_SUFFIX = "_nonfinite"

#: what :func:`strict_json` gives: plain data ``json.dumps(..., allow_nan=False)`` accepts
JsonValue: TypeAlias = "dict[str, JsonValue] | list[JsonValue] | str | int | float | bool | None"
#: a JSON object (the form of every document eulerlab writes)
JsonObject: TypeAlias = dict[str, JsonValue]


def _kind(x: float) -> str:
    return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")


def _plain(x: Any) -> Any:
    """numpy arrays and scalars as Python lists and numbers, tuples as lists, keys as strings."""
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, Path):
        return str(x)
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_plain(v) for v in x]
    return x


def _array(x: list[Any], where: list[int], found: dict[str, list[list[int]]]) -> list[Any]:
    """``x`` with its non-finite numbers (at any depth of nested lists) replaced by None, their
    index paths collected in ``found``; dicts inside are made strict on their own."""
    out: list[Any] = []
    for i, v in enumerate(x):
        if isinstance(v, float) and not math.isfinite(v):
            found.setdefault(_kind(v), []).append([*where, i])
            out.append(None)
        elif isinstance(v, list):
            out.append(_array(v, [*where, i], found))
        elif isinstance(v, dict):
            out.append(_object(v))
        else:
            out.append(v)
    return out


def _object(x: dict[str, Any]) -> dict[str, Any]:
    """``x`` with each non-finite value (a number, or entries of an array) made None and the
    sibling ``<key>_nonfinite`` placed right after it."""
    out: dict[str, Any] = {}
    for k, v in x.items():
        if k in out:  # the sibling of an earlier key, already checked against this value
            continue
        reason: Any = None
        if isinstance(v, float) and not math.isfinite(v):
            out[k], reason = None, _kind(v)
        elif isinstance(v, list):
            found: dict[str, list[list[int]]] = {}
            out[k] = _array(v, [], found)
            reason = found or None
        elif isinstance(v, dict):
            out[k] = _object(v)
        else:
            out[k] = v
        if reason is not None:
            sibling = k + NONFINITE_SUFFIX
            if sibling in x and x[sibling] != reason:
                raise ValueError(f"cannot write {k!r} as strict JSON: the field {sibling!r} that would say what its "
                                 f"non-finite values were already holds {x[sibling]!r}")
            out[sibling] = reason
    return out


def strict_json(data: object) -> JsonValue:
    """``data`` as plain Python that ``json.dumps(..., allow_nan=False)`` accepts: numpy arrays and
    scalars become lists and numbers, tuples lists, paths strings, and every non-finite number
    ``None`` with a sibling ``<key>_nonfinite`` field saying what it was (see the module docstring).
    Applying it twice changes nothing.

    Raises:
        ValueError: for a non-finite number outside any object (nowhere to say what it was).
    """
    plain = _plain(data)
    if isinstance(plain, dict):
        return _object(plain)
    wrapped = _object({"value": plain})
    if "value" + NONFINITE_SUFFIX in wrapped:
        raise ValueError(f"cannot write {plain!r} as strict JSON: a non-finite number outside an object has no "
                         "field to say what it was; put it under a key")
    value: JsonValue = wrapped["value"]
    return value


def strict_object(data: Mapping[str, object]) -> JsonObject:
    """:func:`strict_json` of a mapping: a JSON object (the form of every document eulerlab writes)."""
    out = strict_json(data)
    if not isinstance(out, dict):  # strict_json keeps a mapping a mapping
        raise TypeError(f"expected a mapping, got {type(data).__name__}")
    return out


def dumps(data: object, *, indent: int | None = 1) -> str:
    """``data`` as strict JSON text (:func:`strict_json`, never ``NaN`` / ``Infinity``), newline-terminated."""
    return json.dumps(strict_json(data), indent=indent, allow_nan=False) + "\n"


def number_texts(values: ArrayLike, *, sep: str = ", ") -> list[str]:
    """The JSON text of each row of a numeric array, all rows at once (``orjson`` formats the whole
    array in C; no Python code runs per number): for (n,) values, n number texts; for (n, k), n texts
    of the row's ``k`` numbers joined by ``sep`` (the inside of the row's array, without brackets).
    Integers stay integers (``7``); floats are the shortest text that reads back as the same float64
    (``0.1``, ``1e-05`` may come out as ``0.00001``); other real dtypes are formatted as float64.

    Strict JSON has no NaN / Infinity and orjson would write ``null`` silently, so a non-finite
    value is refused: format such rows with :func:`strict_json` (which says what each one was).

    Raises:
        ValueError: a non-finite value, or an array that is not 1- or 2-dimensional.
        TypeError: a non-numeric dtype (booleans included).
    """
    return [t.decode() for t in number_bytes(values, sep=sep.encode())]


def number_bytes(values: ArrayLike, *, sep: bytes = b", ") -> list[bytes]:
    """:func:`number_texts` as bytes (the numbers are ASCII; ``sep`` as given), what a binary file
    takes as it is (``eulerlab fit --json`` writes these: no text is decoded or encoded per row).

    Raises:
        ValueError: a non-finite value, or an array that is not 1- or 2-dimensional.
        TypeError: a non-numeric dtype (booleans included).
    """
    a = np.asarray(values)
    if a.dtype.kind in "iu":
        a = np.ascontiguousarray(a, dtype=np.int64)
    elif a.dtype.kind == "f":
        a = np.ascontiguousarray(a, dtype=np.float64)
        if not np.isfinite(a).all():
            raise ValueError("number_texts takes finite numbers only (strict JSON has no NaN or Infinity): format "
                             "rows with non-finite values through strict_json")
    else:
        raise TypeError(f"number_texts takes integer or float arrays, got dtype {a.dtype}")
    if a.ndim not in (1, 2):
        raise ValueError(f"number_texts takes a 1- or 2-dimensional array, got shape {a.shape}")
    if len(a) == 0:
        return []
    if a.ndim == 2 and a.shape[1] == 0:
        return [b""] * len(a)
    text = orjson.dumps(a, option=orjson.OPT_SERIALIZE_NUMPY)
    if a.ndim == 1:
        return text[1:-1].split(b",")
    if sep != b",":
        text = text.replace(b",", sep)  # a number's text holds no comma
    return text[2:-2].split(b"]" + sep + b"[")
