"""The engine: sweep each property over vectorised samples, then let Hypothesis shrink the worst
failure to a minimal counterexample.

Batched implementations get ``sweep`` samples per case (20,000 by default: over 1e5 matrices per
convention). Scalar implementations are timed on a pilot batch and get as many samples per case
as their ``budget`` (seconds per convention) allows, at least ``min_samples``.

What the engine does with each property comes from data on the property (its severity,
``population``, ``explain``, ``extra_calls``; see :class:`~.catalogue.Property`), never from its
name. When a convention property fails and another reading of the convention explains it (see
:mod:`.root_causes`), :func:`check` re-runs the catalogue under that reading and reports the root
causes and what is still wrong (``CheckReport.root_causes`` / ``as_identified``).

A check keeps to a deadline (:mod:`.clock`): twice its budget (``budget`` plus three call
timeouts per run of the catalogue) plus a fixed room. Every call of the target ends by it;
properties not run by then are ``not-run`` with the reason, and the report's ``cut_short``
says what was cut short and why.
"""

from __future__ import annotations

import copy
import functools
import math
import re
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any, TypedDict

import numpy as np
from hypothesis import HealthCheck, Phase, find, settings
from hypothesis.errors import Flaky, NoSuchExample, Unsatisfiable

from .. import _args
from .._readings import Reading
from ..conventions import convention
from ..errors import ProtocolError
from ..targets import DIRECTIONS, CallResult, NotRun, Target, current_deadline, load_target
from ._cases import MATRIX_CASES, QUATERNION_CASES, Case
from ._catalogue import FAMILIES, PROPERTIES, QUATERNION_PROPERTIES, CallKey, Probe, Property, offered_properties
from ._clock import RunClock, target_timeout
from ._examples import ExampleStore
from ._fixed import FIXED_PROPERTIES, QUATERNION_FIXED, Failure, Finding, FixedProperty, offered_fixed
from ._probe import probe_compose, probe_decompose
from ._quaternion_readings import name_quaternion_reading, quaternion_root_causes, relabel_quaternions
from ._replay import repro_snippet
from ._results import (
    WORST_FIRST,
    CheckReport,
    Confirmation,
    PropertyResult,
    RootCause,
    Severity,
    counterexample,
    is_not_run,
)
from ._root_causes import TargetReading, choose_reading, declared_reading, relabel, root_causes

__all__ = ["CheckOptions", "check", "check_convention", "default_seqs", "steps_per_convention"]

Progress = Callable[[str], None]


@dataclass(frozen=True)
class CheckOptions:
    """Knobs of a check.

    Attributes:
        sweep: samples per case for batched implementations.
        budget: seconds per convention for scalar implementations (``inf``: no limit, the whole
            sweep).
        min_samples: the least samples per case for scalar implementations.
        samples: samples per case for every implementation, batched or scalar, instead of what
            ``sweep`` or the time budget gives (None). A count does not depend on the machine's
            speed: two checks with the same ``samples`` and ``seed`` find the same (the budget
            still bounds the check's time; what it cuts short is reported).
        shrink_examples: Hypothesis examples per failing property when shrinking (0: no shrinking,
            the sweep's worst sample is the counterexample).
        seed: seed of the sweep (the report is reproducible for a given seed).
        timeout: seconds one call of an isolated target may take before it counts as a hang
            (plus 1 ms per row of its batch); None keeps the target's own (default 5 s).
        examples: the folder of the example database (:mod:`eulerlab.properties._examples`): the
            counterexamples of failing properties are kept there, and a property the sweep passes
            is tried on those an earlier check of the same target kept (None: no database; the
            CLI's default is ``<cache>/examples``). It never changes what a sweep finds, so two
            checks with the same ``samples`` and ``seed`` still report the same.

    A check ends within twice its budget (``budget`` plus three ``timeout`` per convention) plus
    10 s (see :mod:`eulerlab.properties._clock`); ``math.inf`` for either sets no deadline.
    """

    sweep: int = 20_000
    budget: float = 12.0
    min_samples: int = 200
    samples: int | None = None
    shrink_examples: int = 150
    seed: int = 0
    timeout: float | None = None
    examples: str | None = None

    def __post_init__(self) -> None:
        """Refuse values that would run a check silently wrong (a negative budget used to run the
        minimum, NaN to fail deep inside with "cannot convert float NaN to integer")."""
        _args.count("sweep", self.sweep)
        _args.tolerance("budget (seconds per convention)", self.budget, zero=False, inf=True)
        _args.count("min_samples", self.min_samples)
        if self.samples is not None:
            _args.count("samples", self.samples)
        _args.count("shrink_examples", self.shrink_examples, minimum=0)
        _args.seed("seed", self.seed)
        if self.timeout is not None:
            _args.tolerance("timeout (seconds)", self.timeout, zero=False, inf=True)


def steps_per_convention(target: Target | None = None) -> int:
    """How many progress messages :func:`check_convention` sends per convention (a re-run under an
    identified convention sends as many again).

    Args:
        target: the target to be checked (None: one with matrix functions only).

    Returns:
        The number of messages, an integer >= 1.

    Examples:
        >>> from eulerlab.properties import steps_per_convention
        >>> steps_per_convention() > 0
        True
    """
    if target is None:
        return len([p for p in PROPERTIES if p.group == "matrices"]) + len(FIXED_PROPERTIES) + 1
    return len(offered_properties(target)) + len(offered_fixed(target))


def _samples_per_case(target: Target, opts: CheckOptions, calls_per_sample: int) -> tuple[int, float]:
    """All of the sweep for batched targets; for scalar ones as many as 80% of the budget allows
    (the rest is for the fixed-input properties and shrinking), timed on a warmed-up pilot; for
    either, ``samples`` where it is set. Also the seconds by which the least sweep (``min_samples``)
    overruns the budget (0 where it does not, or where the pilot did not answer every row: a hang
    is not a cost to plan for)."""
    if opts.samples is not None:
        return opts.samples, 0.0
    if target.batched:
        return opts.sweep, 0.0
    pilots = _pilots(target)
    cost, answered = 0.0, True
    for _ in range(2):  # the first round warms caches and imports up (a target that failed it: once is enough)
        if not answered:
            break
        cost = 0.0
        for which, x in pilots:
            res = target.call(which, x)
            cost += res.seconds / len(x)
            answered = answered and not any(res.errors)
    per_sample = max(cost * calls_per_sample / 2, 1e-9)
    affordable = 0.8 * opts.budget / per_sample  # a float: inf for budget 1e308
    if affordable >= opts.sweep:
        return opts.sweep, 0.0
    n = max(opts.min_samples, int(affordable))
    return n, (n * per_sample / 0.8 - opts.budget) if answered else 0.0


def _pilots(target: Target) -> list[tuple[str, np.ndarray]]:
    """40 valid inputs for each function ``target`` offers, to time its calls on."""
    rng, conv = np.random.default_rng(1), target.conv
    name = "family" if conv.n_axes < 3 else "haar"
    inputs = {"decompose": MATRIX_CASES[name], "from_quaternion": QUATERNION_CASES[name]}
    out = []
    for which in ("decompose", "compose", "from_quaternion", "to_quaternion"):
        if target.function(which) is not None:
            case = inputs.get(which)
            x = case.build(conv, case.sample(conv, rng, 40)) if case else np.zeros((40, conv.n_axes))
            out.append((which, x))
    return out


def check(
    spec: str | Target,
    seqs: Sequence[str] | None = None,
    options: CheckOptions | None = None,
    progress: Progress | None = None,
) -> CheckReport:
    """Run the whole catalogue on an implementation, for each of ``seqs`` (default: the one it
    declares, or every convention a multi-convention adapter offers; one sequence may be given as
    a string, ``seqs="ZYX"``).

    Args:
        spec: what :func:`~eulerlab.properties.load_target` loads (a file, ``module:attr``, an
            adapter name, ``lib:``, ``exec:``; isolated in a worker, closed when the check ends), or
            a loaded target (left open: :meth:`~eulerlab.properties.Target.close` is its owner's).
        seqs: the conventions to check (None: see above).
        options: the budget, sweep size, timeouts and severities that fail
            (:class:`CheckOptions`; None: the defaults).
        progress: called with a short text after each step (None: silent).

    Returns:
        A :class:`~eulerlab.properties.CheckReport`: every property's result per convention, root
        causes, the run under the identified reading, ``exit_code``.

    Raises:
        ValueError: ``seqs`` is not a sequence string or a list of them (naming the bad entry).
        TargetError: ``spec`` cannot be loaded or is not an Euler implementation.

    Examples:
        >>> from eulerlab.properties import check
        >>> report = check("scipy", ["ZYX"])                              # an adapter, one convention
        >>> report.exit_code, sorted(report.failed_families())
        (1, ['precision'])
    """
    opts = options or CheckOptions()
    if isinstance(seqs, str):  # "ZYX" is one convention, not the three one-axis ones Z, Y and X
        seqs = [seqs]
    elif seqs is not None:
        seqs = list(seqs)
        bad = [s for s in seqs if not isinstance(s, str)]
        if bad or not seqs:
            raise ValueError(f"seqs must be a sequence string (e.g. 'ZYX') or a non-empty list of them, got "
                             f"{_args.show(bad[0] if bad else seqs)}")
    if isinstance(spec, Target):
        base = spec
        if opts.timeout is not None and base.worker is not None:
            base.worker.timeout = opts.timeout
        return _check(base, seqs, opts, progress)
    # loaded here, so closed here: its worker or program does not outlive the check
    with load_target(spec) if opts.timeout is None else load_target(spec, timeout=opts.timeout) as base:
        return _check(base, seqs, opts, progress)


def _check(base: Target, seqs: Sequence[str] | None, opts: CheckOptions, progress: Progress | None) -> CheckReport:
    if seqs is None:
        seqs = default_seqs(base)
    report = CheckReport(target=base.name, seqs=list(seqs), limits=_limits(base, opts))
    t0 = time.perf_counter()
    clock = RunClock(opts.budget, target_timeout(base, opts.timeout))
    for seq in seqs:
        try:
            with clock.active():
                if clock.passed:
                    raise NotRun(clock.text())
                target = base if seq == base.seq else base.for_seq(seq)
        except NotRun as cut:  # the time ran out before this convention began
            clock.note_cut(f"{seq}: every property")
            report.results += _not_run_convention(base, seq, str(cut))
            continue
        results, reading = _check_convention(target, opts, progress, clock)
        report.results += results
        if reading is not None:
            causes, rerun = _root_causes(target, results, reading, opts, progress, clock)
            report.root_causes += causes
            report.as_identified += rerun
        causes, rerun = _quaternion_causes(target, results, opts, progress, clock)
        report.root_causes += causes
        report.as_identified += rerun
    report.results += _unresponsive(base, report.seqs[0])
    report.cut_short = list(clock.cut)
    report.seconds = time.perf_counter() - t0
    notes = {n for r in report.results for n in _notes_of(r)}
    report.notes = sorted(notes)
    return report


def _limits(target: Target, opts: CheckOptions) -> str:
    """How the check counts its inputs (:attr:`CheckReport.limits`)."""
    if opts.samples is not None:
        return f"{opts.samples:,} samples per case"
    if target.batched:
        return f"{opts.sweep:,} samples per case"
    return f"samples as a {opts.budget:g} s budget per convention allows (at least {opts.min_samples} per case)"


def _unresponsive(target: Target, seq: str) -> list[PropertyResult]:
    """A failure for each function of an isolated target that hung on every call it was given
    (at least twice) and answered none. Its worker then stops calling it, so the properties' rows
    are "not run", neither passes nor failures; the calls that hung did run, and are this
    finding (without it a target that never answers would read as merely incomplete)."""
    if target.worker is None:
        return []
    found = []
    for which, stats in target.worker.stats.items():
        if stats.hangs >= 2 and not stats.answered:
            found.append(PropertyResult(
                name=f"responsive[{which}]", family="robustness", seq=seq, status="fail", severity="wrong",
                detail=f"{which} hung on each of its {stats.hangs} calls and answered none; its other inputs "
                       "were not run", samples=stats.hangs, rows_run=stats.hangs, rows_failed=stats.hangs))
    return found


def default_seqs(target: Target) -> list[str]:
    """The conventions to check: every one a multi-convention adapter offers, unless a sequence
    was imposed (``--seq``), else the declared one.

    Args:
        target: a loaded target (:func:`~eulerlab.properties.load_target`).

    Returns:
        The sequences, in the order they are checked.

    Examples:
        >>> from eulerlab.properties import default_seqs, load_target
        >>> len(default_seqs(load_target("scipy", isolate=False)))   # every convention the adapter offers
        24
    """
    return list(target.offered) if target.offered and not target.seq_fixed else [target.seq]


def _notes_of(r: PropertyResult) -> list[str]:
    return [r.detail] if r.status == "pass" and r.detail.startswith("note:") else []


def check_convention(target: Target, opts: CheckOptions, progress: Progress | None = None) -> list[PropertyResult]:
    """All properties for the target's one convention (as declared: no re-run under another;
    no deadline but each call's timeout).

    Args:
        target: a loaded target, for its one convention (``target.seq``).
        opts: the check's options (:class:`CheckOptions`).
        progress: called with a short text after each step (None: silent).

    Returns:
        One :class:`~eulerlab.properties.PropertyResult` per property and case.

    Examples:
        >>> from eulerlab.properties import CheckOptions, check_convention, load_target
        >>> rows = check_convention(load_target("eulerlab", "ZYX", isolate=False), CheckOptions(sweep=2000))
        >>> sorted({r.status for r in rows})        # eulerlab's own kernels pass every property
        ['pass']
    """
    return _check_convention(target, opts, progress)[0]


def _not_run_convention(target: Target, seq: str, reason: str) -> list[PropertyResult]:
    """A ``not-run`` row for each property of ``seq``, for a convention the check had no time for."""
    conv = target.conv if seq == target.seq else convention(seq)
    rows = [PropertyResult(f"{prop.name}[{name}]", prop.family, conv.seq, "not-run", detail=reason)
            for prop in offered_properties(target) for name in prop.cases if prop.case_table()[name].applies_to(conv)]
    return rows + [PropertyResult(f.name, f.family, conv.seq, "not-run", detail=reason)
                   for f in offered_fixed(target)]


def _root_causes(target: Target, results: list[PropertyResult], reading: TargetReading, opts: CheckOptions,
                 progress: Progress | None, clock: RunClock | None = None,
                 ) -> tuple[list[RootCause], list[PropertyResult]]:
    """Re-run the catalogue on ``target`` read as ``reading``; the causes (with the families they
    explain) and the re-run's rows, or nothing where the reading explains no family."""
    wrapped = relabel(target, reading)
    say = None if progress is None else (lambda text: progress(f"as {reading.seq}: {text}"))
    rerun = _check_convention(wrapped, opts, say, clock, label=f"{target.seq} as {reading.seq}")[0]
    before = {r.family for r in results if r.status == "fail"}
    # a family explained is one whose re-run ran and passed: rows not run there prove nothing
    after = {r.family for r in rerun if r.status in ("fail", "not-run") or r.rows_not_run}
    families = [f for f in FAMILIES if f in before - after]
    if not families:
        return [], []
    return root_causes(target, reading, families), rerun


def _check_convention(target: Target, opts: CheckOptions, progress: Progress | None = None,
                      clock: RunClock | None = None, label: str | None = None,
                      ) -> tuple[list[PropertyResult], TargetReading | None]:
    """All properties for the target's one convention, and the reading that explains its failing
    convention properties (None where there is none, or it is the declared convention). With a
    ``clock``, one run of the catalogue under the check's deadline: what it leaves no time for is
    ``not-run`` (and noted on the clock under ``label``, default the sequence)."""
    if clock is None:
        clock = RunClock(math.inf, math.inf)  # no deadline
    clock.begin_run()
    with clock.active():
        return _run_catalogue(target, opts, progress, clock, label or target.seq)


def _quaternion_causes(target: Target, results: list[PropertyResult], opts: CheckOptions,
                       progress: Progress | None, clock: RunClock) -> tuple[list[RootCause], list[PropertyResult]]:
    """Where a quaternion convention property failed and another reading of the quaternion functions
    (layout, handedness) is right on a probe: the quaternion group re-run under it, and its causes
    with the families it explains (nothing where it explains none, or the clock has run out)."""
    names = {f"{p.name}[{c}]" for p in QUATERNION_PROPERTIES if p.family == "convention" for c in p.cases}
    if clock.passed or not any(r.status == "fail" and r.name in names for r in results):
        return [], []
    with clock.active():
        reading = name_quaternion_reading(target, np.random.default_rng(opts.seed))
    if reading is None or clock.passed:
        return [], []
    wrapped = relabel_quaternions(target, reading)
    say = None if progress is None else (lambda text: progress(f"as {reading.label}: {text}"))
    rerun = _check_convention(wrapped, opts, say, clock, label=f"{target.seq} as {reading.label}")[0]
    quaternion_rows = {f"{p.name}[{c}]" for p in QUATERNION_PROPERTIES for c in p.cases} | \
        {f.name for f in QUATERNION_FIXED}
    before = {r.family for r in results if r.status == "fail" and r.name in quaternion_rows}
    after = {r.family for r in rerun if r.status in ("fail", "not-run") or r.rows_not_run}
    families = [f for f in FAMILIES if f in before - after]
    if not families:
        return [], []
    return quaternion_root_causes(target, reading, families), rerun


def _run_catalogue(target: Target, opts: CheckOptions, progress: Progress | None, clock: RunClock,
                   run_name: str) -> tuple[list[PropertyResult], TargetReading | None]:
    conv = target.conv
    rng = np.random.default_rng(opts.seed)
    store = ExampleStore(opts.examples) if opts.examples is not None else None
    cases: dict[tuple[str, str], Case] = {}
    extra = 0
    catalogue = offered_properties(target)
    for prop in catalogue:
        table = prop.case_table()
        for name in prop.cases:
            case = table[name]
            if case.applies_to(conv):
                cases[(prop.kind, name)] = case
                extra += prop.extra_calls
    n, overrun = _samples_per_case(target, opts, len(cases) + extra)
    clock.widen(overrun)
    params = {key: case.sample(conv, rng, n) for key, case in cases.items()}
    probes = {
        kind: Probe(target, {name: cases[(k, name)].build(conv, params[(k, name)])
                             for (k, name) in cases if k == kind})
        for kind in ("matrix", "angles", "quaternion")
    }
    rows: list[tuple[Property, PropertyResult]] = []
    measured: dict[tuple[Callable[[Probe, str], np.ndarray], str, str], tuple[np.ndarray, set[CallKey]]] = {}
    cut: list[str] = []  # the properties the deadline left unrun or cut short
    for prop in catalogue:
        if progress:
            progress(f"{conv.seq} {prop.name}")
        skip = prop.applies(target)
        for name in prop.cases:
            case = prop.case_table()[name]
            label = f"{prop.name}[{name}]"
            if not case.applies_to(conv):
                continue
            if skip:
                rows.append((prop, PropertyResult(label, prop.family, conv.seq, "skip", detail=skip)))
                continue
            t1 = time.perf_counter()
            key = (prop.measure, prop.kind, name)
            if key not in measured and clock.passed:
                cut.append(label)
                rows.append((prop, PropertyResult(label, prop.family, conv.seq, "not-run", samples=n, rows_run=0,
                                                  rows_not_run=n, rows_failed=0, detail=clock.text())))
                continue
            if key not in measured:  # properties sharing a measure share its errors (read-only)
                with warnings.catch_warnings(), probes[prop.kind].recording() as used:
                    warnings.simplefilter("ignore")
                    measured[key] = (prop.measure(probes[prop.kind], name), used)
            errors, used = measured[key]
            row, found = _evaluate(target, prop, case, params[(prop.kind, name)], probes[prop.kind], name, errors,
                                   used, opts, time.perf_counter() - t1)
            if store is not None and not prop.population:
                row = _against_stored(store, target, prop, case, row, found, opts)
            if clock.passed and (row.status == "not-run" or row.rows_not_run):
                cut.append(label)
            rows.append((prop, row))
    reading = None
    if not clock.passed:  # naming the convention calls the target too: a cut there names nothing
        saved = copy.deepcopy(rows)
        reading = _name_conventions(target, rows, rng)
        if clock.passed:
            rows, reading = saved, None
    results = [r for _, r in rows]
    for fixed in offered_fixed(target):
        if progress:
            progress(f"{conv.seq} {fixed.name}")
        if clock.passed:
            cut.append(fixed.name)
            results.append(PropertyResult(fixed.name, fixed.family, conv.seq, "not-run", detail=clock.text()))
            continue
        state = copy.deepcopy(rng)  # the re-run that confirms a failure draws the same inputs
        again = functools.partial(fixed.run, target, state)
        watch = _Watch(target)
        row = _from_finding(target, fixed, fixed.run(watch.target, rng), again, watch)
        if clock.passed and (row.status == "not-run" or row.rows_not_run):
            cut.append(fixed.name)
        results.append(row)
    if cut:
        clock.note_cut(f"{run_name}: {len(cut)} of {len(results)} properties not run or cut short "
                       f"({', '.join(cut)})")
    return results, reading


def _worst_kind(severities: np.ndarray | list[str]) -> Severity:
    present = set(severities)
    return next(k for k in WORST_FIRST if k in present)


def _kinds_note(severities: np.ndarray | list[str]) -> str:
    counts = {k: int(np.sum(np.asarray(severities, dtype=object) == k)) for k in WORST_FIRST}
    present = {k: c for k, c in counts.items() if c}
    return "" if len(present) < 2 else " (" + ", ".join(f"{c} {k}" for k, c in present.items()) + ")"


def _evaluate(target: Target, prop: Property, case: Case, params: np.ndarray, probe: Probe, case_name: str,
              errors: np.ndarray, used: set[CallKey], opts: CheckOptions, seconds: float,
              inputs: str = "samples") -> tuple[PropertyResult, np.ndarray | None]:
    """One row of the report: the rows that ran decide pass or fail (those not run count for
    neither); a failure's counterexample is shrunk, then run once more and reported only if it
    fails again the same way (see :func:`_confirm`). Also the counterexample's parameters (None
    without a failure). ``inputs`` names the rows in the detail (``"samples"``)."""
    conv = target.conv
    label = f"{prop.name}[{case.name}]"
    n = len(errors)
    ran = ~probe.not_run(case_name, used)
    n_run = int(ran.sum())
    counts = _RowCounts(samples=n, rows_run=n_run, rows_not_run=n - n_run)
    unrun = "" if n_run == n else f"; {n - n_run} of {n} samples not run ({probe.not_run_reason(case_name, used)})"
    if not n_run:
        return PropertyResult(label, prop.family, conv.seq, "not-run", None, seconds=seconds, rows_failed=0,
                              detail=f"none of the {n} samples ran: {probe.not_run_reason(case_name, used)}",
                              **counts), None
    counted = errors[ran & ~(errors > prop.upper)]
    max_err = float(np.max(counted)) if counted.size else 0.0
    bad = prop.failing(errors) & ran
    if not bad.any():
        detail = prop.explain(probe, case_name, None, None) if prop.explain else ""
        return PropertyResult(label, prop.family, conv.seq, "pass", max_err, seconds=seconds, rows_failed=0,
                              detail=detail + unrun if detail or not unrun else unrun[2:], bound=prop.threshold,
                              **counts), None
    severities = prop.severities(probe, case_name, errors)
    kind = _worst_kind(severities[bad])
    chosen = np.flatnonzero(bad & (severities == kind))
    worst = int(chosen[np.argmax(np.where(np.isfinite(errors[chosen]), errors[chosen], np.inf))])
    direction = prop.direction
    sweep = probe.call(direction, case_name)
    first: _Run | None = None
    if prop.population:  # a property of the whole sample: the sweep's worst row, as it is
        best_params = params[worst]
    else:
        best_params, first = _shrink(target, prop, case, kind, params[worst], opts)
    if first is None:  # the sweep's row
        first = _Run(float(errors[worst]), kind, False, sweep.values[worst], sweep.errors[worst])
    if prop.population:
        again = _rerun_population(probe, prop, case_name, worst)
    else:
        again = _single(target, prop, case, tuple(np.asarray(best_params, dtype=float)))
    x = case.build(conv, np.asarray(best_params, dtype=float)[None])
    # a property of the whole sample fails only among others: its reproduction takes a few rows that pass too
    shown = probe.inputs[case_name][np.r_[np.flatnonzero(ran & ~bad)[:4], worst]] if prop.population else x[0]
    confirmation = _confirmation(prop, kind, again)
    detail = (f"{int(bad.sum())} of {n_run} {inputs} fail{_kinds_note(severities[bad])}{unrun}: "
              f"{prop.description}")
    if first.raised:
        detail += f"; it raised {first.raised}"
    if prop.explain:
        detail += prop.explain(probe, case_name, x[0], first.output)
    runs = [first.summary(), again.summary()]
    cx: dict[str, Any] | None = None
    not_reproduced = None
    given, output = x[0], first.output
    if prop.group == "quaternions":  # the report shows quaternions as the target reads and writes them
        detail += f"; quaternions as ({', '.join(target.quaternion_layout or '')})"
        given = target.in_layout(given) if direction == "from_quaternion" else given
        output = target.in_layout(output) if direction == "to_quaternion" and output is not None else output
    if confirmation == "not reproduced":
        detail += f"; the counterexample did not fail again when re-run (flaky): {_runs_text(first, again, prop)}"
        not_reproduced = {**counterexample(given, None, first.error), "runs": runs}
        not_reproduced.pop("output")
    else:
        if confirmation == "not re-run":
            detail += f"; the counterexample could not be re-run ({again.raised})"
        cx = counterexample(given, output, first.error, confirmation=confirmation, runs=runs)
    # the row's worst error is never below its own counterexample's (the shrink may find a worse input)
    err = first.error
    worst_err = max(max_err, err) if math.isfinite(max_err) and not math.isnan(err) else math.inf
    repro = repro_snippet(target, direction, shown, label, show=first.raised is None)
    return PropertyResult(label, prop.family, conv.seq, "fail", worst_err, cx, detail, repro, seconds=seconds,
                          severity=kind, rows_failed=int(bad.sum()), confirmation=confirmation,
                          not_reproduced=not_reproduced, bound=prop.threshold, **counts), \
        np.asarray(best_params, dtype=float)


def _against_stored(store: ExampleStore, target: Target, prop: Property, case: Case, row: PropertyResult,
                    found: np.ndarray | None, opts: CheckOptions) -> PropertyResult:
    """The sweep's ``row``, with the example database (:mod:`._examples`): a confirmed failure keeps
    its counterexample's parameters (``found``); a pass is tried on the inputs kept by earlier runs,
    and fails if one of them still does (those that pass are forgotten)."""
    if row.status == "fail":
        if found is not None and row.confirmation == "confirmed":
            store.save(target, row.name, found)
        return row
    if row.status != "pass":
        return row
    kept = store.fetch(target, row.name, case.width)
    if not len(kept):
        return row
    t0 = time.perf_counter()
    probe = Probe(target, {case.name: case.build(target.conv, kept)})
    with warnings.catch_warnings(), probe.recording() as used:
        warnings.simplefilter("ignore")
        errors = prop.measure(probe, case.name)
    passing = ~prop.failing(errors) & ~probe.not_run(case.name, used)
    for p in kept[passing]:
        store.delete(target, row.name, p)
    if passing.all():
        return row
    again, _ = _evaluate(target, prop, case, kept, probe, case.name, errors, used, opts, time.perf_counter() - t0,
                         inputs="inputs kept by earlier runs")
    if again.status != "fail":
        return row
    return replace(
        again, samples=row.samples + again.samples, rows_run=(row.rows_run or 0) + (again.rows_run or 0),
        rows_not_run=row.rows_not_run + again.rows_not_run, seconds=row.seconds + again.seconds,
        detail=f"{again.detail}; the {row.samples:,} sampled inputs pass")


class _RowCounts(TypedDict):
    """The inputs of a row: all of them, those that ran, those not run."""

    samples: int
    rows_run: int
    rows_not_run: int


@dataclass(frozen=True)
class _Run:
    """What one run of one input gave: its error and severity, whether it was not run, the
    output of the call the reproduction makes and what that call raised (None: it answered)."""

    error: float
    severity: Severity
    not_run: bool
    output: np.ndarray | None
    raised: str | None

    def summary(self) -> dict[str, Any]:
        """Plain data for the report: ``{"error", "severity", "output", "raised", "not_run"}``."""
        out = None if self.output is None else np.asarray(self.output, dtype=float).tolist()
        return {"error": float(self.error), "severity": self.severity, "output": out, "raised": self.raised,
                "not_run": self.not_run}


def _fails(prop: Property, kind: Severity, run: _Run) -> bool:
    """True when ``run`` failed ``prop`` with a failure of ``kind`` (rows not run never fail)."""
    return not run.not_run and not run.error <= prop.threshold and not run.error > prop.upper \
        and run.severity == kind


def _confirmation(prop: Property, kind: Severity, again: _Run) -> Confirmation:
    if again.not_run:
        return "not re-run"
    return "confirmed" if _fails(prop, kind, again) else "not reproduced"


def _runs_text(first: _Run, again: _Run, prop: Property) -> str:
    def one(r: _Run) -> str:
        verdict = "passed" if r.error <= prop.threshold or r.error > prop.upper else f"failed ({r.severity})"
        raised = f", raised {r.raised}" if r.raised else ""
        return f"error {r.error:.3g}, {verdict}{raised}"
    return f"first run: {one(first)}; re-run: {one(again)}"


def _single(target: Target, prop: Property, case: Case, p: tuple[float, ...]) -> _Run:
    """One parameter vector, run in fresh calls: its error, severity and output."""
    x = case.build(target.conv, np.asarray(p, dtype=float)[None])
    probe = Probe(target, {case.name: x})
    direction = prop.direction
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        errors = prop.measure(probe, case.name)
        severity = prop.severities(probe, case.name, errors)[0]
        call = probe.call(direction, case.name)
    not_run = bool(probe.not_run(case.name)[0])
    raised = probe.not_run_reason(case.name) if not_run else call.errors[0]
    return _Run(float(errors[0]), severity, not_run, call.values[0], raised)


def _rerun_population(probe: Probe, prop: Property, case_name: str, row: int) -> _Run:
    """Row ``row`` of a property of the whole sample, run again (fresh calls) among the sweep's
    other answers."""
    fresh = probe.rerun_row(case_name, row)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        errors = prop.measure(fresh, case_name)
        severity = prop.severities(fresh, case_name, errors)[row]
    call = fresh.call(prop.direction, case_name)
    not_run = bool(fresh.not_run(case_name)[row])
    return _Run(float(errors[row]), severity, not_run, call.values[row], call.errors[row])


def _shrink(target: Target, prop: Property, case: Case, kind: Severity, worst: np.ndarray,
            opts: CheckOptions) -> tuple[np.ndarray, _Run | None]:
    """The simplest parameters that fail with severity ``kind`` that Hypothesis finds (shrinking
    toward locks and boundary values) and the run that made them fail, else the sweep's worst
    sample and None (so with ``shrink_examples=0``: no shrinking). Inputs not run do not count as
    failing."""
    if opts.shrink_examples == 0:  # Hypothesis refuses max_examples=0
        return worst, None
    costly = _Costly(target)
    runs: dict[tuple[float, ...], _Run] = {}

    def fails(p: tuple[float, ...]) -> bool:
        costly.check()
        deadline = current_deadline()
        if deadline is not None and deadline.passed:  # the check's time is up: the sweep's worst it is
            raise _StopShrinking
        run = runs[tuple(p)] = _single(target, prop, case, p)
        return _fails(prop, kind, run)

    cfg = settings(max_examples=opts.shrink_examples, database=None, deadline=None, derandomize=True,
                   phases=[Phase.generate, Phase.shrink], suppress_health_check=list(HealthCheck))
    try:
        found = find(case.strategy(target.conv), fails, settings=cfg)
    except (NoSuchExample, Unsatisfiable, Flaky, _StopShrinking):  # Flaky: the implementation is not deterministic
        return worst, None
    run = runs.get(tuple(found))
    if run is None or not _fails(prop, kind, run):  # Hypothesis's last word on it was not its last call
        run = _single(target, prop, case, tuple(found))
        if not _fails(prop, kind, run):
            return worst, None
    return np.asarray(found, dtype=float), run


class _StopShrinking(Exception):  # noqa: N818 - control flow
    pass


class _Costly:
    """Stops shrinking on a target in another process (a worker, an adapter program) that keeps
    crashing or hanging (each costs a fresh process or a timeout): the sweep's worst input is
    reported instead."""

    def __init__(self, target: Target, limit: int = 2):
        self.target, self.limit = target, limit
        self.start = self._cost()

    def _cost(self) -> int:
        w = self.target.worker
        return self.target.deaths + (0 if w is None else sum(s.hangs for s in w.stats.values()))

    def check(self) -> None:
        if self._cost() - self.start >= self.limit:
            raise _StopShrinking


def _name_conventions(target: Target, rows: list[tuple[Property, PropertyResult]],
                      rng: np.random.Generator) -> TargetReading | None:
    """Name the convention a failing convention property really implements, and return the
    reading of both directions that explains them (None: none does, or it is the declared one).
    A decompose that no convention explains is not a convention mix-up: that failure is left to
    round-trip."""
    failing = [(p, r) for p, r in rows if r.status == "fail" and p.family == "convention" and p.group == "matrices"]
    if not failing:
        return None
    declared = declared_reading(target.conv)
    failed_dirs = tuple(sorted({p.needs for p, _ in failing}))
    found: dict[str, list[Reading] | None] = {}
    for direction, fn, probe in (("compose", target.compose_fn, probe_compose),
                                 ("decompose", target.decompose_fn, probe_decompose)):
        if fn is None:
            found[direction] = None
            continue
        cands = probe(target, rng)
        if direction not in failed_dirs or declared in cands:  # as declared, at least on the probes
            cands = cands if declared in cands else [declared, *cands]
        found[direction] = cands
    reading = choose_reading(target.conv, found["compose"], found["decompose"], failed_dirs)
    for prop, r in failing:
        cands = found[prop.needs] or []
        mine = reading.of(prop.needs) if reading is not None else None
        if declared in cands:
            mix_up = None  # the declared convention explains the probes: not a mix-up
        elif mine is not None:
            mix_up = mine
        else:
            mix_up = cands[0] if cands else None
        if mix_up is not None:
            r.detail = mix_up.describe(target.conv) + ". " + r.detail
        elif prop.needs == "compose":
            r.detail = "matches none of the 24 sequences x argument orders x transpose x degrees. " + r.detail
        else:  # not a convention mix-up: round-trip reports these rows
            r.status, r.max_error, r.counterexample, r.repro, r.severity = "pass", None, None, None, None
            r.rows_failed, r.confirmation, r.not_reproduced = 0, None, None
            why = r.detail[r.detail.index("not run"):] if "not run" in r.detail else "not run"
            r.detail = "no other convention explains the failing outputs: see round-trip"
            if r.rows_not_run:  # the rows that did not run still say why
                r.detail += f"; {r.rows_not_run} rows {why}"
    return reading if reading is not None and reading.corrects(target.conv) else None


#: How the fixed properties word a call that was not run (a ``"not run: ..."`` ProtocolError):
#: ``"... raised not run: ..."`` / ``"... input: not run: ..."``. A target's own exception reads
#: ``"raised RuntimeError: not run: ..."``: it cannot pass for one.
_NOT_RUN_FAILURE = re.compile(r"(?:raised|input:) not run: ")


def _not_run_failure(x: Failure) -> bool:
    return _NOT_RUN_FAILURE.search(x.message) is not None


class _Watch:
    """A copy of a target that counts what its calls did not run: raw calls refused with a
    "not run: ..." ProtocolError, and batch rows answered "not run: ..." (the fixed properties
    pass over both silently in places: a NaN row is round-trip's, an exception not theirs)."""

    def __init__(self, target: Target):
        self.raw = self.rows = 0
        self.reason: str | None = None
        watched = copy.copy(target)

        def call_raw(which: str, arg: Any) -> np.ndarray:
            try:
                return target.call_raw(which, arg)
            except ProtocolError as exc:
                if is_not_run(str(exc)):
                    self.raw += 1
                    self.reason = self.reason or str(exc)
                raise

        def batch(call: Callable[[np.ndarray], CallResult]) -> Callable[[np.ndarray], CallResult]:
            def run(x: np.ndarray) -> CallResult:
                res = call(x)
                unrun = [e for e in res.errors if is_not_run(e)]
                self.rows += len(unrun)
                self.reason = self.reason or (unrun[0] if unrun else None)
                return res
            return run

        setattr(watched, "call_raw", call_raw)  # noqa: B010 - an instance's own, over the method
        for which in DIRECTIONS:
            setattr(watched, which, batch(getattr(target, which)))
        self.target = watched


def _from_finding(target: Target, prop: FixedProperty, f: Finding,
                  again: Callable[[], Finding] | None = None, watch: _Watch | None = None) -> PropertyResult:
    """The row of a fixed-input property: failures that were calls not run count as rows not run;
    the worst failure is confirmed by running the property once more (``again``, the same inputs)
    and reported as a counterexample only if the re-run fails on the same input the same way."""
    if f.skip:
        return PropertyResult(prop.name, prop.family, target.seq, "skip", detail=f.skip)
    unrun = [x for x in f.failures if _not_run_failure(x)]
    failures = [x for x in f.failures if not _not_run_failure(x)]
    n_unrun = len(unrun) if watch is None else max(len(unrun), watch.raw) + watch.rows
    n_unrun = min(n_unrun, f.samples)
    reason = unrun[0].message if unrun else watch.reason if watch is not None else None
    counts = _RowCounts(samples=f.samples, rows_run=f.samples - n_unrun, rows_not_run=n_unrun)
    unrun_note = f"{n_unrun} of {f.samples} inputs not run ({reason})" if n_unrun else ""
    if not failures:
        if n_unrun and counts["rows_run"] == 0:
            return PropertyResult(prop.name, prop.family, target.seq, "not-run", None, rows_failed=0,
                                  detail=f"none of the inputs ran: {reason}", **counts)
        notes = "; ".join(sorted(set(f.notes)))
        note = f"note: {notes}" if notes else ""
        detail = "; ".join(t for t in (note, unrun_note) if t)
        return PropertyResult(prop.name, prop.family, target.seq, "pass", f.max_error, detail=detail, rows_failed=0,
                              **counts)
    kind = _worst_kind([x.severity for x in failures])
    worst = max((x for x in failures if x.severity == kind), key=lambda x: x.error)  # ties: the first
    others = [x.message.split(":")[0] for x in failures if x is not worst]
    more = f" (and {len(others)} more{_kinds_note([x.severity for x in failures])}: {'; '.join(others[:4])}" \
        f"{'; ...' if len(others) > 4 else ''})" if others else ""
    errors = [x.error for x in failures] + ([f.max_error] if f.max_error is not None else [])
    repro = repro_snippet(target, worst.direction, worst.input, prop.name, worst.given,
                          show=worst.output is not None)
    confirmation, second = _confirm_fixed(worst, again)
    runs = [_failure_run(worst), _failure_run(second)]
    detail = worst.message + more + (f"; {unrun_note}" if unrun_note else "")
    cx: dict[str, Any] | None = None
    not_reproduced = None
    if confirmation == "not reproduced":
        what = "passed" if second is None else second.message
        detail += f"; the counterexample did not fail again when re-run (flaky): re-run: {what}"
        not_reproduced = {**counterexample(worst.input, None, worst.error), "runs": runs}
        not_reproduced.pop("output")
    else:
        if confirmation == "not re-run" and second is not None:
            detail += f"; the counterexample could not be re-run ({second.message})"
        cx = counterexample(worst.input, worst.output, worst.error, confirmation=confirmation, runs=runs)
    return PropertyResult(prop.name, prop.family, target.seq, "fail", max(errors), cx, detail, repro,
                          severity=kind, rows_failed=len(failures), confirmation=confirmation,
                          not_reproduced=not_reproduced, **counts)


def _same_input(a: Any, b: Any) -> bool:
    try:
        return bool(np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_nan=True))
    except (TypeError, ValueError):
        return False


def _confirm_fixed(worst: Failure, again: Callable[[], Finding] | None) -> tuple[Confirmation, Failure | None]:
    """Run the property once more: ``confirmed`` with the failure of the same input, direction and
    kind; ``not re-run`` where that input's call was not run; ``not reproduced`` (and what the
    re-run said of that input, None: it passed) otherwise. Without ``again``: confirmed as is."""
    if again is None:
        return "confirmed", worst
    found = [x for x in again().failures if x.direction == worst.direction and _same_input(x.input, worst.input)]
    same = next((x for x in found if x.severity == worst.severity and not _not_run_failure(x)), None)
    if same is not None:
        return "confirmed", same
    unrun = next((x for x in found if _not_run_failure(x)), None)
    if unrun is not None:
        return "not re-run", unrun
    return "not reproduced", found[0] if found else None


def _failure_run(x: Failure | None) -> dict[str, Any]:
    """What one run of a fixed property said of the counterexample's input (``passed``: no failure)."""
    if x is None:
        return {"passed": True, "error": None, "severity": None, "output": None, "message": None}
    out = None if x.output is None else np.asarray(x.output, dtype=float).tolist() \
        if _numeric(x.output) else repr(x.output)
    return {"passed": False, "error": float(x.error), "severity": x.severity, "output": out, "message": x.message}


def _numeric(x: Any) -> bool:
    try:
        np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        return False
    return True
