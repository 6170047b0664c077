"""The benchmarks' own figures on the documentation's performance page.

A benchmark run with ``--docs`` replaces its section of ``docs/performance.md``: the text between
``<!-- bench:NAME -->`` and ``<!-- /bench:NAME -->``, led by a line saying when, on what machine and by
which command the figures were measured, so that no figure there is typed by hand or loses its date.
"""

from __future__ import annotations

import datetime
import os
import platform
import re
from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "docs" / "performance.md"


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


def write_section(name: str, command: str, body: str, page: Path = PAGE, today: datetime.date | None = None) -> None:
    """Replace the ``name`` section of ``page`` with ``body``, dated; a page without the section's
    markers is an error naming them (nothing is written)."""
    start, end = f"<!-- bench:{name} -->", f"<!-- /bench:{name} -->"
    text = page.read_text()
    if text.count(start) != 1 or text.count(end) != 1 or text.index(start) > text.index(end):
        raise ValueError(f"{page}: expected one {start} ... {end} section")
    when = (today or datetime.date.today()).isoformat()
    head = f"`{command}`, {when}, on {machine()}:"
    before, rest = text.split(start)
    after = rest.split(end)[1]
    page.write_text(f"{before}{start}\n{head}\n\n{body.strip()}\n{end}{after}")
