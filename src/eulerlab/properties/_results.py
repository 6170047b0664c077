"""Results of a check: one :class:`PropertyResult` per property, case and convention, the
:class:`RootCause` objects that explain many failures at once, and the severities of failures."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args

import numpy as np

from .._json import JsonObject, strict_object
from ..io import write_json

__all__ = ["EXIT_INCOMPLETE", "MARGINAL", "NOT_RUN", "SEVERITIES", "SEVERITY_MEANINGS", "WORST_FIRST", "CheckReport",
           "PropertyResult", "RootCause", "hexify", "is_not_run", "parse_severities"]

#: ``not-run``: every row of the property was left unrun (its worker kept dying or hanging): neither
#: a pass nor a failure.
Status = Literal["pass", "fail", "skip", "not-run"]
#: What became of a failure's counterexample when it was run once more, in a fresh call:
#: ``confirmed`` (it failed again, with the same kind of failure), ``not reproduced`` (the re-run
#: passed or failed otherwise: flaky; the counterexample is not reported as one), ``not re-run``
#: (the re-run was not run: the target no longer answers).
Confirmation = Literal["confirmed", "not reproduced", "not re-run"]

#: The start of every "this row was not run" outcome the engine and the worker write.
NOT_RUN = "not run:"
#: The exit status of a check that found no failure but left rows unrun: not a pass.
EXIT_INCOMPLETE = 3
Severity = Literal["wrong", "imprecise", "non-canonical", "fragile"]

#: The kinds of failure, in the order reports count them (see :mod:`eulerlab.properties._catalogue`):
#: *wrong*: the rotation is not the input's; *imprecise*: the right rotation, but off by more than
#: the precision bound; *non-canonical*: a valid member of the class, but outside the declared
#: ranges or split inconsistently; *fragile*: bad input accepted or good input refused.
SEVERITIES: tuple[Severity, ...] = get_args(Severity)

#: What each kind of failure means, in the words every report (and docs/failures.md) uses.
SEVERITY_MEANINGS: dict[Severity, str] = {
    "wrong": "the rotation is not the input's (or a declared convention is not the one implemented)",
    "fragile": "bad input accepted (NaN in, finite angles out; a reflection decomposed) or good input refused "
               "(a list, float32, a read-only array)",
    "imprecise": "the right rotation, but further from it than the precision bound (4e-15)",
    "non-canonical": "a valid member of the rotation's class, but outside the declared ranges or split "
                     "inconsistently at the lock",
}

#: A failure under this many times its bound is *marginal*: reports list it after the others.
MARGINAL = 10.0

#: When one row holds failures of several kinds, the row takes the first of them in this order.
WORST_FIRST: tuple[Severity, ...] = ("wrong", "fragile", "imprecise", "non-canonical")


def hexify(x: Any) -> Any:
    """Nested lists of ``float.hex`` strings: the exact bits of an input, for reproduction."""
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0:
        return float(arr).hex()
    return [hexify(v) for v in arr]


def _plain(x: Any) -> Any:
    if x is None:
        return None
    arr = np.asarray(x, dtype=float)
    return arr.tolist()


def is_not_run(error: str | None) -> bool:
    """True when a row's error text says the row was never run (``"not run: ..."``), as opposed to
    run and failed. Exception texts of the implementation start with its exception's type, so no
    target can make its own failure read as one."""
    return error is not None and error.startswith(NOT_RUN)


def parse_severities(text: str | Iterable[str] | None) -> frozenset[Severity]:
    """The kinds named by ``text``: ``"wrong,imprecise"`` (comma-separated), an iterable of names,
    or ``"any"`` / None for all of them.

    Args:
        text: the kinds (see above).

    Returns:
        The kinds, a subset of :data:`SEVERITIES`.

    Raises:
        ValueError: naming the unknown kind and listing the allowed ones.

    Examples:
        >>> from eulerlab.properties import parse_severities
        >>> sorted(parse_severities("wrong,imprecise"))
        ['imprecise', 'wrong']
        >>> parse_severities("worng")
        Traceback (most recent call last):
        ...
        ValueError: ...
    """
    if text is None:
        return frozenset(SEVERITIES)
    names = [t.strip() for t in text.split(",")] if isinstance(text, str) else [str(t).strip() for t in text]
    if names == ["any"]:
        return frozenset(SEVERITIES)
    allowed = ", ".join(SEVERITIES)
    if not names or any(not n for n in names):
        raise ValueError(f"expected failure kinds separated by commas (some of {allowed}, or any), got {text!r}")
    bad = [n for n in names if n not in SEVERITIES]
    if bad:
        raise ValueError(f"unknown failure kind {bad[0]!r}; expected some of {allowed} (comma-separated), or any")
    return frozenset(n for n in SEVERITIES if n in names)


@dataclass
class PropertyResult:
    """One row of a report.

    Attributes:
        name: property id with its case, e.g. ``"round-trip[near-lock]"``.
        family: the property family.
        seq: the convention it ran on.
        status: ``"pass"``, ``"fail"``, ``"skip"`` or ``"not-run"`` (every row was left unrun:
            neither a pass nor a failure). A pass or a failure may have rows not run too (see
            ``rows_not_run``): it is decided on the rows that ran.
        max_error: the largest error measured (None where the property has none); for a failure
            never smaller than its counterexample's error.
        counterexample: for failures, the minimal input found, once it failed again the same way
            when run once more in a fresh call: ``{"input", "input_hex", "output", "error"}``
            (angles in radians, matrices as nested lists; the engine adds ``"confirmation"`` and
            ``"runs"``, what each run gave). None where it did not reproduce (see ``not_reproduced``).
        detail: what was measured / why it failed / why skipped.
        repro: a one-line Python snippet reproducing the counterexample.
        samples: inputs tried.
        seconds: time spent.
        severity: for failures, what kind of wrong it is (one of :data:`SEVERITIES`; a failure
            made without one counts as ``"wrong"``); None for passes and skips.
        rows_run: rows (inputs) that ran: answered, raised, crashed or hung (default: all
            ``samples`` but those not run).
        rows_failed: rows that ran and failed (default: 0 for a pass, 1 for a failure made
            without a count).
        rows_not_run: rows never run (``"not run: ..."``): counted neither as passes nor failures.
        confirmation: for failures, what the re-run of the counterexample gave (see
            :data:`Confirmation`); None otherwise.
        not_reproduced: for failures whose counterexample did not fail again the same way: the
            input and what each run gave (``{"input", "input_hex", "runs": [...]}``); else None.
        bound: the property's threshold: a row whose error exceeds it fails (None where the
            property measures no error); a failure's :attr:`margin` is ``max_error / bound``.
    """

    name: str
    family: str
    seq: str
    status: Status
    max_error: float | None = None
    counterexample: dict[str, object] | None = None
    detail: str = ""
    repro: str | None = None
    samples: int = 0
    seconds: float = 0.0
    severity: Severity | None = None
    rows_run: int | None = None
    rows_failed: int | None = None
    rows_not_run: int = 0
    confirmation: Confirmation | None = None
    not_reproduced: dict[str, object] | None = None
    bound: float | None = None

    @property
    def margin(self) -> float | None:
        """How far over its bound a failure is: ``max_error / bound`` (None without either)."""
        if self.status != "fail" or self.bound is None or self.max_error is None or self.bound <= 0:
            return None
        return self.max_error / self.bound

    @property
    def marginal(self) -> bool:
        """A failure under :data:`MARGINAL` times its bound: real, but fixed last."""
        margin = self.margin
        return margin is not None and margin < MARGINAL

    def __post_init__(self) -> None:
        if self.status == "fail" and self.severity is None:
            self.severity = "wrong"
        if self.rows_run is None:
            self.rows_run = max(self.samples - self.rows_not_run, 0)
        if self.rows_failed is None:
            self.rows_failed = 1 if self.status == "fail" else 0
        if self.severity is not None and self.severity not in SEVERITIES:
            raise ValueError(f"unknown severity {self.severity!r}; expected one of {', '.join(SEVERITIES)}")

    def to_json(self) -> JsonObject:
        """A dict that ``json.dump(..., allow_nan=False)`` accepts: a non-finite ``max_error`` (or
        counterexample entry) is ``None`` beside ``max_error_nonfinite`` (``"nan"``, ``"inf"``, ...)."""
        return strict_object(asdict(self))


@dataclass(kw_only=True)
class RootCause:
    """One cause that explains several failures: the implementation is right (or closer to right)
    under another reading of its convention.

    One object per kind: a compose that is both transposed and in degrees gives a ``"transpose"``
    and a ``"degrees"`` object. The objects found on one convention share ``convention`` and
    ``families``: the families are explained by all of them applied together (the catalogue is
    re-run once, under the whole identified reading).

    Attributes:
        kind: ``"convention"`` (another sequence, e.g. extrinsic for intrinsic), ``"order"`` (the
            angles permuted), ``"transpose"`` (a passive rotation), ``"degrees"`` (the angle unit)
            or ``"disagree"`` (compose and decompose follow different conventions: they are not
            inverses of each other); for the quaternion functions ``"layout"`` (the components
            read in another order) and ``"handedness"`` (JPL quaternions: the inverse rotation).
        detail: one sentence for reports.
        convention: the sequence the implementation really follows (None for ``"disagree"``).
        families: the failing families this cause explains: those that fail as declared and pass
            under the identified convention.
        seq: the declared convention the cause was found on.
        direction: ``"compose"``, ``"decompose"`` or ``"both"``; ``"from_quaternion"`` or
            ``"to_quaternion"`` for a quaternion cause of one of them.
        reading: the whole identified reading in a few words, as reports name it (``"xyz,
            transposed"``, ``"ZYX, in degrees"``); the same for every cause of one convention.
    """

    kind: str
    detail: str
    convention: str | None
    families: list[str]
    seq: str
    direction: Literal["compose", "decompose", "both", "from_quaternion", "to_quaternion"]
    reading: str = ""


@dataclass
class CheckReport:
    """All results of ``eulerlab check TARGET``.

    Attributes:
        target: the target's name.
        seqs: the conventions checked.
        results: one row per property, case and convention, as declared.
        notes: remarks from passing properties.
        seconds: time spent (the re-runs included).
        root_causes: causes that explain many failures at once, in the order found.
        as_identified: the catalogue re-run under each identified convention (rows of the same
            schema as ``results``, their ``seq`` the identified sequence); empty without a root cause.
        limits: how the inputs were counted, for reports: ``"300 samples per case"`` or
            ``"samples as a 12 s budget per convention allows (at least 200 per case)"``.
        cut_short: what the check's deadline cut short and why, one line per run of the catalogue
            it cut (``"ZYX: 12 of 31 properties not run or cut short (...): the check ran out of
            time: ..."``); empty when nothing was. Those rows are ``not-run`` or count rows not
            run, so such a check is :attr:`incomplete` unless something failed.
    """

    target: str
    seqs: list[str]
    results: list[PropertyResult] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0
    root_causes: list[RootCause] = field(default_factory=list)
    as_identified: list[PropertyResult] = field(default_factory=list)
    cut_short: list[str] = field(default_factory=list)
    limits: str = ""

    @property
    def failed(self) -> list[PropertyResult]:
        """The failing results (as declared)."""
        return [r for r in self.results if r.status == "fail"]

    @property
    def not_run(self) -> list[PropertyResult]:
        """The rows (as declared or as identified) that left inputs unrun: ``not-run`` ones and
        passes or failures with ``rows_not_run``."""
        return [r for r in (*self.results, *self.as_identified) if r.status == "not-run" or r.rows_not_run]

    @property
    def incomplete(self) -> bool:
        """True when some inputs were not run: a check without failures is then no pass."""
        return bool(self.not_run)

    @property
    def exit_code(self) -> int:
        """1 when any property fails (as declared or as identified), else :data:`EXIT_INCOMPLETE`
        (3) when inputs were left unrun, else 0."""
        return self.exit_code_for(None)

    def counted_severity(self, r: PropertyResult) -> Severity:
        """The kind a failing row counts as in the verdict and the exit status: its own, except
        that a declared failure a root cause explains counts as ``"wrong"`` (read as declared, the
        rotations are not the inputs'; what is left of it is in :attr:`as_identified`)."""
        return "wrong" if self.explained_by(r) is not None else (r.severity or "wrong")

    def exit_code_for(self, kinds: str | Iterable[str] | None) -> int:
        """1 when a failure of one of ``kinds`` (see :func:`parse_severities`; None: any) is found,
        as declared (see :meth:`counted_severity`) or under an identified convention (a re-run's
        failures are real defects too); else :data:`EXIT_INCOMPLETE` (3) when inputs were left
        unrun (:attr:`incomplete`: what did not run may hold the failures asked about, so this
        is not a pass); else 0.

        Raises:
            ValueError: for an unknown kind, listing the allowed ones.
        """
        wanted = parse_severities(kinds)
        if any(self.counted_severity(r) in wanted for r in self.failed):
            return 1
        if any((r.severity or "wrong") in wanted for r in self.as_identified if r.status == "fail"):
            return 1
        return EXIT_INCOMPLETE if self.incomplete else 0

    def severity_counts(self, results: Iterable[PropertyResult] | None = None) -> dict[Severity, int]:
        """Failures per kind, every kind present, in :data:`SEVERITIES` order: of the declared
        results (each as :meth:`counted_severity` says) unless ``results`` is given (each as its
        own ``severity`` says)."""
        counts: dict[Severity, int] = dict.fromkeys(SEVERITIES, 0)
        if results is None:
            for r in self.failed:
                counts[self.counted_severity(r)] += 1
            return counts
        for r in results:
            if r.status == "fail":
                counts[r.severity or "wrong"] += 1
        return counts

    def failed_families(self) -> set[str]:
        """The families with at least one failing property."""
        return {r.family for r in self.failed}

    def explained_by(self, r: PropertyResult) -> RootCause | None:
        """The root cause that explains the failing row ``r`` (as declared), if any."""
        if r.status != "fail":
            return None
        return next((c for c in self.root_causes if c.seq == r.seq and r.family in c.families), None)

    def to_json(self) -> JsonObject:
        """The report as strict-JSON-ready data (non-finite numbers as ``None`` plus a
        ``<key>_nonfinite`` field saying what they were; see :mod:`eulerlab.io._output`):
        ``target``, ``seq``, ``root_causes`` (:class:`RootCause` objects; ``[]`` without one),
        ``properties``, ``as_identified`` (same schema as ``properties``), ``notes``, ``seconds``,
        and the totals of rows ``rows_run``, ``rows_failed``, ``rows_not_run`` and ``incomplete``
        (declared rows), ``cut_short`` (what the check's deadline cut short and why; ``[]``:
        nothing) and ``limits`` (how the inputs were counted). Target text is kept exactly as it came (JSON is data)."""
        return strict_object({
            "target": self.target,
            "seq": self.seqs[0] if len(self.seqs) == 1 else self.seqs,
            "root_causes": [asdict(c) for c in self.root_causes],
            "properties": [asdict(r) for r in self.results],  # made strict once, with the rest
            "as_identified": [asdict(r) for r in self.as_identified],
            "notes": self.notes,
            "seconds": self.seconds,
            "rows_run": sum(r.rows_run or 0 for r in self.results),
            "rows_failed": sum(r.rows_failed or 0 for r in self.results),
            "rows_not_run": sum(r.rows_not_run for r in self.results),
            "incomplete": self.incomplete,
            "cut_short": self.cut_short,
            "limits": self.limits,
        })

    def write_json(self, path: str | Path) -> Path:
        """Write :meth:`to_json` to ``path`` as strict JSON, atomically; returns the path."""
        return write_json(path, self.to_json(), indent=2)


def counterexample(inputs: Any, output: Any, error: float, **extra: Any) -> dict[str, Any]:
    """The dictionary stored in :attr:`PropertyResult.counterexample` (numbers as they are; a
    non-finite ``error`` or ``output`` entry is written to JSON as ``None`` plus
    ``error_nonfinite`` / ``output_nonfinite``)."""
    return {"input": _plain(inputs), "input_hex": hexify(inputs), "output": _plain(output),
            "error": float(error), **extra}
