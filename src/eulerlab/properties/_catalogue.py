"""The property catalogue: what an Euler implementation must satisfy, family by family.

Each sampled property measures one error per input row (``inf`` where the implementation raised
or returned non-finite values on valid input) and fails when an error exceeds its threshold; a
property may also bound the errors it counts from above (``precision`` counts only the rows that
are not already gross ``round-trip`` failures). Fixed-input properties (``robustness``, lock
``continuity`` paths) return their own findings. Thresholds:

* round-trip, convention: 1e-6 (a different rotation, not rounding);
* precision: 4e-15 (about 18 ulps of 1) up to 1e-6;
* range: 4 ulps of pi outside the declared box.

One finding is reported once. A row whose answer is not the input's rotation (above 1e-6, NaN,
or raised) is round-trip's: ``range``, ``deterministic``, ``lock-split`` and ``precision`` do
not count it, ``non-orthogonal`` does not count inputs whose nearest rotation the
implementation already gets wrong, and the fixed properties compare against the
implementation's own answer on the plain input where they can.

Severity: every failing row says what kind of wrong it is (:data:`~.results.SEVERITIES`), from
data on its property (``severity``, refined per row by ``classify``) and, for the fixed
properties, on each failure of their findings:

* *wrong* (the rotation is not the input's): the convention properties, ``round-trip``,
  ``round-trip-angles``; ``orthonormal``, ``non-orthogonal`` and ``input-kinds`` where the error
  is above 1e-6 (or the matrix is a reflection); ``deterministic`` where the second answer is
  not a rotation of the input;
* *imprecise* (the right rotation, off by more than the precision bound): ``precision``,
  ``compose-precision``; ``range`` rows outside by at most 1e-6; ``orthonormal``,
  ``non-orthogonal`` and ``input-kinds`` where the error is at most 1e-6 (float32 storage: 4e-7
  is imprecise, not wrong);
* *non-canonical* (a valid member of the class, but outside the declared ranges or split
  inconsistently): ``range`` (imprecise instead where no failing sample of the row is more than
  1e-6 outside: rounding at the edge of the box, as float32's pi/2 + 4e-8), ``lock-split``,
  ``continuity``, and ``deterministic`` where both answers are rotations of the input;
* *fragile* (bad input accepted or good input refused): any sampled row where the implementation
  raised on its valid input; ``non-finite``, ``non-rotation``, ``no-mutation``, and
  ``input-kinds`` where an input kind is refused.

A row with failures of several kinds takes the first of wrong, fragile, imprecise,
non-canonical (:data:`~.results.WORST_FIRST`), and its counterexample is one of that kind.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .. import _rotations, ambiguity, oracle, so3
from ..conventions import Convention
from ..targets import CallResult, Target, declared_ranges
from ._cases import ANGLE_CASES, MATRIX_CASES, QUATERNION_CASES, Case
from ._results import Severity, is_not_run

__all__ = ["FAMILIES", "NON_ORTHOGONAL_TOL", "PRECISION_TOL", "PROPERTIES", "QUATERNION_PROPERTIES", "ROUND_TRIP_TOL",
           "Probe", "Property", "offered_properties", "split_policy_errors"]

FAMILIES = ("convention", "validity", "round-trip", "range", "uniqueness", "continuity", "robustness", "precision")
ROUND_TRIP_TOL = 1e-6
PRECISION_TOL = 4e-15
RANGE_SLACK = 4 * float(np.spacing(math.pi))
NON_ORTHOGONAL_TOL = 1e-9

#: the functions a property calls: one of the four, or both of a pair (matrices: compose and
#: decompose; quaternions: to_quaternion and from_quaternion)
Needs = Literal["compose", "decompose", "both", "from_quaternion", "to_quaternion", "quaternions"]
_NEEDED: dict[str, tuple[str, ...]] = {
    "compose": ("compose",), "decompose": ("decompose",), "both": ("compose", "decompose"),
    "from_quaternion": ("from_quaternion",), "to_quaternion": ("to_quaternion",),
    "quaternions": ("to_quaternion", "from_quaternion"),
}
#: the function that takes a case's inputs, for a property of either group
_TAKES = {("matrices", "matrix"): "decompose", ("matrices", "angles"): "compose",
          ("quaternions", "quaternion"): "from_quaternion", ("quaternions", "angles"): "to_quaternion"}


def _ref_compose(angles: np.ndarray, conv: Convention) -> np.ndarray:
    with np.errstate(all="ignore"):
        return _rotations.compose(np.where(np.isfinite(angles), angles, 0.0), conv)


def _max_abs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise max |a - b| over the trailing 3 x 3 (inf where a is not finite)."""
    with np.errstate(invalid="ignore"):
        d = np.max(np.abs(a - b), axis=(-2, -1))
    return np.where(np.isfinite(d), d, np.inf)


def _angles_error(angles: np.ndarray, matrices: np.ndarray, conv: Convention) -> np.ndarray:
    """Row-wise max |compose(angles) - matrices| with the reference compose; inf where an angle
    is not finite."""
    return _max_abs(_ref_compose(angles, conv), matrices) + np.where(np.isfinite(angles).all(axis=1), 0.0, np.inf)


#: A call a probe made: ``(direction, case, tag)``.
CallKey = tuple[str, str, str]


class Probe:
    """Calls the target once per (case, direction) and caches the outputs, so that several
    properties can measure the same calls (round trip, precision and range share decompositions).

    It also knows which rows of a case were not run (a call's ``"not run: ..."`` outcome, see
    :func:`~.results.is_not_run`): :meth:`recording` collects the calls a measure made, and
    :meth:`not_run` says which of the case's rows one of them left unrun."""

    def __init__(self, target: Target, inputs: dict[str, np.ndarray]):
        self.target = target
        self.conv = target.conv
        self.inputs = inputs
        self._out: dict[CallKey, CallResult] = {}
        self._in: dict[CallKey, np.ndarray] = {}
        self._rows: dict[CallKey, np.ndarray] = {}
        self._memo: dict[tuple[str, str], np.ndarray] = {}
        self._memo_keys: dict[tuple[str, str], set[CallKey]] = {}
        self._used: set[CallKey] | None = None
        self._skipped: dict[CallKey, np.ndarray] = {}  # the case rows each call did not run, found once

    def call(self, direction: str, case: str) -> CallResult:
        """The target's outputs on the inputs of ``case`` (``"compose"`` or ``"decompose"``), computed once."""
        return self.extra(direction, case, "", lambda: self.inputs[case])

    def extra(self, direction: str, case: str, tag: str, make: Callable[[], np.ndarray],
              rows: np.ndarray | None = None) -> CallResult:
        """The target's outputs on ``make()`` (inputs derived from those of ``case``, named by
        ``tag``), computed once: a property's extra call that its severity can look at again.
        ``rows``: the case's row behind each input row (default: the same rows, in order)."""
        key = (direction, case, tag)
        if key not in self._out:
            x = make()
            self._in[key] = x
            self._rows[key] = np.arange(len(x)) if rows is None else np.asarray(rows, dtype=int)
            self._out[key] = self.target.call(direction, x)
        if self._used is not None:
            self._used.add(key)
        return self._out[key]

    def memo(self, what: str, case: str, compute: Callable[[], np.ndarray]) -> np.ndarray:
        """``compute()`` once per (``what``, ``case``): a quantity several properties derive from
        the same calls (e.g. the round-trip error that range and uniqueness exclude rows by)."""
        key = (what, case)
        if key not in self._memo:
            with self.recording() as used:
                self._memo[key] = compute()
            self._memo_keys[key] = used
        elif self._used is not None:
            self._used |= self._memo_keys[key]
        return self._memo[key]

    @contextlib.contextmanager
    def recording(self) -> Iterator[set[CallKey]]:
        """Collect the calls made (or reused) inside the block, into the set it yields (and into
        an enclosing recording's)."""
        outer, self._used = self._used, set()
        used = self._used
        try:
            yield used
        finally:
            if outer is not None:
                outer |= used
            self._used = outer

    def not_run(self, case: str, keys: Iterable[CallKey] | None = None) -> np.ndarray:
        """(n,) True for the rows of ``case`` that one of the calls ``keys`` (default: every call
        made on ``case``) did not run."""
        mask = np.zeros(len(self.inputs[case]), dtype=bool)
        for key in self._keys(case, keys):
            if key not in self._skipped:  # properties ask again and again: scan a call's errors once
                res = self._out[key]
                flags = res.failed if res.all_ran else np.array([is_not_run(e) for e in res.errors], dtype=bool)
                self._skipped[key] = self._rows[key][flags]
            mask[self._skipped[key]] = True
        return mask

    def not_run_reason(self, case: str, keys: Iterable[CallKey] | None = None) -> str | None:
        """The first "not run: ..." text of the calls ``keys`` on ``case`` (None: every row ran)."""
        for key in self._keys(case, keys):
            res = self._out[key]
            reason = None if res.all_ran else next((e for e in res.errors if is_not_run(e)), None)
            if reason is not None:
                return reason
        return None

    def _keys(self, case: str, keys: Iterable[CallKey] | None) -> list[CallKey]:
        chosen = [k for k in self._out if k[1] == case] if keys is None else list(keys)
        return sorted(k for k in chosen if k in self._out)

    def rerun_row(self, case: str, row: int) -> Probe:
        """A probe on the same inputs whose calls are this one's, except that ``row`` of ``case``
        is run again, in a fresh call per call made (for a property of the whole sample, whose
        row fails only among the others)."""
        fresh = Probe(self.target, self.inputs)
        for key, res in self._out.items():
            where = np.flatnonzero(self._rows[key] == row) if key[1] == case else np.array([], dtype=int)
            values, errors = res.values.copy(), list(res.errors)
            for j in where:
                x = self._in[key][j : j + 1]
                again = self.target.call(key[0], x)
                values[j], errors[j] = again.values[0], again.errors[0]
            fresh._out[key] = CallResult(values, errors, res.seconds)
            fresh._in[key], fresh._rows[key] = self._in[key], self._rows[key]
        return fresh


#: ``(probe, case, errors) -> severities``: one :data:`~.results.Severity` per row (an object array).
Classify = Callable[[Probe, str, np.ndarray], np.ndarray]
#: ``(probe, case, x, out) -> text``: detail for a pass (``x`` and ``out`` None: the whole detail)
#: or a failure (``x`` the counterexample, ``out`` its output: text appended to the detail).
Explain = Callable[[Probe, str, np.ndarray | None, np.ndarray | None], str]


@dataclass(frozen=True)
class Property:
    """One property of the catalogue.

    Attributes:
        name: e.g. ``"round-trip"``; reports add the case: ``round-trip[near-lock]``.
        family: one of :data:`FAMILIES`.
        needs: the implementation functions it calls.
        cases: the cases (names in :data:`MATRIX_CASES`, :data:`ANGLE_CASES` or
            :data:`QUATERNION_CASES`) it runs on.
        kind: whether its cases are ``"matrix"``, ``"angles"`` or ``"quaternion"``.
        measure: ``(probe, case) -> errors`` (one per input row).
        threshold: fail where an error exceeds it.
        description: one line for reports.
        upper: errors above this are not counted (they belong to another property).
        severity: what kind of wrong a failure is (see the module docstring).
        classify: refines ``severity`` per row (e.g. by magnitude, or refusals as fragile).
        population: a property of the whole sample (e.g. one split policy throughout): the
            sweep's worst row is reported as it is, not shrunk on its own.
        explain: adds detail to a pass or a failure.
        extra_calls: target calls per case beyond the one the probe shares (for the time budget).
    """

    name: str
    family: str
    needs: Needs
    cases: tuple[str, ...]
    kind: Literal["matrix", "angles", "quaternion"]
    measure: Callable[[Probe, str], np.ndarray]
    threshold: float
    description: str
    upper: float = math.inf
    severity: Severity = "wrong"
    classify: Classify | None = None
    population: bool = False
    explain: Explain | None = None
    extra_calls: int = 0

    @property
    def group(self) -> Literal["matrices", "quaternions"]:
        """Whose functions it calls: the matrix pair or the quaternion pair. A check runs the
        properties of the groups the target offers a function of (:func:`offered_properties`)."""
        return "quaternions" if "quaternion" in self.needs else "matrices"

    @property
    def direction(self) -> str:
        """The function that takes this property's inputs (its counterexample's call)."""
        return _TAKES[(self.group, self.kind)]

    def applies(self, target: Target) -> str | None:
        """None if the property can run on ``target``, else the reason to skip."""
        missing = [w for w in _NEEDED[self.needs] if target.function(w) is None]
        return f"no {' or '.join(missing)}" if missing else None

    def case_table(self) -> dict[str, Case]:
        """The input cases this property draws from (matrix-, angle- or quaternion-valued)."""
        return {"matrix": MATRIX_CASES, "angles": ANGLE_CASES, "quaternion": QUATERNION_CASES}[self.kind]

    def failing(self, errors: np.ndarray) -> np.ndarray:
        """Rows that fail: error above the threshold (and not above ``upper``); NaN fails."""
        counted = ~(errors > self.upper)
        return counted & ~(errors <= self.threshold)

    def severities(self, probe: Probe, case: str, errors: np.ndarray) -> np.ndarray:
        """(n,) object array: the severity each row would have if it failed."""
        if self.classify is None:
            return np.full(len(errors), self.severity, dtype=object)
        return np.asarray(self.classify(probe, case, errors), dtype=object)


# --- measures ------------------------------------------------------------------------------------

def _compose_error(probe: Probe, case: str) -> np.ndarray:
    res = probe.call("compose", case)
    return _max_abs(res.values, _ref_compose(probe.inputs[case], probe.conv))


def _decompose_round_trip(probe: Probe, case: str) -> np.ndarray:
    return probe.memo("round-trip", case, lambda: _angles_error(probe.call("decompose", case).values,
                                                                probe.inputs[case], probe.conv))


def _right_rotation(probe: Probe, case: str) -> np.ndarray:
    """Rows whose decomposition is the input's rotation (the others are round-trip's findings)."""
    return _decompose_round_trip(probe, case) <= ROUND_TRIP_TOL


def _of_compose(probe: Probe, case: str) -> CallResult:
    """decompose of the target's own compose outputs (identity where compose failed)."""
    def make() -> np.ndarray:
        composed = probe.call("compose", case)
        ok = np.isfinite(composed.values).all(axis=(1, 2))
        return np.where(ok[:, None, None], composed.values, np.eye(3))
    return probe.extra("decompose", case, "of-compose", make)


def _compose_decompose(probe: Probe, case: str) -> np.ndarray:
    composed = probe.call("compose", case)
    ok = np.isfinite(composed.values).all(axis=(1, 2))
    back = _of_compose(probe, case)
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
    return np.where(_right_rotation(probe, case), np.maximum(excess, 0.0), 0.0)


def _reversed(probe: Probe, case: str) -> CallResult:
    """decompose called again on the same inputs, in reversed batch order (outputs un-reversed)."""
    n = len(probe.inputs[case])
    res = probe.extra("decompose", case, "reversed", lambda: probe.inputs[case][::-1].copy(),
                      rows=np.arange(n)[::-1])
    return CallResult(res.values[::-1], res.errors[::-1], res.seconds)


def _determinism(probe: Probe, case: str) -> np.ndarray:
    """Same R -> same angles: called again, in reversed batch order (batched targets). Rows whose
    first answer is not R's rotation (NaN included) are round-trip's, not counted here."""
    first = probe.call("decompose", case).values
    again = _reversed(probe, case).values
    with np.errstate(invalid="ignore"):
        d = np.max(np.abs(ambiguity.wrap(first - again)), axis=1)
    return np.where(_right_rotation(probe, case), np.where(np.isfinite(d), d, np.inf), 0.0)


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
    errs, _ = split_policy_errors(probe.conv, np.where(np.isfinite(out), out, 0.0))
    return np.where(_right_rotation(probe, case), errs, 0.0)  # wrong rotations are round-trip's


def _non_orthogonal(probe: Probe, case: str) -> np.ndarray:
    """Error of the angles of a slightly non-orthogonal R against its nearest rotation, counted
    where the implementation gets that nearest rotation itself right (else: round-trip's; asked
    only for the rows above the threshold)."""
    nearest = so3.project(probe.inputs[case])
    err = _angles_error(probe.call("decompose", case).values, nearest, probe.conv)
    suspect = np.flatnonzero(~(err <= NON_ORTHOGONAL_TOL))
    if suspect.size:
        again = probe.extra("decompose", case, "nearest", lambda: nearest[suspect], rows=suspect)
        wrong_anyway = _angles_error(again.values, nearest[suspect], probe.conv) > ROUND_TRIP_TOL
        err = err.copy()
        err[suspect[wrong_anyway]] = 0.0
    return err


# --- severities ------------------------------------------------------------------------------------

def _refusals(*calls: Callable[[Probe, str], CallResult]) -> Classify:
    """Wrong, except rows where one of ``calls`` raised on valid input: fragile."""
    def classify(probe: Probe, case: str, errors: np.ndarray) -> np.ndarray:
        out = np.full(len(errors), "wrong", dtype=object)
        for call in calls:
            out[call(probe, case).failed] = "fragile"
        return out
    return classify


def _by_magnitude(call: Callable[[Probe, str], CallResult]) -> Classify:
    """Imprecise where the error is at most 1e-6, wrong above; fragile where ``call`` raised."""
    def classify(probe: Probe, case: str, errors: np.ndarray) -> np.ndarray:
        out = np.where(errors <= ROUND_TRIP_TOL, "imprecise", "wrong").astype(object)
        out[call(probe, case).failed] = "fragile"
        return out
    return classify


def _range_severity(probe: Probe, case: str, errors: np.ndarray) -> np.ndarray:
    """Non-canonical; imprecise where no failing row of the sample is more than 1e-6 outside the
    box (rounding at its edge, as float32's pi/2 + 4e-8). Decided for the whole sample: near the
    lock the other triple of the class is outside by as little as rounding is."""
    failing = errors[errors > RANGE_SLACK]
    rounding = failing.size > 0 and float(np.max(failing)) <= ROUND_TRIP_TOL
    return np.full(len(errors), "imprecise" if rounding else "non-canonical", dtype=object)


def _determinism_severity(probe: Probe, case: str, errors: np.ndarray) -> np.ndarray:
    """Non-canonical where the second answer is a rotation of R too, fragile where it raised,
    wrong otherwise."""
    again = _reversed(probe, case)
    right = _angles_error(again.values, probe.inputs[case], probe.conv) <= ROUND_TRIP_TOL
    out = np.where(right, "non-canonical", "wrong").astype(object)
    out[again.failed] = "fragile"
    return out


def _compose_call(probe: Probe, case: str) -> CallResult:
    return probe.call("compose", case)


def _decompose_call(probe: Probe, case: str) -> CallResult:
    return probe.call("decompose", case)


# --- explanations ----------------------------------------------------------------------------------

def _split_rule(probe: Probe, case: str, x: np.ndarray | None, out: np.ndarray | None) -> str:
    values = probe.call("decompose", case).values
    _, rule = split_policy_errors(probe.conv, np.where(np.isfinite(values), values, 0.0))
    return f"split policy: {rule}" if x is None else f"; most samples follow '{rule}', this one does not"


def _ulps(direction: str) -> Explain:
    """On failure: the counterexample's error against the mpmath oracle, in ulps of 1 (float64's
    epsilon) or, from 2^20 of those on, in float32's epsilon (the size float32 arithmetic gives)."""
    def explain(probe: Probe, case: str, x: np.ndarray | None, out: np.ndarray | None) -> str:
        conv = probe.conv
        if x is None or out is None or conv.n_axes != 3 or not np.isfinite(out).all():
            return ""
        if direction == "compose":
            ulps = oracle.matrix_error_ulps(out, oracle.compose_exact(x.tolist(), conv))
            return f"; {_in_eps(ulps)} from the mpmath oracle"
        exact = [float(v) for v in oracle.decompose_exact(x, conv)]
        ulps = oracle.matrix_error_ulps(_rotations.compose(out, conv), oracle.compose_exact(exact, conv))
        return f"; the decomposed rotation is {_in_eps(ulps)} from the exact one"
    return explain


def _in_eps(ulps: float) -> str:
    """``"6.8 ulps of 1"``, or ``"0.37 float32 eps (2^-23)"`` for float32-sized errors (2^29 ulps of 1
    make one float32 epsilon)."""
    if ulps < 2.0**20:
        return f"{ulps:.1f} ulps of 1"
    return f"{ulps / 2.0**29:.2g} float32 eps (2^-23)"


# --- quaternion measures -----------------------------------------------------------------------------
# The inputs are (x, y, z, w) quaternions (Target.from_quaternion gives them in the target's layout);
# the rotation each stands for is that of q / |q| (eulerlab's quaternion_to_matrix).

def _rotation_of(q: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotations of (n, 4) quaternions; NaN rows where a quaternion is zero or not finite."""
    with np.errstate(all="ignore"):
        norm = np.linalg.norm(q, axis=1)
    ok = np.isfinite(q).all(axis=1) & (norm > 0)
    out: np.ndarray = _rotations.quaternion_to_matrix(np.where(ok[:, None], q, [0.0, 0.0, 0.0, 1.0]))
    return np.where(ok[:, None, None], out, np.nan)


def _q_rotation(probe: Probe, case: str) -> np.ndarray:
    """The rotations of the case's quaternions, computed once per case."""
    return probe.memo("quaternion-rotation", case, lambda: _rotation_of(probe.inputs[case]))


def _q_round_trip(probe: Probe, case: str) -> np.ndarray:
    """max |compose(from_quaternion(q)) - R(q)|, inf where the answer is not finite."""
    return probe.memo("quaternion-round-trip", case, lambda: _angles_error(
        probe.call("from_quaternion", case).values, _q_rotation(probe, case), probe.conv))


def _q_right(probe: Probe, case: str) -> np.ndarray:
    return _q_round_trip(probe, case) <= ROUND_TRIP_TOL


def _q_range_excess(probe: Probe, case: str) -> np.ndarray:
    out = probe.call("from_quaternion", case).values
    excess = np.zeros(out.shape[0])
    for k, (lo, hi) in enumerate(declared_ranges(probe.target)):
        with np.errstate(invalid="ignore"):
            excess = np.maximum(excess, np.maximum(lo - out[:, k], out[:, k] - hi))
    return np.where(_q_right(probe, case), np.maximum(excess, 0.0), 0.0)


def _negated(probe: Probe, case: str) -> CallResult:
    return probe.extra("from_quaternion", case, "negated", lambda: -probe.inputs[case])


def _q_sign(probe: Probe, case: str) -> np.ndarray:
    """q and -q are one rotation: the rotation error of -q's answer against q's rotation; 0 where
    q's own answer is wrong (round-trip's). Other angles of that rotation are right (a note): the
    two signs reach a formula through different roundings, which near the lock move the angles."""
    rotation = _angles_error(_negated(probe, case).values, _q_rotation(probe, case), probe.conv)
    return np.where(_q_right(probe, case), rotation, 0.0)


def _sign_note(probe: Probe, case: str, x: np.ndarray | None, out: np.ndarray | None) -> str:
    if x is not None:
        return ""
    first, again = probe.call("from_quaternion", case).values, _negated(probe, case).values
    with np.errstate(invalid="ignore"):
        d = np.max(np.abs(ambiguity.wrap(first - again)), axis=1)
    d = d[_q_right(probe, case) & np.isfinite(d)]
    worst = float(np.max(d)) if d.size else 0.0
    return f"note: q and -q give angles up to {worst:.3g} apart (the same rotation)" if worst > 1e-9 else ""


def _q_norm(probe: Probe, case: str) -> np.ndarray:
    """The rotation error against q / |q|; 0 where the call raised (refusing a quaternion that is not
    unit is a policy, stated in the detail: answering NaN or a wrong rotation is not)."""
    res = probe.call("from_quaternion", case)
    return np.where(res.failed, 0.0, _q_round_trip(probe, case))


def _norm_policy(probe: Probe, case: str, x: np.ndarray | None, out: np.ndarray | None) -> str:
    res = probe.call("from_quaternion", case)
    refused, n = int(res.failed.sum()), len(res.errors)
    norms = np.linalg.norm(probe.inputs[case], axis=1)
    spread = f"norms {float(np.min(norms)):.9g} to {float(np.max(norms)):.9g}"
    policy = ("policy: normalises them" if not refused else
              "policy: refuses them" if refused == n else f"policy: refuses {refused} of {n}, normalises the others")
    return f"{policy} ({spread})" if x is None else f"; {policy}"


def _to_q(probe: Probe, case: str) -> CallResult:
    return probe.call("to_quaternion", case)


def _to_q_error(probe: Probe, case: str) -> np.ndarray:
    """max |R(to_quaternion(a)) - compose(a)| (either sign is right), inf where not finite or zero."""
    q = _to_q(probe, case).values
    return _max_abs(_rotation_of(q), _ref_compose(probe.inputs[case], probe.conv))


def _to_q_unit(probe: Probe, case: str) -> np.ndarray:
    """| |to_quaternion(a)| - 1 |, inf where not finite."""
    with np.errstate(invalid="ignore"):
        dev = np.abs(np.linalg.norm(_to_q(probe, case).values, axis=1) - 1.0)
    return np.where(np.isfinite(dev), dev, np.inf)


def _q_of_to_q(probe: Probe, case: str) -> CallResult:
    """from_quaternion of the target's own to_quaternion outputs (the identity where it failed)."""
    def make() -> np.ndarray:
        q = _to_q(probe, case).values
        ok = np.isfinite(q).all(axis=1) & (np.abs(q).max(axis=1) > 0)
        return np.where(ok[:, None], q, [0.0, 0.0, 0.0, 1.0])
    return probe.extra("from_quaternion", case, "of-to-quaternion", make)


def _angles_via_q(probe: Probe, case: str) -> np.ndarray:
    """from_quaternion(to_quaternion(a)) compared with a as rotations; inf where either failed."""
    q = _to_q(probe, case).values
    ok = np.isfinite(q).all(axis=1)
    back = _q_of_to_q(probe, case)
    err = _max_abs(_ref_compose(back.values, probe.conv), _ref_compose(probe.inputs[case], probe.conv))
    return np.where(ok & np.isfinite(back.values).all(axis=1), err, np.inf)


def _to_q_of_angles(probe: Probe, case: str) -> CallResult:
    """to_quaternion of the target's own from_quaternion answers (zeros where it failed)."""
    def make() -> np.ndarray:
        a = probe.call("from_quaternion", case).values
        return np.where(np.isfinite(a).all(axis=1)[:, None], a, 0.0)
    return probe.extra("to_quaternion", case, "of-from-quaternion", make)


def _q_via_angles(probe: Probe, case: str) -> np.ndarray:
    """to_quaternion(from_quaternion(q)) against q, up to sign (both unit: q's cases are); inf where
    either failed."""
    q = probe.inputs[case]
    first = probe.call("from_quaternion", case).values
    back = _to_q_of_angles(probe, case).values
    with np.errstate(invalid="ignore"):
        err = np.minimum(np.max(np.abs(back - q), axis=1), np.max(np.abs(back + q), axis=1))
    ok = np.isfinite(first).all(axis=1) & np.isfinite(err)
    return np.where(ok, err, np.inf)


def _from_q_call(probe: Probe, case: str) -> CallResult:
    return probe.call("from_quaternion", case)


# --- the catalogue -------------------------------------------------------------------------------

_M_ROUND = ("haar", "family", "exact-lock", "near-lock", "near-lock-noise", "boundary")
_Q_ROUND = ("haar", "family", "exact-lock", "near-lock", "boundary")
_A_ROUND = ("random", "lock", "near-lock", "boundary")

#: The quaternion group: run on targets with from_quaternion or to_quaternion.
QUATERNION_PROPERTIES: tuple[Property, ...] = (
    Property("quaternion-convention", "convention", "from_quaternion", ("haar", "family"), "quaternion",
             _q_round_trip, ROUND_TRIP_TOL,
             "from_quaternion(q) gives angles of the declared sequence, reading the declared layout",
             classify=_refusals(_from_q_call)),
    Property("quaternion-round-trip", "round-trip", "from_quaternion", _Q_ROUND, "quaternion", _q_round_trip,
             ROUND_TRIP_TOL, "compose(from_quaternion(q)) is the rotation of q, to 1e-6",
             classify=_refusals(_from_q_call)),
    Property("quaternion-range", "range", "from_quaternion", _Q_ROUND, "quaternion", _q_range_excess, RANGE_SLACK,
             "from_quaternion's angles lie in the declared ranges (default: the canonical box)",
             severity="non-canonical", classify=_range_severity),
    Property("quaternion-sign", "uniqueness", "from_quaternion", ("haar", "family", "exact-lock", "near-lock"),
             "quaternion",
             _q_sign, ROUND_TRIP_TOL, "q and -q (one rotation) give angles of that rotation",
             classify=_refusals(_negated), explain=_sign_note, extra_calls=1),
    Property("quaternion-norm", "robustness", "from_quaternion", ("drifted", "float32", "scaled"), "quaternion",
             _q_norm, ROUND_TRIP_TOL, "a quaternion that is not quite unit (drift, float32) or not unit at all "
             "gives the angles of q / |q| or a ValueError, never NaN or another rotation", explain=_norm_policy),
    Property("quaternion-precision", "precision", "from_quaternion", _Q_ROUND, "quaternion", _q_round_trip,
             PRECISION_TOL, "from_quaternion's round-trip error within 4e-15 (counted where it is below 1e-6)",
             ROUND_TRIP_TOL, severity="imprecise"),
    Property("to-quaternion-convention", "convention", "to_quaternion", ("random",), "angles", _to_q_error,
             ROUND_TRIP_TOL, "to_quaternion(a) is the rotation of the declared sequence, written in the declared "
             "layout (either sign)", classify=_refusals(_to_q)),
    Property("to-quaternion-unit", "validity", "to_quaternion", _A_ROUND, "angles", _to_q_unit, 1e-9,
             "to_quaternion(a) has norm 1 (to 1e-9)", classify=_by_magnitude(_to_q)),
    Property("quaternion-round-trip-angles", "round-trip", "quaternions", _A_ROUND, "angles", _angles_via_q,
             ROUND_TRIP_TOL, "from_quaternion(to_quaternion(a)) is in the class of a (compared as rotations)",
             classify=_refusals(_to_q, _q_of_to_q), extra_calls=1),
    Property("to-quaternion-round-trip", "round-trip", "quaternions", ("haar", "family", "exact-lock", "near-lock"),
             "quaternion",
             _q_via_angles, ROUND_TRIP_TOL, "to_quaternion(from_quaternion(q)) is q or -q, to 1e-6",
             classify=_refusals(_from_q_call, _to_q_of_angles), extra_calls=1),
    Property("to-quaternion-precision", "precision", "to_quaternion", _A_ROUND, "angles", _to_q_error, PRECISION_TOL,
             "to_quaternion within 4e-15 of the exact rotation (counted where below 1e-6)", ROUND_TRIP_TOL,
             severity="imprecise"),
)

PROPERTIES: tuple[Property, ...] = (
    Property("compose-convention", "convention", "compose", ("random",), "angles", _compose_error,
             ROUND_TRIP_TOL, "compose(a) is the rotation of the declared sequence (else: name the one it is)",
             classify=_refusals(_compose_call)),
    Property("decompose-convention", "convention", "decompose", ("haar", "family"), "matrix",
             _decompose_round_trip, ROUND_TRIP_TOL,
             "decompose(R) gives angles of the declared sequence (else: name the one it gives)",
             classify=_refusals(_decompose_call)),
    Property("orthonormal", "validity", "compose", _A_ROUND, "angles", _orthonormality, 1e-9,
             "compose(a) is orthonormal with det +1", classify=_by_magnitude(_compose_call)),
    Property("round-trip", "round-trip", "decompose", _M_ROUND, "matrix", _decompose_round_trip,
             ROUND_TRIP_TOL, "compose(decompose(R)) == R (reference compose), to 1e-6",
             classify=_refusals(_decompose_call)),
    Property("round-trip-angles", "round-trip", "both", _A_ROUND, "angles", _compose_decompose,
             ROUND_TRIP_TOL, "decompose(compose(a)) is in the class of a (compared as rotations)",
             classify=_refusals(_compose_call, _of_compose), extra_calls=1),
    Property("range", "range", "decompose", _M_ROUND, "matrix", _range_excess, RANGE_SLACK,
             "outputs lie in the declared ranges (default: the canonical box)", severity="non-canonical",
             classify=_range_severity),
    Property("deterministic", "uniqueness", "decompose", ("haar", "family", "exact-lock", "near-lock"), "matrix",
             _determinism, 1e-9, "decompose is a function of R only (same R, same angles, any batch order)",
             classify=_determinism_severity, extra_calls=1),
    Property("lock-split", "uniqueness", "decompose", ("exact-lock",), "matrix", _split_policy, 0.5,
             "at the exact lock one split policy is applied consistently", severity="non-canonical",
             population=True, explain=_split_rule),
    Property("non-orthogonal", "robustness", "decompose", ("non-orthogonal",), "matrix", _non_orthogonal,
             NON_ORTHOGONAL_TOL, "1e-12 non-orthogonality gives finite angles of the nearest rotation",
             classify=_by_magnitude(_decompose_call), extra_calls=1),
    Property("precision", "precision", "decompose", _M_ROUND, "matrix", _decompose_round_trip,
             PRECISION_TOL, "round-trip error within 4e-15 (counted where it is below 1e-6)", ROUND_TRIP_TOL,
             severity="imprecise", explain=_ulps("decompose")),
    Property("compose-precision", "precision", "compose", _A_ROUND, "angles", _compose_error, PRECISION_TOL,
             "compose within 4e-15 of the exact rotation (counted where below 1e-6)", ROUND_TRIP_TOL,
             severity="imprecise", explain=_ulps("compose")),
    *QUATERNION_PROPERTIES,
)


def offered_properties(target: Target) -> tuple[Property, ...]:
    """The properties of the groups ``target`` offers a function of: the matrix properties where it
    has compose or decompose, the quaternion ones where it has from_quaternion or to_quaternion (a
    matrix-only target's report is as before; within a group a missing function skips)."""
    groups = {"matrices": target.offers_matrices, "quaternions": target.offers_quaternions}
    return tuple(p for p in PROPERTIES if groups[p.group])
