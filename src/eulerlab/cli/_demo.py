"""``eulerlab demo``: the three use cases end to end in under two minutes, written up as an HTML report.

1. validate: the seed notes' own formulas (:mod:`eulerlab.examples.notes_formula`), scipy (all 24
   conventions) and one other installed library, each with its round-trip error against
   distance to the lock;
2. fit: the notes' printed XZ matrix, and a noisy 100 Hz series whose pitch passes through +90 deg;
3. explore: the emcee posterior of one noisy matrix 0.003 rad from the lock.

The report (``index.html`` with the figures inlined, the PNGs and ``report.json``) goes to ``out``;
its paths are checked before the demo starts, and every file is written atomically.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from rich.console import Console
from rich.table import Table
from rich.text import Text

from .. import ambiguity, compose, decompose
from ..conformance import HtmlReport
from ..examples.notes_formula import XZ_MATRIX as NOTES_XZ_MATRIX
from ..io import check_outputs, say
from ._progress import progress_bar

if TYPE_CHECKING:
    from ..properties import CheckOptions, CheckReport, LockProfile

__all__ = ["NOTES_TARGET", "OTHER_LIBRARIES", "DemoResult", "run_demo"]

#: The seed notes' formulas, as a target for the suites.
NOTES_TARGET = "eulerlab.examples.notes_formula"
#: Libraries tried, in this order, as the demo's "one other installed library".
OTHER_LIBRARIES = ("transforms3d", "pytransform3d", "spatialmath", "numpy-quaternion", "pyglm", "jaxlie")
_OTHER_SEQS = ("ZYX", "ZXZ", "xyz")


@dataclass
class DemoResult:
    """What the demo ran: the report's path, each check's exit status and the seconds it took."""

    index: Path
    checked: dict[str, int] = field(default_factory=dict)
    """Exit status of each check (1: some property failed)."""
    seconds: float = 0.0


def _other_library(requested: str | None) -> str | None:
    from .. import adapters

    candidates = [requested] if requested else list(OTHER_LIBRARIES)
    for name in candidates:
        try:
            adapters.load(name)
            return name
        except adapters.MissingLibrary:
            if requested:
                raise
    return None


def _check(name: str, seqs: Sequence[str] | None, options: CheckOptions,
           step: Callable[[str], None]) -> tuple[CheckReport, list[LockProfile | None]]:
    from ..properties import check, load_target, lock_profile

    target = load_target(name)
    report = check(target, seqs, options, progress=step)
    step(f"{name}: round-trip error near the lock")
    return report, [lock_profile(target, s) for s in report.seqs]


def _check_steps(name: str, seqs: Sequence[str] | None) -> int:
    """Progress steps of checking ``name`` on ``seqs`` (one per property and convention, and one for
    the lock profiles)."""
    from ..properties import default_seqs, load_target, steps_per_convention

    n = len(seqs) if seqs is not None else len(default_seqs(load_target(name)))
    return n * steps_per_convention() + 1  # the demo's libraries have matrix functions only


def _worst(report: CheckReport, family: str) -> float:
    errs = [r.max_error for r in report.failed if r.family == family and r.max_error is not None]
    return max(errs) if errs else 0.0


def _intro(report: CheckReport) -> str:
    """What to look for in each check of the demo."""
    failing = sorted(report.failed_families())
    if report.target == NOTES_TARGET:
        exact = max((r.max_error or 0.0 for r in report.results if r.name == "round-trip[exact-lock]"), default=0.0)
        return (
            "The notes' euler(alpha, theta, beta) = Rz(beta) Ry(theta) Rx(alpha) (extrinsic xyz), transcribed "
            "from the notes with their mistakes. Their expanded matrix prints r12 = sα cθ cβ − cα sβ where "
            "the product has sα sθ cβ − cα sβ, so compose returns no rotation (convention, validity). At the "
            "lock they set beta = 0 and alpha = atan2(r12, r13) for both signs of theta: at theta = −π/2 that "
            f"is off by π (round-trip error {exact:.2g} on exactly locked matrices; it must be "
            "atan2(−r12, −r13)). Testing the lock as |r31| == 1 also misses matrices one rounding away "
            "(continuity, precision), and asin(−r31) raises for |r31| a rounding above 1. Failing families: "
            + ", ".join(failing) + ".")
    if not failing:
        return "Every property passes."
    return (f"Failing families: {', '.join(failing)}; worst error per family: "
            + ", ".join(f"{f} {_worst(report, f):.2g}" for f in failing)
            + ". The figure shows where near the lock the round-trip error grows.")


def _xz_section(page: HtmlReport) -> str:
    from ..fitting import fit

    res = fit(NOTES_XZ_MATRIX, "XZ")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the 4-digit matrix is not quite orthogonal (the fit's point)
        direct = decompose(NOTES_XZ_MATRIX, "XZ", degrees=True)
    z_acos = math.degrees(math.acos(NOTES_XZ_MATRIX[0, 0]))
    x, z = np.degrees(res.angles)
    ex, ez = np.degrees(res.stderr)
    page.add_fit("The notes' XZ matrix (4 printed digits)", res, labels=["x", "z"],
                 truth=np.radians([[30.0, 15.0]]))
    rounding = math.sqrt(9 / 12) * 1e-4  # expected RSS of 9 entries rounded to 4 decimals
    misfit = NOTES_XZ_MATRIX - res.rotation
    i, j = np.unravel_index(np.argmax(np.abs(misfit)), (3, 3))
    page.add_text(
        f"Least squares on SO(3) gives x = {x:.4f} ± {ex:.2g} deg, z = {z:.4f} ± {ez:.2g} deg. The residual "
        f"{float(res.residual):.2g} is {float(res.residual) / rounding:.0f} times what rounding to 4 digits "
        f"explains; most of it is r{i + 1}{j + 1}: printed {NOTES_XZ_MATRIX[i, j]:+.4f}, fitted rotation "
        f"{res.rotation[i, j]:+.4f}. Reading single entries instead: decompose gives z = {direct[1]:.3f} deg (from "
        f"r12 and r11), the notes' z = acos(r11) gives {z_acos:.3f} deg and would give the same for z = "
        f"{-z_acos:.3f} deg: it loses the sign.")
    return f"x = {x:.3f} ± {ex:.2g} deg, z = {z:.3f} ± {ez:.2g} deg (notes: 30, 15)"


def _series_section(page: HtmlReport) -> str:
    from ..fitting import fit_series

    sigma = 0.003
    t = np.arange(0, 4, 0.01)
    truth = np.stack([0.4 + 0.3 * t, np.pi / 2 + 0.25 * np.sin(np.pi * (t - 2) / 4), -0.2 + 0.1 * np.sin(2 * t)], -1)
    m = compose(truth, "ZYX") + sigma * np.random.default_rng(11).standard_normal((len(t), 3, 3))
    s = fit_series(m, "ZYX", sigma=sigma, smooth=5, timestamps=t)
    comb_err = ambiguity.wrap((s.angles[:, 0] - s.angles[:, 2]) - (truth[:, 0] - truth[:, 2]))
    steps = np.abs(np.diff(s.angles[:, 0]))
    k = int(np.argmax(steps)) + 1
    page.add_series(f"A 100 Hz ZYX series through pitch = +90 deg, sigma = {sigma}", s, truth=truth)
    summary = (f"{len(t)} samples, {int(s.near_lock.sum())} flagged near the lock, largest yaw step "
               f"{math.degrees(steps[k - 1]):.3g} deg (where yaw's stderr is {math.degrees(s.fit.stderr[k, 0]):.3g} "
               f"deg), yaw - roll within {math.degrees(np.max(np.abs(comb_err))):.3g} deg of the truth")
    page.add_text(f"fit_series keeps the angles continuous through the lock, with no class-move jumps ({summary}). "
                  "Near the lock only yaw - roll is identified: yaw and roll individually wander within their "
                  "standard errors, which grow as 1 / (distance to the lock).")
    return summary


def _posterior_section(page: HtmlReport, seed: int) -> str:
    from ..fitting import posterior

    sigma, dist = 0.01, 0.003
    truth = np.array([0.4, np.pi / 2 - dist, -0.7])
    m = compose(truth, "ZYX") + sigma * np.random.default_rng(3).standard_normal((3, 3))
    post = posterior(m, "ZYX", sigma=sigma, n_samples=20_000, seed=seed)
    s = post.summary()
    ident = s["identifiable"]
    page.add_posterior(f"ZYX, {dist} rad from the lock, sigma = {sigma}", post, truth=truth)
    return (f"{ident['combination']} = {math.degrees(ident['mean']):.3f} ± {math.degrees(ident['sd']):.2g} deg "
            f"(truth {math.degrees(truth[0] - truth[2]):.3f}), middle sd {math.degrees(s['angles'][1]['sd']):.2g} "
            f"deg, ESS {ident['ess']:.0f}")


def run_demo(out: str | Path = "report", *, console: Console | None = None, other: str | None = None,
             budget: float = 4.0, samples: int | None = None, seed: int = 0) -> DemoResult:
    """Run the demo and write the report into ``out``; prints progress and a summary to ``console``.

    Args:
        out: the report directory (or a ``.html`` file name).
        console: where to print (default: a new rich console).
        other: the third-party library to check besides scipy (default: the first installed of
            :data:`OTHER_LIBRARIES`).
        budget: seconds per convention for the scalar implementations.
        samples: samples per case of every property of each check (None: what the budget allows
            for the scalar implementations, the whole sweep for the batched ones).
        seed: seed of the checks' samples and of the posterior's sampler (the demo's data are
            fixed): with ``samples``, two demos write the same findings.
    """
    from ..properties import CheckOptions

    console = console or Console()
    # before any work: the report's files must be writable (figure names are checked as written)
    check_outputs({"--out" if role == "page" else f"--out ({role})": p for role, p in HtmlReport.paths(
        out, option="--out").items()})
    t0 = time.perf_counter()
    other_name = _other_library(other)
    plan: list[tuple[str, Sequence[str] | None]] = [(NOTES_TARGET, None), ("scipy", None)]
    if other_name is not None:
        from .. import adapters

        offered = adapters.load(other_name).conventions
        plan.append((other_name, [s for s in _OTHER_SEQS if s in offered] or list(offered)[:3]))
    page = HtmlReport("eulerlab demo", "the notes' formulas, scipy and " + (other_name or "no other library")
                      + " checked; fits; a posterior near gimbal lock")
    result = DemoResult(index=Path(out))
    summary = Table(title="eulerlab demo", show_header=False)
    with progress_bar(console) as bar:
        task = bar.add_task("demo", total=sum(_check_steps(n, s) for n, s in plan) + 4)

        def step(text: str) -> None:
            bar.update(task, advance=1, description=text)

        page.add_heading("Validate: the property suites", (
            "The notes' own formulas, scipy and one other library through the whole catalogue. Each failure "
            "comes with the minimal counterexample Hypothesis shrank it to, its exact bits and a one-line "
            "reproduction. The figures show the round-trip error against distance to the lock per convention."))
        sections: list[tuple[str, str]] = []
        options = CheckOptions(budget=budget, samples=samples, seed=seed)
        checked = [_check(name, seqs, options, step) for name, seqs in plan]
        page.add_conformance([report for report, _ in checked])
        for report, profiles in checked:
            page.add_check(report, profiles, intro=_intro(report))
            result.checked[report.target] = report.exit_code
            failing = sorted(report.failed_families())
            sections.append((f"check {report.target}", f"{len(report.seqs)} convention(s): " + (
                f"fails {', '.join(failing)}" if failing else "no check fails")))
        page.add_heading("Fit: least squares on SO(3)")
        step("fitting the notes' XZ matrix")
        sections.append(("fit notes' XZ", _xz_section(page)))
        step("fitting a series through the lock")
        sections.append(("series through lock", _series_section(page)))
        page.add_heading("Explore: the posterior near gimbal lock")
        step("sampling a near-lock posterior")
        sections.append(("posterior", _posterior_section(page, seed)))
        step("writing the report")
        result.index = page.write(out)
    for label, text in sections:
        summary.add_row(Text(label), Text(text))
    console.print(summary)
    if other_name is None:
        say(console, f"none of {', '.join(OTHER_LIBRARIES)} is installed: checked the notes and scipy only "
                     "(pip install 'eulerlab[thirdparty]')", style="yellow")
    result.seconds = time.perf_counter() - t0
    say(console, f"report: {result.index.resolve()}  ({result.seconds:.0f} s)")
    return result
