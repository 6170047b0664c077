"""The engine: sweep each property over vectorised samples, then let Hypothesis shrink the worst
failure to a minimal counterexample.

Batched implementations get ``sweep`` samples per case (20,000 by default: over 1e5 matrices per
convention). Scalar implementations are timed on a pilot batch and get as many samples per case
as their ``budget`` (seconds per convention) allows, at least ``min_samples``.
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

from .. import oracle
from .cases import MATRIX_CASES, Case
from .catalogue import PROPERTIES, Probe, Property, split_policy_errors
from .fixed import FIXED_PROPERTIES, Finding, continuity
from .identify import Identified, identify_compose, identify_decompose
from .results import CheckReport, PropertyResult, counterexample
from .target import Target, load_target

__all__ = ["CheckOptions", "check", "check_convention", "default_seqs", "repro_snippet"]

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


def repro_snippet(target: Target, direction: str, x: np.ndarray) -> str:
    """A one-line Python reproduction: loads the target and calls it on the exact input bits."""
    arr = np.asarray(x, dtype=float)
    if target.degrees and direction == "compose":
        arr = np.degrees(arr)
    single_ndim = 2 if direction == "decompose" else 1
    fn = f"t.{direction}_fn"
    if arr.ndim == single_ndim:
        call = f"{fn}(x[None])" if target.batched else f"{fn}(x)"
    else:  # several inputs (e.g. neighbouring samples of a path)
        call = f"{fn}(x)" if target.batched else f"[{fn}(v) for v in x]"
    return (f"import numpy as np; from eulerlab.properties import load_target; "
            f"t = load_target({target.name!r}, seq={target.seq!r}); h = float.fromhex; "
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
        report.results += check_convention(target, opts, progress)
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
    """All properties for the target's one convention."""
    conv = target.conv
    rng = np.random.default_rng(opts.seed)
    cases: dict[tuple[str, str], Case] = {}
    for prop in PROPERTIES:
        table = prop.case_table()
        for name in prop.cases:
            case = table[name]
            if case.applies_to(conv):
                cases[(prop.kind, name)] = case
    calls = sum(1 for k, _ in cases if k == "matrix") + sum(2 for k, _ in cases if k == "angles")
    calls += len([c for p in PROPERTIES if p.name == "deterministic" for c in p.cases])
    n = _samples_per_case(target, opts, calls)
    params = {key: case.sample(conv, rng, n) for key, case in cases.items()}
    probes = {
        kind: Probe(target, {name: cases[(k, name)].build(conv, params[(k, name)])
                             for (k, name) in cases if k == kind})
        for kind in ("matrix", "angles")
    }
    results: list[PropertyResult] = []
    for prop in PROPERTIES:
        if progress:
            progress(f"{conv.seq} {prop.name}")
        skip = prop.applies(target)
        for name in prop.cases:
            case = prop.case_table()[name]
            label = f"{prop.name}[{name}]"
            if skip or not case.applies_to(conv):
                if not case.applies_to(conv):
                    continue
                results.append(PropertyResult(label, prop.family, conv.seq, "skip", detail=skip or ""))
                continue
            t1 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                errors = prop.measure(probes[prop.kind], name)
            results.append(_evaluate(target, prop, case, params[(prop.kind, name)], probes[prop.kind], name,
                                     errors, opts, time.perf_counter() - t1))
    _name_conventions(target, results, rng)
    for fixed in FIXED_PROPERTIES:
        if progress:
            progress(f"{conv.seq} {fixed.__name__}")
        results.append(_from_finding(target, fixed(target)))
    if progress:
        progress(f"{conv.seq} continuity")
    results.append(_from_finding(target, continuity(target, rng)))
    return results


def _evaluate(target: Target, prop: Property, case: Case, params: np.ndarray, probe: Probe, case_name: str,
              errors: np.ndarray, opts: CheckOptions, seconds: float) -> PropertyResult:
    conv = target.conv
    label = f"{prop.name}[{case.name}]"
    counted = errors[~(errors > prop.upper)]
    max_err = float(np.max(counted)) if counted.size else 0.0
    bad = prop.failing(errors)
    if not bad.any():
        return PropertyResult(label, prop.family, conv.seq, "pass", max_err, samples=len(errors), seconds=seconds,
                              detail=_pass_detail(prop, probe, case_name))
    worst = int(np.flatnonzero(bad)[np.argmax(np.where(np.isfinite(errors[bad]), errors[bad], np.inf))])
    best_params, err = _shrink(target, prop, case, params[worst], float(errors[worst]), opts)
    x = case.build(conv, best_params)
    direction = "decompose" if case.output == "matrix" else "compose"
    call = target.decompose(x) if direction == "decompose" else target.compose(x)
    detail = f"{int(bad.sum())} of {len(errors)} samples fail: {prop.description}"
    if call.errors[0]:
        detail += f"; it raised {call.errors[0]}"
    if prop.name == "lock-split":
        _, rule = split_policy_errors(conv, probe.call("decompose", case_name).values)
        detail += f"; most samples follow '{rule}', this one does not"
    if prop.family == "precision":
        detail += _ulps_detail(target, direction, x[0], call.values[0])
    cx = counterexample(x[0], call.values[0], err)
    return PropertyResult(label, prop.family, conv.seq, "fail", max_err if math.isfinite(max_err) else math.inf,
                          cx, detail, repro_snippet(target, direction, x[0]), len(errors), seconds)


def _pass_detail(prop: Property, probe: Probe, case_name: str) -> str:
    if prop.name == "lock-split":
        out = probe.call("decompose", case_name).values
        _, rule = split_policy_errors(probe.conv, np.where(np.isfinite(out), out, 0.0))
        return f"split policy: {rule}"
    return ""


def _ulps_detail(target: Target, direction: str, x: np.ndarray, out: np.ndarray) -> str:
    conv = target.conv
    if conv.n_axes != 3 or not np.isfinite(out).all():
        return ""
    from .. import rotations

    if direction == "compose":
        ulps = oracle.matrix_error_ulps(out, oracle.compose_exact(x.tolist(), conv))
        return f"; {ulps:.1f} ulps of 1 from the mpmath oracle"
    ulps = oracle.matrix_error_ulps(rotations.compose(out, conv), oracle.compose_exact(oracle_angles(x, conv), conv))
    return f"; the decomposed rotation is {ulps:.1f} ulps of 1 from the exact one"


def oracle_angles(matrix: np.ndarray, conv: object) -> list[float]:
    return [float(v) for v in oracle.decompose_exact(matrix, conv)]  # type: ignore[arg-type]


def _single_error(target: Target, prop: Property, case: Case, p: tuple[float, ...]) -> float:
    x = case.build(target.conv, np.asarray(p, dtype=float)[None])
    probe = Probe(target, {case.name: x})
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        return float(prop.measure(probe, case.name)[0])


def _shrink(target: Target, prop: Property, case: Case, worst: np.ndarray, worst_err: float,
            opts: CheckOptions) -> tuple[np.ndarray, float]:
    """The simplest failing parameters Hypothesis finds (shrinking toward locks and boundary
    values), else the sweep's worst sample. Population properties (lock-split) keep the sweep's."""
    if prop.name == "lock-split":
        return worst, worst_err

    costly = _Costly(target)

    def fails(p: tuple[float, ...]) -> bool:
        costly.check()
        e = _single_error(target, prop, case, p)
        return not e <= prop.threshold and not e > prop.upper

    cfg = settings(max_examples=opts.shrink_examples, database=None, deadline=None, derandomize=True,
                   phases=[Phase.generate, Phase.shrink], suppress_health_check=list(HealthCheck))
    try:
        found = find(case.strategy(target.conv), fails, settings=cfg)
    except (NoSuchExample, Unsatisfiable, Flaky, _StopShrinking):  # Flaky: the implementation is not deterministic
        return worst, worst_err
    arr = np.asarray(found, dtype=float)
    return arr, _single_error(target, prop, case, found)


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


def _name_conventions(target: Target, results: list[PropertyResult], rng: np.random.Generator) -> None:
    """Name the convention a failing convention property really implements. A decompose that no
    convention explains is not a convention mix-up: that failure is left to round-trip."""
    for r in results:
        if r.status != "fail" or r.family != "convention":
            continue
        is_compose = r.name.startswith("compose")
        found = (identify_compose if is_compose else identify_decompose)(target, rng)
        declared = Identified(target.seq, tuple(range(target.conv.n_axes)), False, "radians")
        if declared in found:  # the declared convention explains the probes: not a mix-up
            found = []
        if found:
            r.detail = found[0].describe(target.conv) + ". " + r.detail
        elif is_compose:
            r.detail = "matches none of the 24 sequences x argument orders x transpose x degrees. " + r.detail
        else:  # not a convention mix-up: round-trip reports these rows
            r.status, r.max_error, r.counterexample, r.repro = "pass", None, None, None
            r.detail = "no other convention explains the failing outputs: see round-trip"


def _from_finding(target: Target, f: Finding) -> PropertyResult:
    if f.skip:
        return PropertyResult(f.name, f.family, target.seq, "skip", detail=f.skip)
    if not f.failures:
        note = f"note: {'; '.join(sorted(set(f.notes)))}" if f.notes else ""
        return PropertyResult(f.name, f.family, target.seq, "pass", f.max_error, detail=note, samples=f.samples)
    x, out, msg = f.failures[0]
    more = f" (and {len(f.failures) - 1} more)" if len(f.failures) > 1 else ""
    arr = np.asarray(x, dtype=float)
    direction = "compose" if msg.startswith("compose") else "decompose"
    repro = repro_snippet(target, direction, arr)
    err = f.max_error if f.max_error is not None else math.inf
    return PropertyResult(f.name, f.family, target.seq, "fail", err, counterexample(x, out, err), msg + more,
                          repro, f.samples)

