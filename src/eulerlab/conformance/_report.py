"""Rendering a :class:`~eulerlab.properties._results.CheckReport`: rich terminal table, Markdown.

Every rendering leads with the root causes (when one cause explains many failures) and what is
still wrong under the identified convention, then the table as declared, then the failures; the
verdict counts failures per kind ("FAIL: 3 wrong, 12 imprecise, ...").

Rows that ran and rows that did not are counted apart ("3 of 120 run failed, 40 not run"): a
row not run is neither a pass nor a failure, and a check that found no failure but left rows unrun
is ``INCOMPLETE``, not ``PASS``; a check its deadline cut short says so, with what it cut and
why (``CheckReport.cut_short``). A failure's counterexample is shown only once it failed again
when re-run; one that did not is shown as not reproduced (flaky), with what each run gave.

Target and user text (names, details, error messages, notes) is escaped for the medium: visible
escapes for control and bidi characters on the terminal (:func:`eulerlab._text.printable`), and
inert Markdown (:func:`eulerlab._text.markdown_cell`)."""

from __future__ import annotations

import math
from collections import Counter, defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from rich.console import Console, Group
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from .._text import markdown_cell, markdown_code, printable
from ..io import atomic_write
from ..properties import FAMILIES, MARGINAL, SEVERITIES, WORST_FIRST, CheckReport, PropertyResult, RootCause

__all__ = ["ERROR_HEADER", "SummaryRow", "as_identified_rows", "checks_text", "counterexample_error", "fix_first",
           "markdown_line", "measured_line", "recorded_runs", "render", "root_cause_lines", "rows_text", "run_lines",
           "severity_text", "shown_failures", "summary_rows", "to_markdown", "verdict", "write_markdown"]

#: the error column: the worst error and, for a failure, how many times its bound that is
ERROR_HEADER = "worst error (x bound)"
#: float32's machine epsilon, 2^-23: the unit of float32-sized errors in reports
_F32_EPS = 2.0 ** -23
_STYLE = {"pass": "green", "fail": "bold red", "skip": "dim", "not-run": "bold yellow"}
#: merged rows take the first of these statuses found among their cases
_PRECEDENCE = ("fail", "not-run", "pass", "skip")


def _err(x: float | None) -> str:
    if x is None:
        return ""
    return "inf" if not math.isfinite(x) else f"{x:.2g}"


def _times(margin: float) -> str:
    """A failure's error over its bound, as the error column shows it: ``"2.4x"``, ``"3e+14x"``."""
    return "inf" if not math.isfinite(margin) else f"{margin:.2g}x"


class SummaryRow(NamedTuple):
    """One row of the summary table: a property merged across cases and, where the outcome is
    the same, across conventions."""

    family: str
    property: str
    seqs: str
    status: str
    severity: str
    error: str
    rows: str = ""


def summary_rows(results: CheckReport | list[PropertyResult]) -> list[SummaryRow]:
    """The summary table of a report (as declared) or of a list of rows: properties merged across
    cases and, when the outcome is the same, across conventions; ``severity`` is the worst kind
    among the merged failures (:data:`~.results.WORST_FIRST`), each counted as the report counts
    it (:meth:`~.results.CheckReport.counted_severity`: a declared failure a root cause explains is
    wrong). Every count a rendering gives is a count of these rows (:func:`checks_text`)."""
    if isinstance(results, CheckReport):
        return _summary(results.results, results.counted_severity)
    return _summary(results, lambda r: r.severity or "wrong")


def _summary(rows_in: list[PropertyResult], severity_of: Callable[[PropertyResult], str]) -> list[SummaryRow]:
    groups: dict[tuple[str, str], list[PropertyResult]] = defaultdict(list)
    for r in rows_in:
        groups[(r.family, r.name.split("[")[0])].append(r)
    rows = []
    for fam in FAMILIES:
        for (family, name), rs in groups.items():
            if family != fam:
                continue
            by_seq: dict[str, list[PropertyResult]] = defaultdict(list)
            for r in rs:
                by_seq[r.seq].append(r)
            status_of = {s: _combine([r.status for r in v]) for s, v in by_seq.items()}
            for status in _PRECEDENCE:
                seqs = [s for s, st in status_of.items() if st == status]
                if not seqs:
                    continue
                merged = [r for s in seqs for r in by_seq[s]]
                errs = [r.max_error for r in merged if r.max_error is not None]
                kinds = {severity_of(r) for r in merged if r.status == "fail"}
                severity = next((k for k in WORST_FIRST if k in kinds), "")
                label = ", ".join(seqs) if len(seqs) <= 6 else f"{len(seqs)} conventions"
                margins = [m for m in (r.margin for r in merged) if m is not None]
                error = _err(max(errs) if errs else None) + (f" ({_times(max(margins))})" if margins else "")
                rows.append(SummaryRow(family, name, label, status, severity, error, rows_text(merged)))
    return rows


def checks_text(rows: list[SummaryRow]) -> str:
    """What the table ``rows`` hold, counted: ``"16 checks: 1 failed, 5 passed, 10 skipped"`` (every
    status present, in the order failed, not run, passed, skipped; each row is one check)."""
    counts = Counter(r.status for r in rows)
    words = {"fail": "failed", "not-run": "not run", "pass": "passed", "skip": "skipped"}
    parts = [f"{counts[s]} {words[s]}" for s in _PRECEDENCE if counts[s]]
    return f"{len(rows)} check{'s' if len(rows) != 1 else ''}" + (f": {', '.join(parts)}" if parts else "")


def severity_text(rows: list[SummaryRow]) -> str:
    """The failing table ``rows`` per kind: ``"3 wrong, 1 fragile"`` (:data:`SEVERITIES` order)."""
    counts = Counter(r.severity for r in rows if r.status == "fail")
    return ", ".join(f"{counts[k]} {k}" for k in SEVERITIES if counts[k])


def _combine(statuses: list[str]) -> str:
    return next((s for s in _PRECEDENCE if s in statuses), "skip")


def rows_text(results: list[PropertyResult]) -> str:
    """What ran of ``results``: ``"3 of 120 run failed, 40 not run"``, ``"120 run"``,
    ``"none of 40 run"`` (empty for skips)."""
    ran = sum(r.rows_run or 0 for r in results if r.status != "skip")
    failed = sum(r.rows_failed or 0 for r in results if r.status == "fail")
    unrun = sum(r.rows_not_run for r in results if r.status != "skip")
    if not ran and not unrun:
        return ""
    if not ran:
        return f"none of {unrun} run"
    text = f"{failed} of {ran} run failed" if failed else f"{ran} run"
    return text + (f", {unrun} not run" if unrun else "")


def _causes_by_seq(report: CheckReport) -> dict[str, list[RootCause]]:
    out: dict[str, list[RootCause]] = defaultdict(list)
    for c in report.root_causes:
        out[c.seq].append(c)
    return out


def _reading_of(causes: list[RootCause]) -> str:
    """The sequence the re-run ran under (its rows' ``seq``)."""
    return next((c.convention for c in causes if c.convention is not None), causes[0].seq)


def _reading_label(causes: list[RootCause]) -> str:
    """The whole reading, named fully: ``"xyz, transposed"``."""
    return next((c.reading for c in causes if c.reading), _reading_of(causes))


def as_identified_rows(report: CheckReport, seq: str) -> list[PropertyResult]:
    """The re-run's rows for the declared convention ``seq`` (empty without a root cause there)."""
    causes = _causes_by_seq(report).get(seq)
    if not causes:
        return []
    reading = _reading_of(causes)
    return [r for r in report.as_identified if r.seq == reading]


def root_cause_lines(report: CheckReport) -> list[str]:
    """Plain-text lines: each root cause, what it explains, and what is still wrong under the
    identified reading (empty without a root cause). Counts are of table rows (checks), as in the
    table of each reading."""
    lines = []
    for seq, causes in _causes_by_seq(report).items():
        for c in causes:
            where = "" if c.direction == "both" else f" ({c.direction})"
            lines.append(f"[{seq}] {c.kind}{where}: {c.detail}")
        families = causes[0].families
        declared = _summary([r for r in report.results if r.seq == seq], report.counted_severity)
        failed = [r for r in declared if r.status == "fail"]
        rerun = summary_rows(as_identified_rows(report, seq))
        still = [r for r in rerun if r.status == "fail"]
        still_names = {r.property for r in still}
        explained = [r for r in failed if r.property not in still_names]  # they pass when read as identified
        whole = f"; whole families: {', '.join(families)}" if families else ""
        lines.append(f"[{seq}] this explains {len(explained)} of the {len(failed)} failing checks as declared{whole}")
        label = _reading_label(causes)
        if still:
            names = ", ".join(f"{r.property} ({r.severity}, {r.error or 'no error measured'})" for r in still[:6])
            more = f", ... ({len(still) - 6} more)" if len(still) > 6 else ""
            lines.append(f"[{seq}] read as {label}: {len(still)} checks still fail ({severity_text(still)}): "
                         f"{names}{more}; {checks_text(rerun)}")
        else:
            lines.append(f"[{seq}] read as {label}: no check fails ({checks_text(rerun)})")
    return lines


def fix_first(report: CheckReport) -> list[str]:
    """What to fix, in order, one line each: every root cause first (one change mends the failures
    it explains), then the failing checks left (those of the identified reading where there is a
    root cause), worst kind first (:data:`~.results.WORST_FIRST`), the furthest over its bound
    first within a kind, the marginal ones (under :data:`~.results.MARGINAL` times their bound)
    last: ``"round-trip [ZYX] (wrong): worst error 0.0019, 1.9e+03x its bound 1e-06"`` (a fixed-input
    property, which has no bound, says what went wrong instead)."""
    lines = []
    for seq, causes in _causes_by_seq(report).items():
        kinds = ", ".join(dict.fromkeys(c.kind for c in causes))
        lines.append(f"[{seq}] root cause ({kinds}): {causes[0].detail}: declare it as \"{_reading_label(causes)}\" "
                     f"or change the code to the declared {seq}")
    worst: dict[tuple[str, str], PropertyResult] = {}
    for r in shown_failures(report):
        key = (r.name.split("[")[0], r.seq)
        if key not in worst or (r.margin or math.inf) > (worst[key].margin or math.inf):
            worst[key] = r
    kind_rank = {k: n for n, k in enumerate(WORST_FIRST)}
    order = sorted(worst.items(), key=lambda item: (item[1].marginal, kind_rank.get(item[1].severity or "wrong", 0),
                                                    -(item[1].margin if item[1].margin is not None else math.inf)))
    for (name, seq), r in order:
        marginal = ", marginal" if r.marginal else ""
        if r.bound is None:  # a fixed-input property: what went wrong, in its words
            what = r.detail.split(" (and ")[0]
        else:
            what = f"worst error {_err(r.max_error)}" + (f", {_times(r.margin)} its bound {r.bound:.2g}"
                                                        if r.margin is not None else "")
        lines.append(f"{name} [{seq}] ({r.severity}{marginal}): {what}")
    return lines


def verdict(report: CheckReport) -> str:
    """``PASS: 16 checks: 6 passed, 10 skipped`` or ``FAIL: 3 wrong, 1 fragile (16 checks: 4 failed,
    12 passed)``: counts of the summary table's rows (:func:`summary_rows`, kinds as
    :meth:`~.results.CheckReport.counted_severity` says), plus the root causes and what fails
    under the identified reading."""
    rows = summary_rows(report)
    unrun = _unrun_text(report)
    if not report.failed and not any(r.status == "fail" for r in report.as_identified):
        if unrun:
            return f"INCOMPLETE: no check failed ({checks_text(rows)}), but {unrun}"
        return f"PASS: no check failed ({checks_text(rows)})"
    text = f"FAIL: {severity_text(rows) or 'nothing'} ({checks_text(rows)})" + (f"; {unrun}" if unrun else "")
    for seq, causes in _causes_by_seq(report).items():
        kinds = ", ".join(dict.fromkeys(c.kind for c in causes))
        still = [r for r in summary_rows(as_identified_rows(report, seq)) if r.status == "fail"]
        text += f"; root cause [{seq}]: {kinds}; read as {_reading_label(causes)}: " + (
            severity_text(still) if still else "no check fails")
    return text


def _unrun_text(report: CheckReport) -> str:
    """``"40 inputs of 5 property checks were not run (2 checks not at all)"``; empty when
    everything ran."""
    rows = report.not_run
    if not rows:
        return ""
    inputs = sum(r.rows_not_run for r in rows)
    whole = sum(1 for r in rows if r.status == "not-run")
    at_all = f" ({whole} check{'s' if whole != 1 else ''} not at all)" if whole else ""
    cut = "; the check's deadline cut it short (see cut short)" if report.cut_short else ""
    return f"{inputs} inputs of {len(rows)} property check{'s' if len(rows) != 1 else ''} were not run{at_all}{cut}"


def shown_failures(report: CheckReport) -> list[PropertyResult]:
    """The failures to show in detail: on conventions with a root cause, those of the re-run
    under the identified convention (the declared ones mostly repeat the cause), else the
    declared failures; the marginal ones (under :data:`~.results.MARGINAL` times their bound) last."""
    causes = _causes_by_seq(report)
    out = []
    for seq in report.seqs:
        if seq in causes:
            out += [r for r in as_identified_rows(report, seq) if r.status == "fail"]
        else:
            out += [r for r in report.failed if r.seq == seq]
    return [r for r in out if not r.marginal] + [r for r in out if r.marginal]


def measured_line(r: PropertyResult) -> str:
    """What a finding measured: ``"worst error 0.38 over 300 samples (281 failed), 3.8e+05x its
    bound 1e-06"``; float32-sized errors also in float32 epsilons. The samples are the finding's
    own (a slow target under a time budget gets few, and its worst error is a lower bound)."""
    text = f"worst error {_err(r.max_error)}{_f32(r.max_error)} over {r.samples:,} samples"
    if r.rows_failed:
        text += f" ({r.rows_failed:,} failed)"
    margin = r.margin
    if margin is not None:
        text += f", {_times(margin)} its bound {r.bound:.2g}" + (" (marginal)" if r.marginal else "")
    return text


def counterexample_error(r: PropertyResult) -> str:
    """The counterexample's own error, named as such (it is the minimal input's, often below the
    worst error: shrinking keeps the input simple, not the error large)."""
    cx = r.counterexample or {}
    error = cx.get("error")
    if not isinstance(error, (int, float)):
        return ""
    return f"error at this counterexample: {_err(float(error))}{_f32(float(error))}"


def _f32(x: float | None) -> str:
    """`` (= 0.26 float32 eps)`` for an error of float32's size (1e-10 .. 1e-5), else empty."""
    if x is None or not 1e-10 <= x <= 1e-5:
        return ""
    return f" (= {x / _F32_EPS:.2g} float32 eps)"


def _title(report: CheckReport, r: PropertyResult) -> str:
    rerun = any(r is x for x in report.as_identified)
    marginal = ", marginal" if r.marginal else ""
    return f"{'as identified: ' if rerun else ''}{r.name} [{r.seq}] ({r.severity}{marginal})"


def render(report: CheckReport, console: Console, *, max_failures: int = 12) -> None:
    """Print the root causes (if any), the summary table (a failing row's status is its kind of
    failure), then each failure worth showing (see :func:`shown_failures`: the marginal ones last,
    under their own heading) with its counterexample and reproduction, and the verdict. User text
    (the target's name, details, counterexamples, notes) is printed as is, never as markup, with
    control and bidi characters as visible escapes (:func:`eulerlab._text.printable`)."""
    lines = root_cause_lines(report)
    if lines:
        console.print(Panel(Group(*(_text(line) for line in lines)), title=Text("root cause", style="bold red"),
                            title_align="left"))
    n = len(report.seqs)
    limits = f", {report.limits}" if report.limits else ""
    table = Table(title=_text(f"eulerlab check {report.target}  ({n} convention{'s' if n != 1 else ''}{limits}; "
                              f"{report.seconds:.1f} s)"))
    for col in ("family", "property", "convention", "status", ERROR_HEADER, "rows"):
        table.add_column(col)
    for row in summary_rows(report):  # a failure's status is its kind (wrong, imprecise, ...): 80 columns fit
        status = row.severity if row.status == "fail" else row.status
        table.add_row(_text(row.family), _text(row.property), _text(row.seqs),
                      _text(status, _STYLE.get(row.status, "")), _text(row.error), _text(row.rows))
    console.print(table)
    shown = shown_failures(report)
    for k, r in enumerate(shown[:max_failures]):
        if r.marginal and (k == 0 or not shown[k - 1].marginal):
            console.print(Text(f"marginal: under {MARGINAL:g}x their bound (fix the others first)", style="bold"))
        console.print(_failure_panel(report, r))
    if len(shown) > max_failures:
        console.print(Text(f"... and {len(shown) - max_failures} more failures (see --json for all)"))
    with_cause = _causes_by_seq(report)
    hidden = sum(1 for r in report.failed if r.seq in with_cause)
    if hidden:
        console.print(Text(f"{hidden} failures as declared follow from the root cause above: they are in the table "
                           "and in --json"))
    for note in report.notes:
        console.print(_text(note, "yellow"), soft_wrap=True)
    for line in report.cut_short:
        console.print(_text(f"cut short: {line}", "bold yellow"), soft_wrap=True)
    text = printable(verdict(report))
    head, _, rest = text.partition(":")
    style = {"FAIL": "bold red", "INCOMPLETE": "bold yellow"}.get(head, "bold green")
    console.print(Text.assemble((head, style), ":" + rest))


def _text(text: object, style: str = "") -> Text:
    """Plain text for the terminal: no markup, control and bidi characters as visible escapes."""
    return Text(printable(text), style=style)


def recorded_runs(flaky: dict[str, object]) -> list[dict[str, object]]:
    """The runs recorded in a ``not_reproduced`` record (``[]`` when there are none)."""
    runs = flaky.get("runs")
    return [run for run in runs if isinstance(run, dict)] if isinstance(runs, list) else []


def run_lines(runs: list[dict[str, object]]) -> list[str]:
    """One line per run of a counterexample that did not reproduce."""
    names = ("first run", "re-run")
    return [f"{names[min(k, 1)]}: " + ", ".join(f"{key} {value}" for key, value in run.items() if value is not None)
            for k, run in enumerate(runs)]


def _failure_panel(report: CheckReport, r: PropertyResult) -> Panel:
    parts: list[Text | str] = [_text(r.detail), _text(measured_line(r), "bold")]
    cx = r.counterexample or {}
    if cx:
        parts.append(_text(f"counterexample: {cx.get('input')}", "cyan"))
        parts.append(_text(f"exact bits:     {cx.get('input_hex')}", "dim"))
        parts.append(_text(f"output:         {cx.get('output')}"))
        parts.append(_text(counterexample_error(r)))
        if r.confirmation == "not re-run":
            parts.append(_text("not confirmed: the re-run could not be made", "yellow"))
    flaky = r.not_reproduced
    if flaky:
        parts.append(_text(f"not reproduced (flaky): {flaky.get('input')}", "yellow"))
        parts.append(_text(f"exact bits:     {flaky.get('input_hex')}", "dim"))
        parts += [_text(line) for line in run_lines(recorded_runs(flaky))]
    if r.repro:
        parts.append(Text("reproduce:" if not flaky else "call it again:", style="bold"))
        parts.append(_text(r.repro, "dim"))
    return Panel(Group(*parts), title=Text.assemble((r.family, "red"), f" {printable(_title(report, r))}"),
                 title_align="left")


def _markdown_failure(report: CheckReport, r: PropertyResult, note: str = "") -> list[str]:
    cx = r.counterexample or {}
    lines = [f"### {markdown_cell(r.family)}: {markdown_line(_title(report, r))}", "",
             markdown_cell(r.detail) + note, "", f"- {markdown_cell(measured_line(r))}"]
    if cx:
        lines += [f"- counterexample: {markdown_code(cx.get('input'))}",
                  f"- exact bits: {markdown_code(cx.get('input_hex'))}",
                  f"- output: {markdown_code(cx.get('output'))}; {markdown_cell(counterexample_error(r))}"]
        if r.confirmation == "not re-run":
            lines.append("- not confirmed: the re-run could not be made")
    if r.not_reproduced:
        flaky = r.not_reproduced
        lines += [f"- not reproduced (flaky): {markdown_code(flaky.get('input'))}",
                  f"- exact bits: {markdown_code(flaky.get('input_hex'))}",
                  *(f"- {markdown_cell(line)}" for line in run_lines(recorded_runs(flaky)))]
    if r.repro:
        lines += ["", *_fenced(r.repro)]
    lines.append("")
    return lines


def _fenced(code: str) -> list[str]:
    """A fenced Python block that no backtick run in ``code`` can close early (control and bidi
    characters as visible escapes; inside a fence Markdown renders HTML as text)."""
    text = printable(code)
    ticks = "`" * max(3, _longest_run(text, "`") + 1)
    return [f"{ticks}python", text, ticks]


def _longest_run(text: str, ch: str) -> int:
    best = run = 0
    for c in text:
        run = run + 1 if c == ch else 0
        best = max(best, run)
    return best


def _markdown_table(rows: list[SummaryRow]) -> list[str]:
    lines = [f"| family | property | convention | status | severity | {ERROR_HEADER} | rows |",
             "|---|---|---|---|---|---|---|"]
    return lines + ["| " + " | ".join(markdown_cell(c) for c in r) + " |" for r in rows]


def to_markdown(report: CheckReport) -> str:
    """The root causes, the verdict, the summary table and the failures as Markdown (failures
    under an identified convention first; declared failures a root cause explains are marked).
    Target and user text is inert there (see :func:`eulerlab._text.markdown_cell`)."""
    lines = [f"# eulerlab check {markdown_cell(report.target)}", ""]
    todo = fix_first(report)
    if todo:
        lines += ["## What to fix first", "", *(f"{k}. {markdown_line(line)}" for k, line in enumerate(todo, 1)), ""]
    causes = root_cause_lines(report)
    if causes:
        lines += ["## Root causes", "", *(f"- {markdown_line(line)}" for line in causes), ""]
    lines += [f"**{markdown_cell(verdict(report))}**", "", *_markdown_table(summary_rows(report))]
    rerun_failed = [r for r in report.as_identified if r.status == "fail"]
    if rerun_failed:
        lines += ["", "## Failures under the identified convention", ""]
        for r in rerun_failed:
            lines += _markdown_failure(report, r)
    if report.failed:
        lines += ["", "## Failures" + (" as declared" if report.root_causes else ""), ""]
    for r in report.failed:
        cause = report.explained_by(r)
        lines += _markdown_failure(report, r, f" (follows from the root cause: {cause.kind})" if cause else "")
    lines += [f"- {markdown_cell(n)}" for n in report.notes]
    if report.cut_short:
        lines += ["", "## Cut short", "", *(f"- {markdown_cell(line)}" for line in report.cut_short)]
    return "\n".join(lines) + "\n"


def markdown_line(line: str) -> str:
    """A line of eulerlab's own wording with its ``[SEQ]`` tags, as inert Markdown (brackets
    not followed by ``(`` or ``[`` make no link: they are shown as they are)."""
    return markdown_cell(line).replace("\\[", "[").replace("\\]", "]").replace("](", "]\\(").replace("][", "]\\[")


def write_markdown(report: CheckReport, path: str | Path) -> Path:
    """Write :func:`to_markdown` to ``path``, atomically; returns the path."""
    return atomic_write(path, to_markdown(report))
