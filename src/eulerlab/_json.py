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
from typing import Any

import numpy as np

__all__ = ["NONFINITE_SUFFIX", "dumps", "strict_json"]

NONFINITE_SUFFIX = "_nonfinite"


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


def strict_json(data: Any) -> Any:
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
    return wrapped["value"]


def dumps(data: Any, *, indent: int | None = 1) -> str:
    """``data`` as strict JSON text (:func:`strict_json`, never ``NaN`` / ``Infinity``), newline-terminated."""
    return json.dumps(strict_json(data), indent=indent, allow_nan=False) + "\n"
