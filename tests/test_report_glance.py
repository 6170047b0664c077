"""The report at a glance: what to fix first, the kinds of failure defined on the page, and a corner
plot that draws the truth and the intervals it is read against."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import eulerlab
from eulerlab.conformance import HtmlReport
from eulerlab.conformance._report import fix_first, to_markdown
from eulerlab.fitting import corner_plot, posterior
from eulerlab.properties import (
    SEVERITY_MEANINGS,
    WORST_FIRST,
    CheckReport,
    PropertyResult,
    load_target,
    lock_profile,
    lock_profile_plot,
)

from ._reports import corpus_report

ROOT = Path(__file__).resolve().parents[1]


def _row(name: str, severity: str, error: float, bound: float) -> PropertyResult:
    return PropertyResult(name, "round-trip", "ZYX", "fail", error, severity=severity, bound=bound)  # type: ignore[arg-type]


def test_fix_first_orders_by_kind_then_by_how_far_over_the_bound() -> None:
    rows = [_row("range[haar]", "non-canonical", 1.0, 1e-15), _row("precision[haar]", "imprecise", 5e-15, 4e-15),
            _row("precision[near-lock]", "imprecise", 1e-12, 4e-15), _row("round-trip[haar]", "wrong", 0.1, 1e-6),
            _row("input-kinds", "fragile", 1.0, 1e-9)]
    todo = fix_first(CheckReport("t", ["ZYX"], rows))
    names = [line.split(" [")[0] for line in todo]
    assert names == ["round-trip", "input-kinds", "precision", "range"], \
        f"expected wrong, fragile, imprecise, non-canonical (WORST_FIRST); got {todo}"
    assert "(imprecise): worst error 1e-12, 2.5e+02x its bound" in todo[2], \
        f"a property's line takes its worst case (1e-12 at near-lock, not the marginal 5e-15): {todo[2]}"


def test_a_marginal_failure_comes_last_whatever_its_kind() -> None:
    rows = [_row("round-trip[haar]", "wrong", 2e-6, 1e-6), _row("precision[haar]", "imprecise", 1e-12, 4e-15)]
    todo = fix_first(CheckReport("t", ["ZYX"], rows))
    assert todo[0].startswith("precision") and todo[1].startswith("round-trip [ZYX] (wrong, marginal)"), todo


@pytest.mark.parametrize("name", ["bug_extrinsic_lock_band", "bug_degrees_compose"], ids=["convention", "degrees"])
def test_the_root_cause_is_the_first_thing_to_fix(name: str) -> None:
    report = corpus_report(name)
    todo = fix_first(report)
    assert todo and " root cause (" in todo[0], f"{name}: the root cause should lead, got {todo[:2]}"
    kinds = [re.search(r"\(([a-z-]+)", line).group(1) for line in todo[1:]]  # type: ignore[union-attr]
    ranks = [WORST_FIRST.index(k) for k in kinds]
    assert ranks == sorted(ranks) or any("marginal" in line for line in todo), \
        f"{name}: the rest should go worst kind first: {todo}"


def test_the_page_leads_with_what_to_fix_and_defines_the_kinds_once() -> None:
    page = HtmlReport("t")
    for name in ("bug_extrinsic_lock_band", "bug_copy_false"):
        page.add_check(corpus_report(name))
    html = page.to_html()
    first = html[html.index("<h3>"):]
    assert first.index('class="fixfirst"') < first.index('class="rootcause"') < first.index("<table>"), \
        "what to fix comes first, then the root cause, then the table"
    assert html.count('<dl class="kinds">') == 1, "the kinds are defined once per page"
    for kind, meaning in SEVERITY_MEANINGS.items():
        assert f"<dt>{kind}</dt><dd>{meaning.replace(chr(39), '&#x27;')}</dd>" in html, f"{kind} is not defined"
    md = to_markdown(corpus_report("bug_extrinsic_lock_band"))
    assert md.index("## What to fix first") < md.index("## Root causes"), md[:800]
    assert re.search(r"^1\. \[ZYX\] root cause \(convention\)", md, re.M), md[:800]


def test_the_kinds_mean_what_the_failures_page_says() -> None:
    """One wording: the failures page's table of severities is the reports' own."""
    text = (ROOT / "docs" / "failures.md").read_text()
    for kind, meaning in SEVERITY_MEANINGS.items():
        row = re.search(rf"^\| `{kind}` \| (.*?) \|", text, re.M)
        assert row and row.group(1) == meaning, \
            f"docs/failures.md defines {kind} as {row.group(1) if row else None!r}; the reports say {meaning!r}"


def test_the_corner_plot_draws_the_truth(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Each histogram marks the maximum likelihood (black), the 95% interval (dashed) and the truth
    (red), and a key says which is which."""
    import matplotlib.figure

    from eulerlab.fitting import _plots

    drawn: list[matplotlib.figure.Figure] = []
    save = _plots.save_figure
    monkeypatch.setattr(_plots, "save_figure", lambda fig, path, **kw: (drawn.append(fig), save(fig, path, **kw))[1])
    truth = np.array([0.4, np.pi / 2 - 0.003, -0.7])
    m = eulerlab.compose(truth, "ZYX") + 0.01 * np.random.default_rng(3).standard_normal((3, 3))
    post = posterior(m, "ZYX", sigma=0.01, method="exact", n_samples=4000, seed=0)
    corner_plot(post, tmp_path / "truth.png", truth=truth)
    axes = drawn[0].axes
    for k in range(3):
        lines = axes[4 * k + k].get_lines()  # the diagonal of the 3 x 4 grid
        red = [float(np.asarray(line.get_xdata())[0]) for line in lines if line.get_color() == "C3"]
        dashed = [line for line in lines if line.get_linestyle() == "--"]
        assert red == pytest.approx([np.degrees(truth[k])]), f"a{k + 1}: the truth should be drawn in red, got {red}"
        assert len(dashed) == 2, f"a{k + 1}: the 95% interval's two edges should be dashed, got {len(dashed)}"
    key = [t.get_text() for t in axes[11].get_legend().get_texts()]
    assert key == ["maximum likelihood", "95% interval (posterior)", "truth"], key
    page = HtmlReport("t")
    page.add_posterior("near the lock", post, truth=truth)
    assert "red: the truth" in page.to_html() and "dashed: the 95% interval" in page.to_html()


def test_the_lock_profile_never_calls_fine_what_the_table_calls_failing(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The profile's rotations are not the table's samples: a convention whose profile stays within
    the precision target but whose table row fails is still drawn and named, with the table's words."""
    import matplotlib.figure

    from eulerlab.properties import _plots

    drawn: list[matplotlib.figure.Figure] = []
    save = _plots.save_figure
    monkeypatch.setattr(_plots, "save_figure", lambda fig, path, **kw: (drawn.append(fig), save(fig, path, **kw))[1])
    with load_target("eulerlab", isolate=False) as target:
        profiles = [lock_profile(target, seq) for seq in ("ZYX", "XYZ")]
    assert max(p.worst() for p in profiles) <= 4e-15, "eulerlab's own profiles are within the precision target"
    lock_profile_plot(profiles, tmp_path / "flagged.png", failing={"ZYX": "precision[near-lock] 1e-12"})
    legend = [t.get_text() for t in drawn[0].axes[0].get_legend().get_texts()]
    assert any(e.startswith("ZYX: worst ") and e.endswith(" here; the table: precision[near-lock] 1e-12")
               for e in legend), f"the convention the table fails should be named with its words: {legend}"
    assert "1 within the precision target, here and in the table" in legend, legend
