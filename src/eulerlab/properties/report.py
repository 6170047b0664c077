"""Rendering a :class:`~eulerlab.properties.results.CheckReport`: rich terminal table, Markdown."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

from rich.console import Console, Group
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from .._output import atomic_write
from .catalogue import FAMILIES
from .results import CheckReport, PropertyResult

__all__ = ["render", "summary_rows", "to_markdown", "write_markdown"]

_STYLE = {"pass": "green", "fail": "bold red", "skip": "dim"}


def _err(x: float | None) -> str:
    if x is None:
        return ""
    return "inf" if not math.isfinite(x) else f"{x:.2g}"


def summary_rows(report: CheckReport) -> list[tuple[str, str, str, str, str]]:
    """(family, property, seq(s), status, worst error) with properties merged across cases and, when
    the outcome is the same, across conventions."""
    groups: dict[tuple[str, str], list[PropertyResult]] = defaultdict(list)
    for r in report.results:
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
                label = ", ".join(seqs) if len(seqs) <= 6 else f"{len(seqs)} conventions"
                rows.append((family, name, label, status, _err(max(errs) if errs else None)))
    return rows


def _combine(statuses: list[str]) -> str:
    if "fail" in statuses:
        return "fail"
    return "pass" if "pass" in statuses else "skip"


def render(report: CheckReport, console: Console, *, max_failures: int = 12) -> None:
    """Print the summary table, then each failure with its counterexample and reproduction. User
    text (the target's name, details, counterexamples, notes) is printed as is, never as markup."""
    table = Table(title=Text(f"eulerlab check {report.target}  ({len(report.seqs)} convention(s), "
                             f"{report.seconds:.1f} s)"))
    for col in ("family", "property", "convention", "status", "worst error"):
        table.add_column(col)
    for family, name, seqs, status, err in summary_rows(report):
        table.add_row(Text(family), Text(name), Text(seqs), Text(status, style=_STYLE[status]), Text(err))
    console.print(table)
    failed = report.failed
    for r in failed[:max_failures]:
        console.print(_failure_panel(r))
    if len(failed) > max_failures:
        console.print(Text(f"... and {len(failed) - max_failures} more failures (see --json for all)"))
    for note in report.notes:
        console.print(Text(note, style="yellow"), soft_wrap=True)
    verdict = Text("FAIL", style="bold red") if failed else Text("PASS", style="bold green")
    console.print(Text.assemble(verdict, f": {len(failed)} of {len(report.results)} property checks failed"))


def _failure_panel(r: PropertyResult) -> Panel:
    parts: list[Text | str] = [Text(r.detail)]
    cx = r.counterexample or {}
    if cx:
        parts.append(Text(f"counterexample: {cx.get('input')}", style="cyan"))
        parts.append(Text(f"exact bits:     {cx.get('input_hex')}", style="dim"))
        parts.append(Text(f"output:         {cx.get('output')}   error: {cx.get('error')}"))
    if r.repro:
        parts.append(Text("reproduce:", style="bold"))
        parts.append(Text(r.repro, style="dim"))
    return Panel(Group(*parts), title=Text.assemble((r.family, "red"), f" {r.name} [{r.seq}]"), title_align="left")


def to_markdown(report: CheckReport) -> str:
    """The summary table and the failures as Markdown."""
    lines = [f"# eulerlab check {report.target}", "",
             "| family | property | convention | status | worst error |", "|---|---|---|---|---|"]
    lines += [f"| {f} | {n} | {s} | {st} | {e} |" for f, n, s, st, e in summary_rows(report)]
    if report.failed:
        lines += ["", "## Failures", ""]
    for r in report.failed:
        cx = r.counterexample or {}
        lines += [f"### {r.family}: {r.name} [{r.seq}]", "", r.detail, ""]
        if cx:
            lines += [f"- counterexample: `{cx.get('input')}`", f"- exact bits: `{cx.get('input_hex')}`",
                      f"- output: `{cx.get('output')}`, error {cx.get('error')}"]
        if r.repro:
            lines += ["", "```python", r.repro, "```"]
        lines.append("")
    lines += [f"- {n}" for n in report.notes]
    return "\n".join(lines) + "\n"


def write_markdown(report: CheckReport, path: str | Path) -> Path:
    """Write :func:`to_markdown` to ``path``, atomically; returns the path."""
    return atomic_write(path, to_markdown(report))
