"""Reports that add up: every count a report gives is a count of the rows its table shows.

A check's table has one row per property (its cases merged, and conventions with the same outcome
merged); the verdict ("FAIL: 1 wrong (16 checks: 1 failed, 5 passed, 10 skipped)"), the root-cause
lines ("this explains 1 of the 1 failing checks"; "read as ZYX, in degrees: no check fails (16
checks: 6 passed, 10 skipped)") and the HTML page count those rows, skipped ones included, never
the per-case rows of the JSON. They used to say "17 of 39 property checks" above a 16-row table
and "every property passes (39 checks)" where 27 were skipped.

Every corpus member is read three ways (terminal, Markdown, HTML); the counts printed are parsed
back and compared with the rows printed, and with the report's own rows (a property per row).
"""

from __future__ import annotations

import html
import io
import re
from collections import Counter
from pathlib import Path

import pytest
from rich.console import Console

from eulerlab.conformance import HtmlReport
from eulerlab.conformance._report import render, summary_rows, to_markdown
from eulerlab.properties import SEVERITIES, WORST_FIRST, CheckReport, PropertyResult

from ._reports import CORPUS, PLANTED, corpus_report

MEMBERS = sorted(p.stem for p in CORPUS.glob("*_*.py") if not p.name.startswith("_"))
WORDS = {"failed": "fail", "not run": "not-run", "passed": "pass", "skipped": "skip"}


def _by_property(rows: list[PropertyResult]) -> dict[str, str]:
    """property -> its status over its cases (fail, not-run, pass, skip: the first found), for one
    convention: the table's rows, computed from the report's per-case rows."""
    statuses: dict[str, set[str]] = {}
    for r in rows:
        statuses.setdefault(r.name.split("[")[0], set()).add(r.status)
    order = ("fail", "not-run", "pass", "skip")
    return {name: next(s for s in order if s in found) for name, found in statuses.items()}


def _counted(text: str) -> tuple[int, Counter[str]]:
    """``"16 checks: 1 failed, 5 passed, 10 skipped"`` -> (16, {fail: 1, pass: 5, skip: 10})."""
    m = re.fullmatch(r"(\d+) checks?(?:: (.*))?", text.strip())
    assert m, f"expected 'N checks: ...', got {text!r}"
    parts = Counter({WORDS[word]: int(n) for n, word in re.findall(r"(\d+) (failed|not run|passed|skipped)",
                                                                     m.group(2) or "")})
    return int(m.group(1)), parts


def _verdict_counts(verdict: str) -> tuple[int, Counter[str], Counter[str]]:
    """(checks, per status, failing checks per kind) of a verdict line."""
    m = re.match(r"(?:PASS|FAIL|INCOMPLETE): (.*?)\((\d+ checks?(?::[^)]*)?)\)", verdict)
    assert m, f"expected a verdict with '(N checks: ...)', got {verdict!r}"
    kinds = Counter({k: int(n) for n, k in re.findall(rf"(\d+) ({'|'.join(SEVERITIES)})\b", m.group(1))})
    total, statuses = _counted(m.group(2))
    return total, statuses, kinds


def _terminal(report: CheckReport) -> tuple[list[list[str]], str, str]:
    """(the table's rows as cells, the root-cause panel's text, the verdict) as printed."""
    buf = io.StringIO()
    render(report, Console(file=buf, width=400))
    out = buf.getvalue()
    lines = out.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("┡"))
    end = next(k for k, line in enumerate(lines) if line.startswith("└"))
    rows = [[c.strip() for c in line.strip("│").split("│")] for line in lines[start + 1:end]]
    panel = " ".join(line.strip("│╭╰─ ") for line in lines[:start] if line.startswith("│"))
    verdict = " ".join(lines[[k for k, line in enumerate(lines) if re.match(r"(PASS|FAIL|INCOMPLETE):", line)][-1]:])
    return rows, " ".join(panel.split()), " ".join(verdict.split())


def _status_of(cell: str) -> str:
    return "fail" if cell in SEVERITIES else cell


@pytest.fixture(scope="module", params=MEMBERS)
def member(request: pytest.FixtureRequest) -> tuple[str, CheckReport]:
    return request.param, corpus_report(request.param)


def test_the_verdict_counts_the_rows_of_the_table(member: tuple[str, CheckReport]) -> None:
    name, report = member
    rows, _, verdict = _terminal(report)
    shown = Counter(_status_of(r[3]) for r in rows)
    total, statuses, kinds = _verdict_counts(verdict)
    assert total == len(rows), f"{name}: the verdict counts {total} checks, the table shows {len(rows)}: {verdict}"
    assert statuses == shown, f"{name}: the verdict counts {dict(statuses)}, the table shows {dict(shown)}: {verdict}"
    failing = Counter(r[3] for r in rows if r[3] in SEVERITIES)
    assert kinds == failing, f"{name}: the verdict counts kinds {dict(kinds)}, the table shows {dict(failing)}"
    if len(report.seqs) == 1:
        expected = Counter(_by_property(report.results).values())
        assert shown == expected, f"{name}: the table shows {dict(shown)}, the report's properties are {dict(expected)}"


@pytest.mark.parametrize("name", PLANTED, ids=[n.removeprefix("bug_") for n in PLANTED])
def test_the_root_cause_lines_count_checks_of_each_reading(name: str) -> None:
    report = corpus_report(name)
    assert report.root_causes and len(report.seqs) == 1, f"{name}: expected a root cause on one convention"
    rows, panel, _ = _terminal(report)
    declared_failing = sum(1 for r in rows if r[3] in SEVERITIES)
    m = re.search(r"this explains (\d+) of the (\d+) failing checks as declared", panel)
    assert m and int(m.group(2)) == declared_failing, \
        f"{name}: expected 'of the {declared_failing} failing checks' (the table's), got: {panel}"
    seq = report.seqs[0]
    reading = next(c.convention for c in report.root_causes if c.convention is not None) \
        if any(c.convention for c in report.root_causes) else seq
    rerun = _by_property([r for r in report.as_identified if r.seq == reading])
    label = report.root_causes[0].reading
    m = re.search(rf"read as {re.escape(label)}: (?:(\d+) checks still fail \(.*?\): .*?; |no check fails \()"
                  r"(\d+ checks?(?::[^)]*?)?)(?:\)|$)", panel)
    assert m, f"{name}: expected 'read as {label}: ... (N checks: ...)', got: {panel}"
    total, statuses = _counted(m.group(2))
    assert total == len(rerun) and statuses == Counter(rerun.values()), \
        f"{name}: read as {label} the re-run has {dict(Counter(rerun.values()))} over {len(rerun)} checks; " \
        f"the line says {m.group(2)!r}"
    assert int(m.group(1) or 0) == statuses["fail"], f"{name}: 'still fail' and the count disagree: {m.group(0)}"


def test_markdown_and_html_count_what_they_show(member: tuple[str, CheckReport], tmp_path: Path) -> None:
    name, report = member
    md = to_markdown(report)
    table = [line for line in md.splitlines() if line.startswith("| ") and not line.startswith("| family")]
    shown = Counter(line.split(" | ")[3] for line in table)
    verdict = re.search(r"^\*\*(.*)\*\*$", md, re.M)
    assert verdict, f"{name}: no verdict line in the Markdown"
    total, statuses, _ = _verdict_counts(verdict.group(1).replace("\\", ""))
    assert total == len(table) and statuses == shown, \
        f"{name}: Markdown verdict {verdict.group(1)!r} against a table of {dict(shown)}"
    page = HtmlReport("t")
    page.add_check(report)
    text = page.to_html()
    body = text[text.index('class="verdict"'):]
    check_table = body[body.index("<tbody>"):body.index("</tbody>")]
    cells = Counter(re.findall(r'<td><span class="([a-z-]+)">', check_table))
    said = html.unescape(re.sub(r"<[^>]+>", "", body[:body.index("</p>")]).split(">", 1)[1])
    total, statuses, _ = _verdict_counts(said.replace("fail: ", "FAIL: ").replace("pass: ", "PASS: ")
                                         .replace("incomplete: ", "INCOMPLETE: "))
    assert total == check_table.count("<tr>") and statuses == cells, \
        f"{name}: the HTML verdict {said!r} against a table of {dict(cells)}"


@pytest.mark.parametrize("kinds, expected", [
    (["wrong"], "wrong"), (["imprecise", "wrong"], "wrong"), (["non-canonical", "fragile"], "fragile"),
], ids=["one", "wrong-first", "fragile-before-non-canonical"])
def test_a_check_takes_the_worst_kind_of_its_cases(kinds: list[str], expected: str) -> None:
    """A property failing wrong on one case and imprecise on another is one wrong check."""
    rows = [PropertyResult(f"round-trip[case{k}]", "round-trip", "ZYX", "fail", 0.1, severity=kind)  # type: ignore[arg-type]
            for k, kind in enumerate(kinds)]
    [row] = summary_rows(CheckReport("t", ["ZYX"], rows))
    assert row.severity == expected == next(k for k in WORST_FIRST if k in kinds), \
        f"cases failing {kinds} should make one {expected} check, got {row.severity!r}"
