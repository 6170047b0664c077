"""The property catalogue: what an Euler implementation must satisfy, family by family.

Each sampled property measures one error per input row (``inf`` where the implementation raised
or returned non-finite values on valid input) and fails when an error exceeds its threshold; a
property may also bound the errors it counts from above (``precision`` counts only the rows that
are not already gross ``round-trip`` failures). Fixed-input properties (``robustness``, lock
``continuity`` paths) return their own findings. Thresholds:

* round-trip, convention: 1e-6 (a different rotation, not rounding);
* precision: 4e-15 (about 18 ulps of 1) up to 1e-6;
* range: 4 ulps of pi outside the declared box.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from .. import ambiguity, rotations, so3
from ..conventions import Convention
from .cases import ANGLE_CASES, MATRIX_CASES
from .target import CallResult, Target, declared_ranges

__all__ = ["FAMILIES", "PROPERTIES", "Probe", "Property", "ROUND_TRIP_TOL", "PRECISION_TOL"]

FAMILIES = ("convention", "validity", "round-trip", "range", "uniqueness", "continuity", "robustness", "precision")
ROUND_TRIP_TOL = 1e-6
PRECISION_TOL = 4e-15
RANGE_SLACK = 4 * float(np.spacing(math.pi))

Needs = Literal["compose", "decompose", "both"]


def _ref_compose(angles: np.ndarray, conv: Convention) -> np.ndarray:
    with np.errstate(all="ignore"):
        return rotations.compose(np.where(np.isfinite(angles), angles, 0.0), conv)


def _max_abs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise max |a - b| over the trailing 3 x 3 (inf where a is not finite)."""
    with np.errstate(invalid="ignore"):
        d = np.max(np.abs(a - b), axis=(-2, -1))
    return np.where(np.isfinite(d), d, np.inf)


class Probe:
    """Calls the target once per (case, direction) and caches the outputs, so that several
    properties can measure the same calls (round trip, precision and range share decompositions)."""

    def __init__(self, target: Target, inputs: dict[str, np.ndarray]):
        self.target = target
        self.conv = target.conv
        self.inputs = inputs
        self._out: dict[tuple[str, str], CallResult] = {}

    def call(self, direction: str, case: str) -> CallResult:
        """The target's outputs on the inputs of ``case`` (``"compose"`` or ``"decompose"``), computed once."""
        key = (direction, case)
        if key not in self._out:
            x = self.inputs[case]
            self._out[key] = self.target.decompose(x) if direction == "decompose" else self.target.compose(x)
        return self._out[key]


@dataclass(frozen=True)
class Property:
    """One property of the catalogue.

    Attributes:
        name: e.g. ``"round-trip"``; reports add the case: ``round-trip[near-lock]``.
        family: one of :data:`FAMILIES`.
        needs: the implementation functions it calls.
        cases: the cases (names in :data:`MATRIX_CASES` or :data:`ANGLE_CASES`) it runs on.
        kind: whether its cases are ``"matrix"`` or ``"angles"``.
        measure: ``(probe, case) -> errors`` (one per input row).
        threshold: fail where an error exceeds it.
        upper: errors above this are not counted (they belong to another property).
        description: one line for reports.
    """

    name: str
    family: str
    needs: Needs
    cases: tuple[str, ...]
    kind: Literal["matrix", "angles"]
    measure: Callable[[Probe, str], np.ndarray]
    threshold: float
    description: str
    upper: float = math.inf

    def applies(self, target: Target) -> str | None:
        """None if the property can run on ``target``, else the reason to skip."""
        have = {"compose": target.compose_fn is not None, "decompose": target.decompose_fn is not None}
        wanted = ["compose", "decompose"] if self.needs == "both" else [self.needs]
        missing = [w for w in wanted if not have[w]]
        return f"no {' or '.join(missing)}" if missing else None

    def case_table(self) -> dict[str, Any]:
        """The input cases this property draws from (matrix- or angle-valued)."""
        return MATRIX_CASES if self.kind == "matrix" else ANGLE_CASES

    def failing(self, errors: np.ndarray) -> np.ndarray:
        """Rows that fail: error above the threshold (and not above ``upper``); NaN fails."""
        counted = ~(errors > self.upper)
        return counted & ~(errors <= self.threshold)


# --- measures ------------------------------------------------------------------------------------

def _compose_error(probe: Probe, case: str) -> np.ndarray:
    res = probe.call("compose", case)
    return _max_abs(res.values, _ref_compose(probe.inputs[case], probe.conv))


def _decompose_round_trip(probe: Probe, case: str) -> np.ndarray:
    res = probe.call("decompose", case)
    return _max_abs(_ref_compose(res.values, probe.conv), probe.inputs[case]) + np.where(
        np.isfinite(res.values).all(axis=1), 0.0, np.inf)


def _compose_decompose(probe: Probe, case: str) -> np.ndarray:
    composed = probe.call("compose", case)
    ok = np.isfinite(composed.values).all(axis=(1, 2))
    m = np.where(ok[:, None, None], composed.values, np.eye(3))
    back = probe.target.decompose(m)
    err = _max_abs(_ref_compose(back.values, probe.conv), _ref_compose(probe.inputs[case], probe.conv))
    return np.where(ok & np.isfinite(back.values).all(axis=1), err, np.inf)


def _orthonormality(probe: Probe, case: str) -> np.ndarray:
    m = probe.call("compose", case).values
    with np.errstate(invalid="ignore"):
        dev = _max_abs(m @ np.swapaxes(m, -1, -2), np.eye(3))
        det = np.linalg.det(np.where(np.isfinite(m), m, 0.0))
    return np.where(det > 0, dev, np.inf)


def _range_excess(probe: Probe, case: str) -> np.ndarray:
    out = probe.call("decompose", case).values
    excess = np.zeros(out.shape[0])
    for k, (lo, hi) in enumerate(declared_ranges(probe.target)):
        with np.errstate(invalid="ignore"):
            excess = np.maximum(excess, np.maximum(lo - out[:, k], out[:, k] - hi))
    return np.where(np.isfinite(out).all(axis=1), np.maximum(excess, 0.0), 0.0)  # NaN: round-trip's


def _determinism(probe: Probe, case: str) -> np.ndarray:
    """Same R -> same angles: called again, in reversed batch order (batched targets)."""
    first = probe.call("decompose", case).values
    x = probe.inputs[case]
    again = probe.target.decompose(x[::-1].copy()).values[::-1]
    with np.errstate(invalid="ignore"):
        d = np.max(np.abs(ambiguity.wrap(first - again)), axis=1)
    both_nan = np.isnan(first).all(axis=1) & np.isnan(again).all(axis=1)
    return np.where(both_nan, 0.0, np.where(np.isfinite(d), d, np.inf))


def split_policy_errors(conv: Convention, angles: np.ndarray) -> tuple[np.ndarray, str]:
    """At exact locks: 0 for rows that follow the majority split policy, 1 for the others."""
    tol = 1e-12
    rules = {
        "third angle 0": np.abs(angles[:, 2]) <= tol,
        "first angle 0": np.abs(angles[:, 0]) <= tol,
        "equal split": np.abs(np.abs(angles[:, 0]) - np.abs(angles[:, 2])) <= tol,
    }
    best = max(rules, key=lambda k: int(rules[k].sum()))
    return np.where(rules[best], 0.0, 1.0), best


def _split_policy(probe: Probe, case: str) -> np.ndarray:
    out = probe.call("decompose", case).values
    good = _decompose_round_trip(probe, case) <= ROUND_TRIP_TOL  # wrong rotations are round-trip's
    errs, _ = split_policy_errors(probe.conv, np.where(np.isfinite(out), out, 0.0))
    return np.where(good, errs, 0.0)


def _non_orthogonal(probe: Probe, case: str) -> np.ndarray:
    res = probe.call("decompose", case)
    return _max_abs(_ref_compose(res.values, probe.conv), so3.project(probe.inputs[case]))


# --- the catalogue -------------------------------------------------------------------------------

_M_ROUND = ("haar", "family", "exact-lock", "near-lock", "near-lock-noise", "boundary")
_A_ROUND = ("random", "lock", "near-lock", "boundary")

PROPERTIES: tuple[Property, ...] = (
    Property("compose-convention", "convention", "compose", ("random",), "angles", _compose_error,
             ROUND_TRIP_TOL, "compose(a) is the rotation of the declared sequence (else: name the one it is)"),
    Property("decompose-convention", "convention", "decompose", ("haar", "family"), "matrix",
             _decompose_round_trip, ROUND_TRIP_TOL,
             "decompose(R) gives angles of the declared sequence (else: name the one it gives)"),
    Property("orthonormal", "validity", "compose", _A_ROUND, "angles", _orthonormality, 1e-9,
             "compose(a) is orthonormal with det +1"),
    Property("round-trip", "round-trip", "decompose", _M_ROUND, "matrix", _decompose_round_trip,
             ROUND_TRIP_TOL, "compose(decompose(R)) == R (reference compose), to 1e-6"),
    Property("round-trip-angles", "round-trip", "both", _A_ROUND, "angles", _compose_decompose,
             ROUND_TRIP_TOL, "decompose(compose(a)) is in the class of a (compared as rotations)"),
    Property("range", "range", "decompose", _M_ROUND, "matrix", _range_excess, RANGE_SLACK,
             "outputs lie in the declared ranges (default: the canonical box)"),
    Property("deterministic", "uniqueness", "decompose", ("haar", "family", "exact-lock", "near-lock"), "matrix",
             _determinism, 1e-9, "decompose is a function of R only (same R, same angles, any batch order)"),
    Property("lock-split", "uniqueness", "decompose", ("exact-lock",), "matrix", _split_policy, 0.5,
             "at the exact lock one split policy is applied consistently"),
    Property("non-orthogonal", "robustness", "decompose", ("non-orthogonal",), "matrix", _non_orthogonal,
             1e-9, "1e-12 non-orthogonality gives finite angles of the nearest rotation"),
    Property("precision", "precision", "decompose", _M_ROUND, "matrix", _decompose_round_trip,
             PRECISION_TOL, "round-trip error within 4e-15 (counted where it is below 1e-6)", ROUND_TRIP_TOL),
    Property("compose-precision", "precision", "compose", _A_ROUND, "angles", _compose_error, PRECISION_TOL,
             "compose within 4e-15 of the exact rotation (counted where below 1e-6)", ROUND_TRIP_TOL),
)
