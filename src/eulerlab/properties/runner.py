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
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from hypothesis import HealthCheck, Phase, find, settings
from hypothesis.errors import Flaky, NoSuchExample, Unsatisfiable

from .. import _args
from .cases import MATRIX_CASES, Case
from .catalogue import FAMILIES, PROPERTIES, Probe, Property
from .fixed import CONTINUITY, FIXED_PROPERTIES, Finding, FixedProperty
from .identify import Identified, identify_compose, identify_decompose
from .results import WORST_FIRST, CheckReport, PropertyResult, RootCause, Severity, counterexample
from .root_causes import Reading, Relabelled, choose_reading, declared_reading, relabel, root_causes
from .target import Target, load_target

__all__ = ["CheckOptions", "catalogue_entry", "check", "check_convention", "default_seqs", "repro_snippet",
           "steps_per_convention"]

Progress = Callable[[str], None]


@dataclass(frozen=True)
class CheckOptions:
    """Knobs of a check.

    Attributes:
        sweep: samples per case for batched implementations.
        budget: seconds per convention for scalar implementations.
        min_samples: the least samples per case for scalar implementations.
        shrink_examples: Hypothesis examples per failing property when shrinking.
        seed: seed of the sweep (the report is reproducible for a given seed).
        timeout: seconds one call of an isolated target may take before it counts as a hang
            (plus 1 ms per row of its batch); None keeps the target's own (default 5 s).
    """

    sweep: int = 20_000
    budget: float = 12.0
    min_samples: int = 200
    shrink_examples: int = 150
    seed: int = 0
    timeout: float | None = None

    def __post_init__(self) -> None:
        """Refuse values that would run a check silently wrong (a negative budget used to run the
        minimum, NaN to fail deep inside with "cannot convert float NaN to integer")."""
        _args.count("sweep", self.sweep)
        _args.tolerance("budget (seconds per convention)", self.budget, zero=False)
        _args.count("min_samples", self.min_samples)
        _args.count("shrink_examples", self.shrink_examples, minimum=0)
        _args.seed("seed", self.seed)
        if self.timeout is not None:
            _args.tolerance("timeout (seconds)", self.timeout, zero=False)


def catalogue_entry(name: str) -> Property | FixedProperty:
    """The sampled or fixed-input property called ``name`` (e.g. ``"round-trip"``, ``"continuity"``).

    Raises:
        ValueError: naming ``name`` and listing the known properties.
    """
    every: tuple[Property | FixedProperty, ...] = (*PROPERTIES, *FIXED_PROPERTIES, CONTINUITY)
    entries = {p.name: p for p in every}
    if name not in entries:
        raise ValueError(f"unknown property {name!r}; expected one of {', '.join(entries)}")
    return entries[name]


def steps_per_convention() -> int:
    """How many progress messages :func:`check_convention` sends per convention (a re-run under an
    identified convention sends as many again)."""
    return len(PROPERTIES) + len(FIXED_PROPERTIES) + 1


def repro_snippet(target: Target, direction: str, x: np.ndarray) -> str:
    """A one-line Python reproduction: loads the target (a relabelled one through
    :func:`~.root_causes.relabel`) and calls it on the exact input bits."""
    arr = np.asarray(x, dtype=float)
    if target.degrees and direction == "compose":
        arr = np.degrees(arr)
    single_ndim = 2 if direction == "decompose" else 1
    fn = f"t.{direction}_fn"
    if arr.ndim == single_ndim:
        call = f"{fn}(x[None])" if target.batched else f"{fn}(x)"
    else:  # several inputs (e.g. neighbouring samples of a path)
        call = f"{fn}(x)" if target.batched else f"[{fn}(v) for v in x]"
    if isinstance(target, Relabelled):
        imports, load = target.loader()
    else:
        imports = "from eulerlab.properties import load_target"
        load = target.load_expression()
    return (f"import numpy as np; {imports}; t = {load}; h = float.fromhex; "
            f"x = np.array({_hex_literal(arr)}); print({call})")


def _hex_literal(arr: np.ndarray) -> str:
    if arr.ndim == 0:
        return f"h('{float(arr).hex()}')"
    return "[" + ", ".join(_hex_literal(v) for v in arr) + "]"


def _samples_per_case(target: Target, opts: CheckOptions, calls_per_sample: int) -> int:
    """All of the sweep for batched targets; for scalar ones as many as 80% of the budget allows
    (the rest is for the fixed-input properties and shrinking), timed on a warmed-up pilot."""
    if target.batched:
        return opts.sweep
    pilot = MATRIX_CASES["family" if target.conv.n_axes < 3 else "haar"]
    x = pilot.build(target.conv, pilot.sample(target.conv, np.random.default_rng(1), 40))
    cost = 0.0
    for _ in range(2):  # the first round warms caches and imports up
        cost = 0.0
        if target.decompose_fn is not None:
            cost += target.decompose(x).seconds / len(x)
        if target.compose_fn is not None:
            cost += target.compose(np.zeros((len(x), target.conv.n_axes))).seconds / len(x)
    n = int(0.8 * opts.budget / max(cost * calls_per_sample / 2, 1e-9))
    return max(opts.min_samples, min(opts.sweep, n))


def check(
    spec: str | Target,
    seqs: Sequence[str] | None = None,
    options: CheckOptions | None = None,
    progress: Progress | None = None,
) -> CheckReport:
    """Run the whole catalogue on an implementation, for each of ``seqs`` (default: the one it
    declares, or every convention a multi-convention adapter offers)."""
    opts = options or CheckOptions()
    if isinstance(spec, Target):
        base = spec
        if opts.timeout is not None and base.worker is not None:
            base.worker.timeout = opts.timeout
    else:
        base = load_target(spec) if opts.timeout is None else load_target(spec, timeout=opts.timeout)
    if seqs is None:
        seqs = default_seqs(base)
    report = CheckReport(target=base.name, seqs=list(seqs))
    t0 = time.perf_counter()
    for seq in seqs:
        target = base if seq == base.seq else base.for_seq(seq)
        results, reading = _check_convention(target, opts, progress)
        report.results += results
        if reading is not None:
            causes, rerun = _root_causes(target, results, reading, opts, progress)
            report.root_causes += causes
            report.as_identified += rerun
    report.seconds = time.perf_counter() - t0
    notes = {n for r in report.results for n in _notes_of(r)}
    report.notes = sorted(notes)
    return report


def default_seqs(target: Target) -> list[str]:
    """The conventions to check: every one a multi-convention adapter offers, unless a sequence
    was imposed (``--seq``), else the declared one."""
    return list(target.offered) if target.offered and not target.seq_fixed else [target.seq]


def _notes_of(r: PropertyResult) -> list[str]:
    return [r.detail] if r.status == "pass" and r.detail.startswith("note:") else []


def check_convention(target: Target, opts: CheckOptions, progress: Progress | None = None) -> list[PropertyResult]:
    """All properties for the target's one convention (as declared: no re-run under another)."""
    return _check_convention(target, opts, progress)[0]


def _root_causes(target: Target, results: list[PropertyResult], reading: Reading, opts: CheckOptions,
                 progress: Progress | None) -> tuple[list[RootCause], list[PropertyResult]]:
    """Re-run the catalogue on ``target`` read as ``reading``; the causes (with the families they
    explain) and the re-run's rows, or nothing where the reading explains no family."""
    wrapped = relabel(target, reading)
    say = None if progress is None else (lambda text: progress(f"as {reading.seq}: {text}"))
    rerun = check_convention(wrapped, opts, say)
    before = {r.family for r in results if r.status == "fail"}
    after = {r.family for r in rerun if r.status == "fail"}
    families = [f for f in FAMILIES if f in before - after]
    if not families:
        return [], []
    return root_causes(target, reading, families), rerun


def _check_convention(target: Target, opts: CheckOptions,
                      progress: Progress | None = None) -> tuple[list[PropertyResult], Reading | None]:
    """All properties for the target's one convention, and the reading that explains its failing
    convention properties (None where there is none, or it is the declared convention)."""
    conv = target.conv
    rng = np.random.default_rng(opts.seed)
    cases: dict[tuple[str, str], Case] = {}
    extra = 0
    for prop in PROPERTIES:
        table = prop.case_table()
        for name in prop.cases:
            case = table[name]
            if case.applies_to(conv):
                cases[(prop.kind, name)] = case
                extra += prop.extra_calls
    n = _samples_per_case(target, opts, len(cases) + extra)
    params = {key: case.sample(conv, rng, n) for key, case in cases.items()}
    probes = {
        kind: Probe(target, {name: cases[(k, name)].build(conv, params[(k, name)])
                             for (k, name) in cases if k == kind})
        for kind in ("matrix", "angles")
    }
    rows: list[tuple[Property, PropertyResult]] = []
    measured: dict[tuple[Callable[[Probe, str], np.ndarray], str, str], np.ndarray] = {}
    for prop in PROPERTIES:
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
            if key not in measured:  # properties sharing a measure share its errors (read-only)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    measured[key] = prop.measure(probes[prop.kind], name)
            errors = measured[key]
            rows.append((prop, _evaluate(target, prop, case, params[(prop.kind, name)], probes[prop.kind], name,
                                         errors, opts, time.perf_counter() - t1)))
    reading = _name_conventions(target, rows, rng)
    results = [r for _, r in rows]
    for fixed in (*FIXED_PROPERTIES, CONTINUITY):
        if progress:
            progress(f"{conv.seq} {fixed.name}")
        results.append(_from_finding(target, fixed, fixed.run(target, rng)))
    return results, reading


def _worst_kind(severities: np.ndarray | list[str]) -> Severity:
    present = set(severities)
    return next(k for k in WORST_FIRST if k in present)


def _kinds_note(severities: np.ndarray | list[str]) -> str:
    counts = {k: int(np.sum(np.asarray(severities, dtype=object) == k)) for k in WORST_FIRST}
    present = {k: c for k, c in counts.items() if c}
    return "" if len(present) < 2 else " (" + ", ".join(f"{c} {k}" for k, c in present.items()) + ")"


def _evaluate(target: Target, prop: Property, case: Case, params: np.ndarray, probe: Probe, case_name: str,
              errors: np.ndarray, opts: CheckOptions, seconds: float) -> PropertyResult:
    conv = target.conv
    label = f"{prop.name}[{case.name}]"
    counted = errors[~(errors > prop.upper)]
    max_err = float(np.max(counted)) if counted.size else 0.0
    bad = prop.failing(errors)
    if not bad.any():
        detail = prop.explain(probe, case_name, None, None) if prop.explain else ""
        return PropertyResult(label, prop.family, conv.seq, "pass", max_err, samples=len(errors), seconds=seconds,
                              detail=detail)
    severities = prop.severities(probe, case_name, errors)
    kind = _worst_kind(severities[bad])
    chosen = np.flatnonzero(bad & (severities == kind))
    worst = int(chosen[np.argmax(np.where(np.isfinite(errors[chosen]), errors[chosen], np.inf))])
    if prop.population:  # a property of the whole sample: the sweep's worst row, as it is
        best_params, err = params[worst], float(errors[worst])
    else:
        best_params, err = _shrink(target, prop, case, kind, params[worst], float(errors[worst]), opts)
    x = case.build(conv, best_params)
    direction = "decompose" if case.output == "matrix" else "compose"
    call = target.decompose(x) if direction == "decompose" else target.compose(x)
    detail = f"{int(bad.sum())} of {len(errors)} samples fail{_kinds_note(severities[bad])}: {prop.description}"
    if call.errors[0]:
        detail += f"; it raised {call.errors[0]}"
    if prop.explain:
        detail += prop.explain(probe, case_name, x[0], call.values[0])
    cx = counterexample(x[0], call.values[0], err)
    # the row's worst error is never below its own counterexample's (the shrink may find a worse input)
    worst_err = max(max_err, err) if math.isfinite(max_err) and not math.isnan(err) else math.inf
    return PropertyResult(label, prop.family, conv.seq, "fail", worst_err, cx, detail,
                          repro_snippet(target, direction, x[0]), len(errors), seconds, severity=kind)


def _single(target: Target, prop: Property, case: Case, p: tuple[float, ...]) -> tuple[float, Severity]:
    """The error and the severity of one parameter vector."""
    x = case.build(target.conv, np.asarray(p, dtype=float)[None])
    probe = Probe(target, {case.name: x})
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        errors = prop.measure(probe, case.name)
        return float(errors[0]), prop.severities(probe, case.name, errors)[0]


def _shrink(target: Target, prop: Property, case: Case, kind: Severity, worst: np.ndarray, worst_err: float,
            opts: CheckOptions) -> tuple[np.ndarray, float]:
    """The simplest parameters that fail with severity ``kind`` that Hypothesis finds (shrinking
    toward locks and boundary values), else the sweep's worst sample."""
    costly = _Costly(target)

    def fails(p: tuple[float, ...]) -> bool:
        costly.check()
        e, severity = _single(target, prop, case, p)
        return not e <= prop.threshold and not e > prop.upper and severity == kind

    cfg = settings(max_examples=opts.shrink_examples, database=None, deadline=None, derandomize=True,
                   phases=[Phase.generate, Phase.shrink], suppress_health_check=list(HealthCheck))
    try:
        found = find(case.strategy(target.conv), fails, settings=cfg)
    except (NoSuchExample, Unsatisfiable, Flaky, _StopShrinking):  # Flaky: the implementation is not deterministic
        return worst, worst_err
    arr = np.asarray(found, dtype=float)
    return arr, _single(target, prop, case, found)[0]


class _StopShrinking(Exception):  # noqa: N818 - control flow
    pass


class _Costly:
    """Stops shrinking on an isolated target that keeps crashing or hanging (each costs a fresh
    worker or a timeout): the sweep's worst input is reported instead."""

    def __init__(self, target: Target, limit: int = 2):
        self.worker, self.limit = target.worker, limit
        self.start = self._cost()

    def _cost(self) -> int:
        w = self.worker
        return 0 if w is None else w.deaths + sum(s.hangs for s in w.stats.values())

    def check(self) -> None:
        if self._cost() - self.start >= self.limit:
            raise _StopShrinking


def _name_conventions(target: Target, rows: list[tuple[Property, PropertyResult]],
                      rng: np.random.Generator) -> Reading | None:
    """Name the convention a failing convention property really implements, and return the
    reading of both directions that explains them (None: none does, or it is the declared one).
    A decompose that no convention explains is not a convention mix-up: that failure is left to
    round-trip."""
    failing = [(p, r) for p, r in rows if r.status == "fail" and p.family == "convention"]
    if not failing:
        return None
    declared = declared_reading(target.conv)
    failed_dirs = tuple(sorted({p.needs for p, _ in failing}))
    found: dict[str, list[Identified] | None] = {}
    for direction, fn, identify in (("compose", target.compose_fn, identify_compose),
                                    ("decompose", target.decompose_fn, identify_decompose)):
        if fn is None:
            found[direction] = None
            continue
        cands = identify(target, rng)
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
            r.detail = "no other convention explains the failing outputs: see round-trip"
    return reading if reading is not None and reading.corrects(target.conv) else None


def _from_finding(target: Target, prop: FixedProperty, f: Finding) -> PropertyResult:
    if f.skip:
        return PropertyResult(prop.name, prop.family, target.seq, "skip", detail=f.skip)
    if not f.failures:
        note = f"note: {'; '.join(sorted(set(f.notes)))}" if f.notes else ""
        return PropertyResult(prop.name, prop.family, target.seq, "pass", f.max_error, detail=note, samples=f.samples)
    kind = _worst_kind([x.severity for x in f.failures])
    worst = max((x for x in f.failures if x.severity == kind), key=lambda x: x.error)  # ties: the first
    more = f" (and {len(f.failures) - 1} more{_kinds_note([x.severity for x in f.failures])})" \
        if len(f.failures) > 1 else ""
    errors = [x.error for x in f.failures] + ([f.max_error] if f.max_error is not None else [])
    repro = repro_snippet(target, worst.direction, np.asarray(worst.input, dtype=float))
    return PropertyResult(prop.name, prop.family, target.seq, "fail", max(errors),
                          counterexample(worst.input, worst.output, worst.error), worst.message + more, repro,
                          f.samples, severity=kind)
