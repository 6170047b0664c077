"""The benchmarks' own figures on the documentation's performance page.

A benchmark run with ``--docs`` replaces its section of ``docs/performance.md``: the text between
``<!-- bench:NAME -->`` and ``<!-- /bench:NAME -->``, led by a line saying when, on what machine and by
which command the figures were measured, so that no figure there is typed by hand or loses its date.

:func:`publish` also keeps every run's figures in ``benchmarks/history/NAME.json`` and shows, for
each figure, its range over the runs of the latest day on this machine (one run: its value), so
that a figure on the page is a range a reader reproduces by running the command a few times.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import re
from dataclasses import dataclass
from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "docs" / "performance.md"
HISTORY = Path(__file__).resolve().parent / "history"


@dataclass(frozen=True, kw_only=True)
class Column:
    """One column of a benchmark's table: the figure's key, its header and its format (e.g.
    ``"{:.1f}x"``)."""

    key: str
    header: str
    fmt: str


def machine() -> str:
    """This machine in a few words: the CPU model, the cores and the memory."""
    model = platform.processor() or platform.machine()
    try:
        text = Path("/proc/cpuinfo").read_text()
        model = re.search(r"^model name\s*:\s*(.+)$", text, re.M).group(1).strip()  # type: ignore[union-attr]
        pages = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        return f"{model}, {os.cpu_count()} cores, {pages / 2**30:.0f} GiB, {platform.system()}"
    except (OSError, AttributeError, ValueError):
        return f"{model}, {os.cpu_count()} cores, {platform.system()}"


def _section(page: Path, name: str) -> tuple[str, str, str]:
    """(the page's text, the section's start and end markers); ValueError naming the markers where the
    page lacks them, or holds them twice or out of order."""
    start, end = f"<!-- bench:{name} -->", f"<!-- /bench:{name} -->"
    text = page.read_text()
    if text.count(start) != 1 or text.count(end) != 1 or text.index(start) > text.index(end):
        raise ValueError(f"{page}: expected one {start} ... {end} section")
    return text, start, end


def write_section(name: str, command: str, body: str, page: Path = PAGE, today: datetime.date | None = None,
                  runs: int = 1) -> None:
    """Replace the ``name`` section of ``page`` with ``body``, dated (and saying over how many runs,
    when more than one); a page without the section's markers is an error naming them (nothing is
    written)."""
    text, start, end = _section(page, name)
    when = (today or datetime.date.today()).isoformat()
    over = f", {runs} runs (each figure: its range over them)" if runs > 1 else ""
    head = f"`{command}`, {when}, on {machine()}{over}:"
    before, rest = text.split(start)
    after = rest.split(end)[1]
    page.write_text(f"{before}{start}\n{head}\n\n{body.strip()}\n{end}{after}")


def record(name: str, figures: dict[str, dict[str, float]], history: Path = HISTORY,
           today: datetime.date | None = None) -> list[dict[str, dict[str, float]]]:
    """Add this run's ``figures`` ({row: {column key: value}}) to ``history/NAME.json``; the figures
    of every run of the latest day on this machine, this one last."""
    when, here = (today or datetime.date.today()).isoformat(), machine()
    path = history / f"{name}.json"
    runs = json.loads(path.read_text()) if path.exists() else []
    runs.append({"date": when, "machine": here, "figures": figures})
    history.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(runs, indent=1) + "\n")
    return [r["figures"] for r in runs if r["date"] == when and r["machine"] == here]


def table(runs: list[dict[str, dict[str, float]]], rows: dict[str, str], columns: list[Column], first: str = "") -> str:
    """A markdown table: a line per ``rows`` key (shown as its value), a cell per column, each the
    range ``low .. high`` of that figure over ``runs`` (one value where they agree or there is one run;
    a dash where no run has it)."""
    lines = ["| " + " | ".join([first, *(c.header for c in columns)]) + " |", "|---" * (len(columns) + 1) + "|"]
    for key, label in rows.items():
        cells = []
        for c in columns:
            values = sorted(r[key][c.key] for r in runs if c.key in r.get(key, {}))
            shown = [c.fmt.format(v) for v in (values[0], values[-1])] if values else ["-"]
            cells.append(shown[0] if len(set(shown)) == 1 else f"{shown[0]} .. {shown[1]}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def publish(name: str, command: str, figures: dict[str, dict[str, float]], rows: dict[str, str],
            columns: list[Column], first: str = "", note: str = "", page: Path = PAGE, history: Path = HISTORY,
            today: datetime.date | None = None) -> None:
    """Record this run (:func:`record`) and write the section ``name`` of ``page``: the table of the
    day's runs on this machine (:func:`table`), then ``note``. A page without the section is an error
    before anything is recorded."""
    _section(page, name)
    runs = record(name, figures, history=history, today=today)
    body = table(runs, rows, columns, first) + (f"\n\n{note.strip()}" if note.strip() else "")
    write_section(name, command, body, page=page, today=today, runs=len(runs))
