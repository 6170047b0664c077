"""``eulerlab demo`` and the HTML report: what it writes, what it found, and how it renders in
headless Chromium (Debian's chromium; ``.ci/run`` installs it and sets EULERLAB_REQUIRE_CHROMIUM=1,
so there a missing browser fails instead of skipping)."""

from __future__ import annotations

import io
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console

from eulerlab.cli import main
from eulerlab.properties import CheckReport

from ._reports import CORPUS, corpus_report
from .chromium import Rendered, chromium_binary, render

#: one xdist worker runs the tests of the demo's report, so the demo runs once per test session (the
#: lock-band check's report is shared by the workers: tests/_reports.py); the rest go where there is room
DEMO_REPORT = pytest.mark.xdist_group("demo-report")

_JS_CHECKS = {
    "images_decoded": "[...document.images].every(i => i.complete && i.naturalWidth > 0)",
    "images": "document.images.length",
    "tables": "document.querySelectorAll('table').length",
    "failures": "document.querySelectorAll('details').length",
    "text": "document.body.innerText",
}


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("demo") / "report"
    capture = io.StringIO()
    # 2,000 samples per case for every check (not the batched targets' 20,000 sweep, nor what 4 s per
    # convention gives the scalar ones: `make demo` in CI runs those): what these tests check (scipy
    # fails precision only, the notes' formulas their lock, the report's sections and figures) is found
    # within them, and the demo costs 25 CPU-s less (measured 2026-12-22)
    code = main(["demo", "--out", str(out), "--samples", "2000"], console=Console(file=capture, width=120))
    assert code == 0, f"eulerlab demo exited {code}:\n{capture.getvalue()}"
    return out, capture.getvalue()


def _need_chromium() -> None:
    if chromium_binary() is None:
        if os.environ.get("EULERLAB_REQUIRE_CHROMIUM"):
            pytest.fail("EULERLAB_REQUIRE_CHROMIUM is set but there is no chromium on PATH")
        pytest.skip("no chromium on PATH (Debian package 'chromium'; .ci/run installs it)")


def _assert_not_blank(r: Rendered, min_height: int) -> None:
    import matplotlib.image

    img = matplotlib.image.imread(io.BytesIO(r.png), format="png")[..., :3]
    assert img.shape[0] >= min_height, f"expected a page at least {min_height} px tall, got {img.shape[0]}"
    ink = np.mean(np.any(img < 0.85, axis=-1))
    colours = len(np.unique((img[::4, ::4] * 255).astype(np.uint8).reshape(-1, 3), axis=0))
    assert ink > 0.02 and colours > 100, f"screenshot looks blank: {ink:.1%} non-white pixels, {colours} colours"


@DEMO_REPORT
def test_demo_writes_the_report(demo: tuple[Path, str]) -> None:
    out, printed = demo
    index = out / "index.html"
    assert f"report: {index.resolve()}" in printed, f"the demo should print where the report is; printed:\n{printed}"
    pngs = sorted(p.name for p in out.glob("*.png"))
    expected = ["lock-profile-eulerlab-examples-notes-formula.png", "lock-profile-scipy.png", "posterior.png",
                "series.png"]
    assert set(expected) <= set(pngs), f"expected figures {expected}, found {pngs}"
    for png in out.glob("*.png"):
        assert png.read_bytes().startswith(b"\x89PNG"), f"{png.name} is not a PNG"


@DEMO_REPORT
def test_demo_findings_are_in_the_json(demo: tuple[Path, str]) -> None:
    data = json.loads((demo[0] / "report.json").read_text())  # strict JSON: raises on NaN
    notes = data["check eulerlab.examples.notes_formula"]["report"]["properties"]
    failed = {p["family"] for p in notes if p["status"] == "fail"}
    assert {"convention", "validity", "round-trip"} <= failed, f"the notes' typo and lock bug should fail, got {failed}"
    # the lock bug: at theta = -pi/2 exactly the notes' alpha is off by pi -> error 2 on the matrix
    exact = next(p for p in notes if p["name"] == "round-trip[exact-lock]")
    assert exact["status"] == "fail" and exact["max_error"] > 1, exact
    scipy = data["check scipy"]["report"]["properties"]
    assert {p["family"] for p in scipy if p["status"] == "fail"} == {"precision"}
    assert len(data["check scipy"]["lock_profiles"]) == 24
    fit = data["fit The notes' XZ matrix (4 printed digits)"]
    assert np.allclose(np.degrees(fit["angles"][0]), [30.0, 15.0], atol=0.05), fit["angles"]
    series = data["series A 100 Hz ZYX series through pitch = +90 deg, sigma = 0.003"]
    assert any(series["near_lock"]) and len(series["angles"]) == 400
    post = next(v for k, v in data.items() if k.startswith("posterior"))["summary"]
    assert post["identifiable"]["combination"] == "a1 - a3" and post["identifiable"]["ess"] > 200


@DEMO_REPORT
def test_report_is_self_contained(demo: tuple[Path, str]) -> None:
    page = (demo[0] / "index.html").read_text()
    sources = re.findall(r'<img[^>]*\ssrc="([^"]*)"', page)
    assert len(sources) >= 4 and all(s.startswith("data:image/png;base64,") for s in sources), \
        f"every image must be inlined; found {[s[:40] for s in sources]}"
    external = re.findall(r'(?:src|href)="((?:https?:)?//[^"]*)"', page) + re.findall(r"<link[^>]*>", page)
    assert not external, f"the report must not need the network or other files: {external}"


@DEMO_REPORT
def test_report_renders_in_chromium(demo: tuple[Path, str]) -> None:
    _need_chromium()
    r = render(demo[0] / "index.html", checks=_JS_CHECKS)
    assert r.errors == [], f"console errors / failed loads: {r.errors}"
    assert r.checks["images_decoded"] is True and r.checks["images"] >= 4, r.checks
    assert r.checks["tables"] >= 6, f"expected the conformance, check, fit and posterior tables: {r.checks['tables']}"
    text = r.checks["text"]
    for phrase in ("Validate: the property suites", "counterexample", "reproduce", "a1 - a3 (identifiable)",
                   "The notes' XZ matrix"):
        assert phrase in text, f"{phrase!r} is not on the rendered page"
    _assert_not_blank(r, min_height=3000)


def test_check_writes_html(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    page = tmp_path / "bug.html"
    # --samples 4000, not the batched default of 20,000: the sweep of CORPUS_OPTIONS, within which
    # tests/test_properties.py finds every corpus bug (this one also fails at the fixed exact-lock inputs)
    assert main(["check", str(CORPUS / "bug_no_lock_branch.py"), "--budget", "2", "--samples", "4000",
                 "--html", str(page)]) == 1
    assert f"wrote {page}" in capsys.readouterr().out
    # the page's data goes to NAME.data.json, so a --json NAME.json of the same run is kept
    data = json.loads((tmp_path / "bug.data.json").read_text())
    key = f"check {CORPUS / 'bug_no_lock_branch.py'}"
    assert any(p["family"] == "round-trip" and p["status"] == "fail" for p in data[key]["report"]["properties"])
    figure = tmp_path / "bug-lock-profile-" f"{''.join(c if c.isalnum() else '-' for c in key[6:]).strip('-')}.png"
    assert figure.exists(), f"expected {figure.name}, found {[p.name for p in tmp_path.iterdir()]}"
    html = page.read_text()
    assert "round-trip: round-trip[exact-lock]" in html and "load_target(" in html
    if chromium_binary() is not None:
        r = render(page, checks=_JS_CHECKS)
        assert r.errors == [] and r.checks["images_decoded"] is True, (r.errors, r.checks)
        _assert_not_blank(r, min_height=900)


def test_chromium_check_sees_broken_pages(tmp_path: Path) -> None:
    """The render check itself can fail: a script error, a console error and a missing image."""
    _need_chromium()
    bad = tmp_path / "bad.html"
    bad.write_text('<!DOCTYPE html><html><body><p>x</p><img src="missing.png">'
                   '<script>console.error("boom"); undefinedFunction();</script></body></html>')
    r = render(bad, checks=_JS_CHECKS)
    joined = " | ".join(r.errors)
    assert "boom" in joined and "undefinedFunction" in joined and "ERR_FILE_NOT_FOUND" in joined, joined
    assert r.checks["images_decoded"] is False
    with pytest.raises(AssertionError, match="blank"):
        _assert_not_blank(r, min_height=100)


# -- root causes and severities in every rendering ------------------------------------------------

def _lock_band_report() -> CheckReport:
    """bug_extrinsic_lock_band: declared ZYX, really zyx, and 1e-3 wrong near the lock as zyx."""
    return corpus_report("bug_extrinsic_lock_band")


def test_terminal_report_leads_with_the_root_cause() -> None:
    from eulerlab.conformance._report import render

    report = _lock_band_report()
    buf = io.StringIO()
    render(report, Console(file=buf, width=120))
    out = buf.getvalue()
    first = out.index("implements extrinsic zyx, not intrinsic ZYX")
    assert first < out.index("eulerlab check "), "the root cause must come before the table"
    head = " ".join(out[:out.index("eulerlab check ")].split())
    assert re.search(r"read as zyx: \d+ checks still fail \(.*\): round-trip \(wrong", head), \
        f"the root cause should say which table rows still fail when read as identified: {head}"
    assert "as identified: round-trip[near-lock] [zyx] (wrong)" in out, "the re-run's failures are shown in detail"
    declared = [r for r in report.failed if r.family == "round-trip"]
    assert declared and "round-trip[haar] [ZYX]" not in out, "declared failures the cause explains are not repeated"
    assert re.search(r"FAIL: \d+ wrong.*\(\d+ checks: \d+ failed", " ".join(out.split())), \
        f"the verdict should count the table's failing checks per kind: {out[-400:]}"


def test_markdown_leads_with_the_root_cause() -> None:
    from eulerlab.conformance._report import to_markdown

    md = to_markdown(_lock_band_report())
    assert md.index("## Root causes") < md.index("| family | property |") < md.index("## Failures as declared")
    assert md.index("## Failures under the identified convention") < md.index("## Failures as declared")
    assert "### round-trip: as identified: round-trip[near-lock] [zyx] (wrong)" in md
    assert "(follows from the root cause: convention)" in md, "explained declared failures are marked"
    assert "| convention | compose-convention | ZYX | fail | wrong |" in md, md[:2000]


def test_html_check_leads_with_the_root_cause(tmp_path: Path) -> None:
    from eulerlab.conformance._html import HtmlReport

    report = _lock_band_report()
    page = HtmlReport("t")
    page.add_conformance([report])
    page.add_check(report)
    html = page.to_html()
    assert "<th>root cause</th>" in html and "convention (1 convention)" in html
    check_part = html[html.index("<h3>"):]
    assert check_part.index('class="rootcause"') < check_part.index('class="verdict"') < check_part.index("<table>")
    assert "as identified (zyx): round-trip: round-trip[near-lock]" in html
    data = json.loads(page.write(tmp_path / "r.html").with_name("r.data.json").read_text())
    rep = data[f"check {report.target}"]["report"]
    assert rep["root_causes"][0]["kind"] == "convention" and rep["as_identified"], rep["root_causes"]


def test_matrix_leads_with_the_root_cause() -> None:
    from eulerlab.conformance._matrix import Matrix

    report = _lock_band_report()
    md = Matrix(reports={"lockband": report}).to_markdown()
    assert md.index("## Root causes") < md.index("| library | conventions |"), md[:1500]
    assert "- **lockband** [ZYX] convention: implements extrinsic zyx, not intrinsic ZYX" in md
    row = md.split("| lockband |")[1].split("\n")[0]
    assert row.rstrip().endswith("| convention (1 convention) |"), row
    assert "(wrong) fails on ZYX" in md, "each failure in the matrix says its kind"


def test_no_root_cause_section_without_one() -> None:
    from eulerlab.conformance._report import to_markdown, verdict
    from eulerlab.properties import PropertyResult

    r = PropertyResult("range[haar]", "range", "ZYX", "fail", 0.5, None, "out of the box", severity="non-canonical")
    report = CheckReport("t", ["ZYX"], [r, PropertyResult("round-trip[haar]", "round-trip", "ZYX", "pass", 1e-16)])
    assert "Root causes" not in to_markdown(report)
    assert verdict(report) == "FAIL: 1 non-canonical (2 checks: 1 failed, 1 passed)", verdict(report)
    assert PropertyResult("x", "range", "ZYX", "fail").severity == "wrong", "a failure without a kind counts as wrong"
    with pytest.raises(ValueError, match="unknown severity 'bad'"):
        PropertyResult("x", "range", "ZYX", "fail", severity="bad")  # type: ignore[arg-type]
