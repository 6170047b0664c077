"""Rendering a :class:`~eulerlab.properties.results.CheckReport`: rich terminal table, Markdown.

Every rendering leads with the root causes (when one cause explains many failures) and what is
still wrong under the identified convention, then the table as declared, then the failures; the
verdict counts failures per kind ("FAIL: 3 wrong, 12 imprecise, ...")."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path
from typing import NamedTuple

from rich.console import Console, Group
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from .._output import atomic_write
from .catalogue import FAMILIES
from .results import WORST_FIRST, CheckReport, PropertyResult, RootCause

__all__ = ["SummaryRow", "as_identified_rows", "render", "root_cause_lines", "shown_failures", "summary_rows",
           "to_markdown", "verdict", "write_markdown"]

_STYLE = {"pass": "green", "fail": "bold red", "skip": "dim"}


def _err(x: float | None) -> str:
    if x is None:
        return ""
    return "inf" if not math.isfinite(x) else f"{x:.2g}"


class SummaryRow(NamedTuple):
    """One row of the summary table: a property merged across cases and, where the outcome is
    the same, across conventions."""

    family: str
    property: str
    seqs: str
    status: str
    severity: str
    error: str


def summary_rows(results: CheckReport | list[PropertyResult]) -> list[SummaryRow]:
    """The summary table of a report (as declared) or of a list of rows: properties merged across
    cases and, when the outcome is the same, across conventions; ``severity`` is the worst kind
    among the merged failures (:data:`~.results.WORST_FIRST`)."""
    rows_in = results.results if isinstance(results, CheckReport) else results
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
            for status in ("fail", "pass", "skip"):
                seqs = [s for s, st in status_of.items() if st == status]
                if not seqs:
                    continue
                errs = [r.max_error for s in seqs for r in by_seq[s] if r.max_error is not None]
                kinds = {r.severity for s in seqs for r in by_seq[s] if r.status == "fail"}
                severity = next((k for k in WORST_FIRST if k in kinds), "")
                label = ", ".join(seqs) if len(seqs) <= 6 else f"{len(seqs)} conventions"
                rows.append(SummaryRow(family, name, label, status, severity, _err(max(errs) if errs else None)))
    return rows


def _combine(statuses: list[str]) -> str:
    if "fail" in statuses:
        return "fail"
    return "pass" if "pass" in statuses else "skip"


def _counts(report: CheckReport, rows: list[PropertyResult] | None = None) -> str:
    """``3 wrong, 1 fragile``: of ``rows``, or of the declared failures (None)."""
    counts = report.severity_counts(rows)
    return ", ".join(f"{n} {k}" for k, n in counts.items() if n)


def _causes_by_seq(report: CheckReport) -> dict[str, list[RootCause]]:
    out: dict[str, list[RootCause]] = defaultdict(list)
    for c in report.root_causes:
        out[c.seq].append(c)
    return out


def _reading_of(causes: list[RootCause]) -> str:
    return next((c.convention for c in causes if c.convention is not None), causes[0].seq)


def as_identified_rows(report: CheckReport, seq: str) -> list[PropertyResult]:
    """The re-run's rows for the declared convention ``seq`` (empty without a root cause there)."""
    causes = _causes_by_seq(report).get(seq)
    if not causes:
        return []
    reading = _reading_of(causes)
    return [r for r in report.as_identified if r.seq == reading]


def root_cause_lines(report: CheckReport) -> list[str]:
    """Plain-text lines: each root cause, what it explains, and what is still wrong under the
    identified convention (empty without a root cause)."""
    lines = []
    for seq, causes in _causes_by_seq(report).items():
        for c in causes:
            where = "" if c.direction == "both" else f" ({c.direction})"
            lines.append(f"[{seq}] {c.kind}{where}: {c.detail}")
        families = causes[0].families
        failed = [r for r in report.failed if r.seq == seq]
        reading = _reading_of(causes)
        rerun = as_identified_rows(report, seq)
        still = [r for r in rerun if r.status == "fail"]
        still_names = {r.name for r in still}
        explained = [r for r in failed if r.name not in still_names]  # they pass when read as identified
        whole = f"; whole families: {', '.join(families)}" if families else ""
        lines.append(f"[{seq}] this explains {len(explained)} of the {len(failed)} failing checks as declared{whole}")
        if still:
            names = ", ".join(f"{r.name} ({r.severity}, {_err(r.max_error)})" for r in still[:6])
            more = f", ... ({len(still) - 6} more)" if len(still) > 6 else ""
            lines.append(f"[{seq}] read as {reading}, {len(still)} of {len(rerun)} checks still fail "
                         f"({_counts(report, still)}): {names}{more}")
        else:
            lines.append(f"[{seq}] read as {reading}, every property passes ({len(rerun)} checks)")
    return lines


def verdict(report: CheckReport) -> str:
    """``PASS: 0 of N property checks failed`` or ``FAIL: 3 wrong, 1 fragile (4 of N property
    checks failed)`` (kinds as :meth:`~.results.CheckReport.counted_severity` says), plus the root
    causes and what fails under the identified convention."""
    failed = report.failed
    if not failed and not any(r.status == "fail" for r in report.as_identified):
        return f"PASS: 0 of {len(report.results)} property checks failed"
    text = (f"FAIL: {_counts(report) or 'nothing'} ({len(failed)} of {len(report.results)} property "
            "checks failed)")
    for seq, causes in _causes_by_seq(report).items():
        kinds = ", ".join(dict.fromkeys(c.kind for c in causes))
        still = [r for r in as_identified_rows(report, seq) if r.status == "fail"]
        text += f"; root cause [{seq}]: {kinds}; read as {_reading_of(causes)}: " + (
            _counts(report, still) if still else "all pass")
    return text


def shown_failures(report: CheckReport) -> list[PropertyResult]:
    """The failures to show in detail: on conventions with a root cause, those of the re-run
    under the identified convention (the declared ones mostly repeat the cause), else the
    declared failures."""
    causes = _causes_by_seq(report)
    out = []
    for seq in report.seqs:
        if seq in causes:
            out += [r for r in as_identified_rows(report, seq) if r.status == "fail"]
        else:
            out += [r for r in report.failed if r.seq == seq]
    return out


def _title(report: CheckReport, r: PropertyResult) -> str:
    rerun = any(r is x for x in report.as_identified)
    return f"{'as identified: ' if rerun else ''}{r.name} [{r.seq}] ({r.severity})"


def render(report: CheckReport, console: Console, *, max_failures: int = 12) -> None:
    """Print the root causes (if any), the summary table (a failing row's status is its kind of
    failure), then each failure worth showing (see :func:`shown_failures`) with its
    counterexample and reproduction, and the verdict. User text
    (the target's name, details, counterexamples, notes) is printed as is, never as markup."""
    lines = root_cause_lines(report)
    if lines:
        console.print(Panel(Group(*(Text(line) for line in lines)), title=Text("root cause", style="bold red"),
                            title_align="left"))
    table = Table(title=Text(f"eulerlab check {report.target}  ({len(report.seqs)} convention(s), "
                             f"{report.seconds:.1f} s)"))
    for col in ("family", "property", "convention", "status", "worst error"):
        table.add_column(col)
    for row in summary_rows(report):  # a failure's status is its kind (wrong, imprecise, ...): 80 columns fit
        status = row.severity if row.status == "fail" else row.status
        table.add_row(Text(row.family), Text(row.property), Text(row.seqs), Text(status, style=_STYLE[row.status]),
                      Text(row.error))
    console.print(table)
    shown = shown_failures(report)
    for r in shown[:max_failures]:
        console.print(_failure_panel(report, r))
    if len(shown) > max_failures:
        console.print(Text(f"... and {len(shown) - max_failures} more failures (see --json for all)"))
    with_cause = _causes_by_seq(report)
    hidden = sum(1 for r in report.failed if r.seq in with_cause)
    if hidden:
        console.print(Text(f"{hidden} failures as declared follow from the root cause above: they are in the table "
                           "and in --json"))
    for note in report.notes:
        console.print(Text(note, style="yellow"), soft_wrap=True)
    text = verdict(report)
    head, _, rest = text.partition(":")
    console.print(Text.assemble((head, "bold red" if head == "FAIL" else "bold green"), ":" + rest))


def _failure_panel(report: CheckReport, r: PropertyResult) -> Panel:
    parts: list[Text | str] = [Text(r.detail)]
    cx = r.counterexample or {}
    if cx:
        parts.append(Text(f"counterexample: {cx.get('input')}", style="cyan"))
        parts.append(Text(f"exact bits:     {cx.get('input_hex')}", style="dim"))
        parts.append(Text(f"output:         {cx.get('output')}   error: {cx.get('error')}"))
    if r.repro:
        parts.append(Text("reproduce:", style="bold"))
        parts.append(Text(r.repro, style="dim"))
    return Panel(Group(*parts), title=Text.assemble((r.family, "red"), f" {_title(report, r)}"), title_align="left")


def _markdown_failure(report: CheckReport, r: PropertyResult, note: str = "") -> list[str]:
    cx = r.counterexample or {}
    lines = [f"### {r.family}: {_title(report, r)}", "", r.detail + note, ""]
    if cx:
        lines += [f"- counterexample: `{cx.get('input')}`", f"- exact bits: `{cx.get('input_hex')}`",
                  f"- output: `{cx.get('output')}`, error {cx.get('error')}"]
    if r.repro:
        lines += ["", "```python", r.repro, "```"]
    lines.append("")
    return lines


def _markdown_table(rows: list[SummaryRow]) -> list[str]:
    lines = ["| family | property | convention | status | severity | worst error |", "|---|---|---|---|---|---|"]
    return lines + [f"| {r.family} | {r.property} | {r.seqs} | {r.status} | {r.severity} | {r.error} |" for r in rows]


def to_markdown(report: CheckReport) -> str:
    """The root causes, the verdict, the summary table and the failures as Markdown (failures
    under an identified convention first; declared failures a root cause explains are marked)."""
    lines = [f"# eulerlab check {report.target}", ""]
    causes = root_cause_lines(report)
    if causes:
        lines += ["## Root causes", "", *(f"- {line}" for line in causes), ""]
    lines += [f"**{verdict(report)}**", "", *_markdown_table(summary_rows(report))]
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
    lines += [f"- {n}" for n in report.notes]
    return "\n".join(lines) + "\n"


def write_markdown(report: CheckReport, path: str | Path) -> Path:
    """Write :func:`to_markdown` to ``path``, atomically; returns the path."""
    return atomic_write(path, to_markdown(report))
