"""Reports after faults: rows not run are neither passes nor failures (counted apart, an
a check with rows not run and no failure is INCOMPLETE, exit status 3), a counterexample is reported only once it fails
again when re-run (else: not reproduced, with what each run gave), and whatever a target says
reaches the terminal, the Markdown and the HTML escaped, the JSON exactly as said. Real worker
processes, through the CLI."""

from __future__ import annotations

import json
import re
import shutil
from io import StringIO
from pathlib import Path
from typing import Any

import pytest
from rich.console import Console

from eulerlab._text import markdown_cell, markdown_code, printable
from eulerlab.cli import main
from eulerlab.conformance._report import render
from eulerlab.properties._results import CheckReport, PropertyResult
from tests._runs import WAITS
from tests.test_isolation import fault_check

FAULTY = Path(__file__).parent / "faulty"
ESC, BEL, RLO = "\x1b", "\x07", "\u202e"


def _check(target: Path, tmp_path: Path, *extra: str,
           console: Console | None = None) -> tuple[int, str, dict[str, Any]]:
    out = StringIO()
    report = tmp_path / "report.json"
    code = main(["check", str(target), "--budget", "1", "--timeout", "0.5", "--json", str(report), *extra],
                console=console or Console(file=out, width=250))
    printed = console.file.getvalue() if console is not None else out.getvalue()  # type: ignore[attr-defined]
    assert report.exists(), f"no JSON report for {target.name}; the output was:\n{printed[-2000:]}"
    return code, printed, json.loads(report.read_text())


def _row(data: dict[str, Any], name: str) -> dict[str, Any]:
    rows = [p for p in data["properties"] if p["name"] == name]
    assert len(rows) == 1, f"expected one row {name!r}, got {len(rows)}"
    return rows[0]


# -- rows not run ---------------------------------------------------------------------------------


def test_rows_after_worker_deaths_are_not_run_not_failures() -> None:
    code, printed, data, _ = fault_check("segfault_at_lock")  # _check's run, shared with tests/test_isolation.py
    assert data is not None, f"no JSON report for segfault_at_lock.py; the output was:\n{printed[-2000:]}"
    assert code == 1, f"a crash on a lock input is a failure: exit status 1 expected, got {code}"
    for p in data["properties"]:
        if p["status"] == "skip":
            continue
        assert p["rows_run"] + p["rows_not_run"] == p["samples"], \
            f"{p['name']}: {p['rows_run']} run + {p['rows_not_run']} not run should be its {p['samples']} samples"
        assert 0 <= p["rows_failed"] <= p["rows_run"], f"{p['name']}: {p['rows_failed']} failed of {p['rows_run']} run"
    lock = _row(data, "round-trip[exact-lock]")
    assert lock["status"] == "fail" and 0 < lock["rows_failed"] <= 3, \
        f"only the rows the worker died on fail (3 deaths per batch at most), got {lock['rows_failed']}: {lock}"
    assert lock["rows_not_run"] > 0 and "not run" in lock["detail"], f"the rest is not run, and said so: {lock}"
    assert lock["confirmation"] == "confirmed" and lock["counterexample"]["confirmation"] == "confirmed", \
        f"a crash on the same input every time is confirmed by the re-run: {lock['confirmation']!r}"
    runs = lock["counterexample"]["runs"]
    assert len(runs) == 2 and all("SIGSEGV" in (r["raised"] or "") for r in runs), f"each run crashed: {runs}"
    unrun = [p["name"] for p in data["properties"] if p["status"] == "not-run"]
    assert "deterministic[exact-lock]" in unrun, f"a property none of whose rows ran is not-run, got {unrun}"
    assert data["rows_not_run"] == sum(p["rows_not_run"] for p in data["properties"]) > 0, \
        f"the report's total of rows not run: {data['rows_not_run']}"
    flat = " ".join(printed.split())
    assert re.search(r"\d+ of \d+ run failed, \d+ not run", flat), f"the table counts run and not run apart:\n{printed}"
    assert "were not run" in flat, f"the verdict says inputs were not run: {flat[-400:]}"


@WAITS
def test_a_target_that_never_answers_fails_and_its_rows_are_not_run(tmp_path: Path) -> None:
    """Every call hangs: the catalogue's rows are not run (no pass, no failure), and the hangs
    themselves, which did run, are the one finding (``responsive[...]``): exit 1, not a pass."""
    code, printed, data = _check(FAULTY / "hang_always.py", tmp_path)
    catalogue = [p for p in data["properties"] if not p["name"].startswith("responsive[")]
    statuses = {p["status"] for p in catalogue}
    assert statuses <= {"not-run", "skip"}, f"no row of the catalogue ran; got statuses {statuses}"
    assert sum(p["rows_run"] for p in catalogue) == 0, "rows counted as run although none was"
    hung = [p for p in data["properties"] if p["name"].startswith("responsive[")]
    assert hung and all(p["status"] == "fail" and p["rows_failed"] == p["rows_run"] >= 2 for p in hung), hung
    assert code == 1 and data["incomplete"] is True, f"expected exit 1 and incomplete, got {code}, {data['incomplete']}"


@pytest.mark.parametrize(("statuses", "code", "verdict"), [
    (("pass", "not-run"), 3, "INCOMPLETE:"),
    (("pass", "pass"), 0, "PASS"),
    (("fail", "not-run"), 1, "FAIL"),
], ids=["pass-and-not-run", "all-pass", "fail-and-not-run"])
def test_an_incomplete_check_is_no_pass(statuses: tuple[str, ...], code: int, verdict: str) -> None:
    """Exit 3 where nothing failed but rows were not run (what did not run may hold failures);
    a failure still wins (exit 1)."""
    results = [PropertyResult(name=f"p{i}[case]", family="round-trip", seq="ZYX", status=st,  # type: ignore[arg-type]
                              detail="not run: the worker died" if st == "not-run" else "", samples=10,
                              rows_not_run=10 if st == "not-run" else 0) for i, st in enumerate(statuses)]
    report = CheckReport(target="t", seqs=["ZYX"], results=results)
    out = StringIO()
    render(report, Console(file=out, width=200))
    assert report.exit_code == code, f"expected exit {code} for {statuses}, got {report.exit_code}"
    assert verdict in out.getvalue(), f"expected the verdict {verdict!r}:\n{out.getvalue()[-500:]}"


# -- counterexamples are confirmed ----------------------------------------------------------------


def test_a_counterexample_that_does_not_reproduce_is_not_reported_as_one(tmp_path: Path) -> None:
    code, printed, data = _check(FAULTY / "report_flaky.py", tmp_path)
    assert code == 1, f"the sweep's wrong answers are failures: exit status 1 expected, got {code}"
    row = _row(data, "round-trip[haar]")
    assert row["status"] == "fail" and 0 < row["rows_failed"] < row["rows_run"], f"about 1 in 3 rows fail: {row}"
    assert row["confirmation"] == "not reproduced", f"the re-run passes: not reproduced, got {row['confirmation']!r}"
    assert row["counterexample"] is None, f"an unconfirmed counterexample is not reported: {row['counterexample']}"
    flaky = row["not_reproduced"]
    first, again = flaky["runs"]
    assert first["error"] is None or first["error"] > 1e-6, f"the first run failed: {first}"
    assert again["error"] is not None and again["error"] <= 1e-6, f"the re-run passed: {again}"
    assert flaky["input"] is not None and "flaky" in row["detail"], f"the input and the word flaky: {row['detail']!r}"
    assert "not reproduced (flaky)" in printed, f"the terminal says so:\n{printed[-1500:]}"


# -- target text is escaped for each medium ---------------------------------------------------------

HOSTILE_NAME = "evil\x1b]0;t\x07<b>x|`\u202e.py"  # no "/": it is a file name


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("hostile")
    path = folder / HOSTILE_NAME
    shutil.copy(FAULTY / "report_escapes.py", path)
    return path


def _unescaped_pipes(line: str) -> int:
    return len(re.findall(r"(?<!\\)(?:\\\\)*\|", line))


@pytest.mark.parametrize("terminal", [True, False], ids=["terminal", "not-a-terminal"])
def test_hostile_target_text_is_escaped_everywhere_but_json(hostile: Path, tmp_path: Path, terminal: bool) -> None:
    from tests.faulty.report_escapes import HOSTILE

    buf = StringIO()
    console = Console(file=buf, width=200, force_terminal=terminal, color_system="standard" if terminal else None)
    md_path, html_path = tmp_path / "r.md", tmp_path / "r.html"
    code, printed, data = _check(hostile, tmp_path, "--markdown", str(md_path), "--html", str(html_path),
                                 console=console)
    assert code == 1, f"raising on valid input fails: exit status 1 expected, got {code}"
    for raw, what in (("\x1b]0;", "the OSC title sequence"), (BEL, "BEL"), (RLO, "the bidi override"),
                      ("<script>alert", "the target's HTML")):
        assert raw not in printed or what == "the target's HTML", f"{what} reached the terminal raw"
    assert printable(HOSTILE) in printed.replace("\n", "") or "\\x1b]0;pwned\\x07" in printed, \
        f"the target's text is shown with visible escapes:\n{printed[-1500:]}"
    md = md_path.read_text()
    for raw, what in ((ESC, "ESC"), (BEL, "BEL"), (RLO, "the bidi override"), ("<script>", "raw HTML")):
        assert raw not in md, f"{what} is in the Markdown raw"
    prose = re.sub(r"^(`{3,})python\n.*?\n\1$", "", md, flags=re.S | re.M)  # fenced code shows HTML as text
    assert "<b>" not in prose, "the file name's HTML is in the Markdown raw, outside code"
    live = re.findall(r"(?<!\\)\]\((?:http://x|y)\)", prose)
    assert not live, f"the target's link / image syntax is live in the Markdown: {live}"
    table = [line for line in md.splitlines() if line.startswith("| ")]
    widths = {_unescaped_pipes(line) for line in table}
    assert len(table) > 2 and widths == {_unescaped_pipes(table[0])}, f"rows changed the column count: {widths}"
    page = html_path.read_text()
    assert "<script>alert" not in page and "<b>x" not in page, "the target's HTML is in the page raw"
    assert page.count("<script>") == 1, f"only the page's own script: {page.count('<script>')} script tags"
    assert ESC not in page and RLO not in page, "control or bidi characters are in the page raw"
    row = _row(data, "round-trip[haar]")
    assert HOSTILE in row["detail"], f"JSON keeps the target's text exactly: {row['detail']!r}"
    assert data["target"] == str(hostile), f"JSON keeps the target's name exactly: {data['target']!r}"


@pytest.mark.parametrize("text, expected", [
    ("a\x1bb", "a\\x1bb"), ("tab\there", "tab\\there"), ("line\nbreak", "line\\nbreak"), ("\x7f\x9b", "\\x7f\\x9b"),
    ("\u202eabc\u2066", "\\u202eabc\\u2066"), ("plain [x] ünïcödé", "plain [x] ünïcödé"),
], ids=["esc", "tab", "newline", "del-c1", "bidi", "plain"])
def test_printable(text: str, expected: str) -> None:
    assert printable(text) == expected, f"printable({text!r}) should be {expected!r}, got {printable(text)!r}"


@pytest.mark.parametrize("text, absent", [
    ("<script>alert(1)</script>", "<script>"), ("a|b", "a|b"), ("[t](http://x)", "[t]("), ("![i](y)", "!["),
    ("`code`", "`code`"), ("a\nb", "\n"),
], ids=["html", "pipe", "link", "image", "backticks", "newline"])
def test_markdown_cell(text: str, absent: str) -> None:
    got = markdown_cell(text)
    assert absent not in got, f"markdown_cell({text!r}) = {got!r} still holds {absent!r}"


@pytest.mark.parametrize("text, expected", [("x", "`x`"), ("a`b", "``a`b``"), ("`", "`` ` ``")],
                         ids=["plain", "inner-backtick", "only-backtick"])
def test_markdown_code(text: str, expected: str) -> None:
    got = markdown_code(text)
    assert got == expected, f"markdown_code({text!r}) should be {expected!r}, got {got!r}"
