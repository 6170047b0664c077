"""A self-contained HTML report: conformance tables with counterexamples, figures, fit tables.

:class:`HtmlReport` collects sections and writes a directory with ``index.html`` (one file, the
figures inlined as base64 PNG, readable from disk without a server), the same figures as PNG files
and ``report.json`` with the data behind every section (for ``NAME.html``: ``NAME-<figure>.png`` and
``NAME.data.json`` beside it; :meth:`HtmlReport.paths` lists them)::

    page = HtmlReport("eulerlab check scipy")
    page.add_check(report, profiles)       # table, failures with reproduction, lock-distance plot
    page.add_fit("Fits", result)           # angles +- standard errors per row
    page.add_posterior(post)               # corner plot and summary
    page.write("report")                   # -> report/index.html
"""

from __future__ import annotations

import base64
import datetime
import html
import math
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import __version__
from .._json import JsonValue, dumps, strict_object
from .._text import printable
from ..io import atomic_write_many
from ..properties import FAMILIES, MARGINAL, SEVERITY_MEANINGS, lock_profile_plot
from ._matrix import Matrix
from ._report import (
    ERROR_HEADER,
    counterexample_error,
    fix_first,
    measured_line,
    recorded_runs,
    root_cause_lines,
    run_lines,
    summary_rows,
    verdict,
)

if TYPE_CHECKING:
    from ..fitting import FitResult, PosteriorResult, SeriesResult
    from ..properties import CheckReport, LockProfile, PropertyResult

__all__ = ["HtmlReport"]

#: the page's generator mark: a page (and the files beside it) is replaced only if it carries it
_GENERATOR = "eulerlab"
#: how much of an existing file is read to tell whether it is an earlier eulerlab report's
_SNIFF_BYTES = 1 << 16


def _ours(role: str, path: Path) -> bool:
    """Whether the existing ``path`` is the ``role`` file of an earlier eulerlab report: a page with
    the generator mark (or, before the mark, the ``eulerlab VERSION`` line), the JSON behind it
    (an ``"eulerlab"`` field), or an empty file (nothing to lose)."""
    try:
        with open(path, "rb") as f:
            head = f.read(_SNIFF_BYTES)
    except OSError:
        return False
    if not head:
        return True
    if role == "page":
        return head.startswith(b"<!DOCTYPE html>") and (
            f'<meta name=generator content="{_GENERATOR} '.encode() in head or b'<p class="meta">' in head
            and b"eulerlab " in head)
    if role == "data":
        return head.lstrip().startswith(b"{") and b'"eulerlab": "' in head
    return False


def _refuse_foreign(files: dict[str, Path], *, named: Path, option: str) -> None:
    """Refuse to replace a file that is not an earlier report's: the page and its JSON are
    replaced only when they carry eulerlab's mark, a figure only beside an earlier report's page
    (a figure cannot say who drew it). The file the user named (``NAME.html``) is theirs to
    replace, as any output path; the ones the report puts beside it or inside a folder are not.

    Raises:
        ValueError: naming the option, the file and how to go on.
    """
    page_ours = files["page"].is_file() and _ours("page", files["page"])
    for role, path in files.items():
        if path == named or not (path.exists() or path.is_symlink()):
            continue
        kind = role if role in ("page", "data") else "figure"
        ok = _ours(kind, path) if kind != "figure" else page_ours or path.stat().st_size == 0
        if not ok or not path.is_file():
            raise ValueError(f"{option} {str(named)!r}: {str(path)!r} exists and is not part of an earlier eulerlab "
                             "report, so it is not replaced (nothing was written: choose another folder, or remove "
                             "it)")


_CSS = """
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0 auto; max-width: 1180px;
       padding: 1.5em 2em 4em; color: #1d2430; background: #fff; }
h1 { font-size: 1.7em; margin-bottom: 0.1em; } h2 { margin-top: 2.2em; border-bottom: 2px solid #dde3ea; }
h3 { margin-top: 1.6em; } .meta { color: #5b6673; margin-top: 0; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.92em; }
th, td { border: 1px solid #d5dbe2; padding: 0.28em 0.65em; text-align: left; vertical-align: top; }
th { background: #f0f3f6; } td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.pass { color: #1a7f37; font-weight: 600; } .fail { color: #c62828; font-weight: 700; }
.skip { color: #8a939d; } .not-run, .incomplete { color: #9a6700; font-weight: 700; } .verdict { font-size: 1.1em; }
.fixfirst { border-left: 4px solid #1565c0; background: #f3f7fd; padding: 0.2em 1em; margin: 0.8em 0; }
dl.kinds { display: grid; grid-template-columns: max-content auto; gap: 0.2em 1em; font-size: 0.9em; }
dl.kinds dt { font-weight: bold; } dl.kinds dd { margin: 0; }
.rootcause { border-left: 4px solid #c62828; background: #fdf3f3; padding: 0.2em 1em; margin: 0.8em 0; }
details { margin: 0.5em 0; border: 1px solid #e3e7ec; border-radius: 6px; padding: 0.4em 0.8em; }
summary { cursor: pointer; font-weight: 600; } code, pre { font: 0.86em/1.4 ui-monospace, Menlo, monospace; }
pre { background: #f6f8fa; padding: 0.6em 0.8em; overflow-x: auto; white-space: pre-wrap; word-break: break-all; }
button.copy { float: right; font-size: 0.8em; } figure { margin: 1em 0; } figcaption { color: #5b6673; }
img { max-width: 100%; height: auto; border: 1px solid #eef1f4; }
nav a { margin-right: 1em; } p.note { color: #5b6673; }
"""

# The one script: copy buttons for the reproduction snippets (no network, no framework).
_SCRIPT = """
document.querySelectorAll("button.copy").forEach(function (b) {
  b.addEventListener("click", function () {
    var text = b.parentElement.querySelector("code").textContent;
    if (navigator.clipboard) { navigator.clipboard.writeText(text).catch(function () {}); }
    b.textContent = "copied";
  });
});
"""


def _e(x: object) -> str:
    """Text as inert HTML: entities for ``<>&"'``, control and bidi characters as visible escapes."""
    return html.escape(printable(x, single_line=False), quote=True)


def _fmt_err(x: float | None) -> str:
    if x is None:
        return ""
    return "inf" if not math.isfinite(x) else f"{x:.2g}"


def _status(status: str) -> str:
    return f'<span class="{_e(status)}">{_e(status)}</span>'


@dataclass
class _Figure:
    name: str
    png: bytes
    caption: str


@dataclass
class HtmlReport:
    """Sections of a report, in the order they are added; :meth:`write` renders them.

    Attributes:
        title: the page's heading.
        subtitle: one line under it (what was run).
    """

    title: str
    subtitle: str = ""
    _body: list[str] = field(default_factory=list)
    _toc: list[tuple[str, str]] = field(default_factory=list)
    _figures: list[_Figure] = field(default_factory=list)
    _data: dict[str, JsonValue] = field(default_factory=dict)
    _opened: dict[str, bool] = field(default_factory=dict)
    _kinds_defined: bool = False

    # -- building blocks -----------------------------------------------------------------------

    def add_heading(self, text: str, intro: str = "") -> None:
        """A new section (listed in the page's contents) with an optional paragraph."""
        anchor = f"s{len(self._toc) + 1}"
        self._toc.append((anchor, text))
        self._body.append(f'<h2 id="{anchor}">{_e(text)}</h2>')
        if intro:
            self.add_text(intro)

    def add_text(self, text: str, *, note: bool = False) -> None:
        """A paragraph of plain text (escaped)."""
        self._body.append(f'<p{" class=note" if note else ""}>{_e(text)}</p>')

    def add_table(self, header: Sequence[str], rows: Sequence[Sequence[object]], *, numeric: Sequence[int] = (),
                  raw: bool = False) -> None:
        """A table; ``numeric`` column indices are right-aligned; ``raw`` cells are trusted HTML."""
        cell = (lambda v: str(v)) if raw else _e
        out = ["<table><thead><tr>", *(f"<th>{_e(h)}</th>" for h in header), "</tr></thead><tbody>"]
        for row in rows:
            out.append("<tr>" + "".join(
                f'<td{" class=num" if k in numeric else ""}>{cell(v)}</td>' for k, v in enumerate(row)) + "</tr>")
        out.append("</tbody></table>")
        self._body.append("".join(out))

    def add_figure(self, name: str, draw: Callable[[Path], object], caption: str = "") -> None:
        """A figure: ``draw(path)`` writes a PNG there (the eulerlab plotting functions do);
        ``name`` is its file name in the report directory (without ``.png``); a name already used
        on this page gets ``-2``, ``-3``, ... so that no figure overwrites another."""
        used = {fig.name for fig in self._figures}
        base, k = name, 2
        while name in used:
            name, k = f"{base}-{k}", k + 1
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"{name}.png"
            draw(path)
            png = path.read_bytes()
        if not png.startswith(b"\x89PNG"):
            raise ValueError(f"figure {name!r}: the drawing function did not write a PNG")
        self._figures.append(_Figure(name, png, caption))
        src = "data:image/png;base64," + base64.b64encode(png).decode("ascii")
        self._body.append(f'<figure><img src="{src}" alt="{_e(caption or name)}">'
                          f'<figcaption>{_e(caption)}</figcaption></figure>')

    def add_data(self, key: str, value: object) -> None:
        """Data behind a section, written to the page's JSON (``report.json`` / ``NAME.data.json``)
        under ``key``, as strict JSON (see :func:`eulerlab._json.strict_json`)."""
        self._data.update(strict_object({key: value}))

    # -- eulerlab results ------------------------------------------------------------------------

    def add_conformance(self, reports: Sequence[CheckReport]) -> None:
        """One row per checked implementation, one column per property family: pass / fail and the
        worst error (the conformance-matrix view of several checks), led by the root causes."""

        m = Matrix(reports={r.target: r for r in reports})
        rows = []
        for r in reports:
            cells = []
            for fam in FAMILIES:
                status, err, _ = m.cell(r.target, fam)
                cells.append(_status(status) + (f" {_fmt_err(err)}" if status != "skip" else ""))
            verdict = _status({0: "pass", 1: "fail"}.get(r.exit_code, "incomplete"))
            rows.append([_e(r.target), str(len(r.seqs)), verdict, _e(m.root_cause_cell(r.target)), *cells])
        self.add_table(["implementation", "conventions", "verdict", "root cause", *FAMILIES], rows, raw=True)

    def add_check(self, report: CheckReport, profiles: Sequence[LockProfile | None] = (), *, intro: str = "",
                  max_failures: int = 60) -> None:
        """A check: its root causes and what is still wrong under the identified convention (when
        one cause explains many failures), the verdict, the table (properties merged across
        conventions where they agree), each failure with its counterexample, exact bits and a
        reproduction snippet (the re-run's first; declared ones a root cause explains are marked),
        and the round-trip error against distance to the lock per convention; ``intro`` is a
        paragraph under the heading."""

        self._body.append(f"<h3>{_e(report.target)}</h3>")
        if intro:
            self.add_text(intro)
        todo = fix_first(report)
        if todo:
            self._body.append('<div class="fixfirst"><p><strong>What to fix first</strong></p><ol>'
                              + "".join(f"<li>{_e(line)}</li>" for line in todo) + "</ol></div>")
            self._define_kinds()
        causes = root_cause_lines(report)
        if causes:
            self._body.append('<div class="rootcause"><p><strong>Root cause</strong></p><ul>'
                              + "".join(f"<li>{_e(line)}</li>" for line in causes) + "</ul></div>")
        head, _, rest = verdict(report).partition(": ")
        shown = {"FAIL": "fail", "INCOMPLETE": "incomplete"}.get(head, "pass")
        n = len(report.seqs)
        limits = f", {report.limits}" if report.limits else ""
        self._body.append(f'<p class="verdict">{_status(shown)}: {_e(rest)}; '
                          f'{n} convention{"s" if n != 1 else ""}{_e(limits)}; {report.seconds:.1f} s</p>')
        self.add_table(["family", "property", "convention", "status", "severity", ERROR_HEADER, "rows"],
                       [[_e(x.family), _e(x.property), _e(x.seqs), _status(x.status), _e(x.severity), _e(x.error),
                         _e(x.rows)] for x in summary_rows(report)], numeric=(5,), raw=True)
        groups: dict[str, list[PropertyResult]] = {}
        for r in report.as_identified:
            if r.status == "fail":
                groups.setdefault(f"as identified ({r.seq}): {r.family}: {r.name}", []).append(r)
        for r in report.failed:
            groups.setdefault(f"{r.family}: {r.name}", []).append(r)
        # each group's worst row; the marginal ones (under MARGINAL x their bound) after the others
        worst = {label: max(rs, key=lambda x: x.max_error if x.max_error is not None else -math.inf)
                 for label, rs in groups.items()}
        ordered = sorted(groups.items(), key=lambda item: worst[item[0]].marginal)
        for label, rs in ordered[:max_failures]:
            r = worst[label]
            seqs = ", ".join(x.seq for x in rs)
            where = f"on {seqs}" if len(rs) <= 6 else f"on {len(rs)} conventions"
            cause = report.explained_by(r)
            because = f" (follows from the root cause: {cause.kind})" if cause is not None else ""
            cx = r.counterexample or {}
            opened = "" if self._opened.get(report.target) or cause is not None else " open"
            marginal = ", marginal" if r.marginal else ""
            parts = [f"<details{opened}><summary>{_e(label)} &mdash; {_e(r.severity or '')}{marginal}, fails "
                     f"{_e(where)}; worst error {_e(_fmt_err(r.max_error))} [{_e(r.seq)}]{_e(because)}</summary>"
                     f"<p>{_e(r.detail)}</p><p><strong>{_e(measured_line(r))}</strong> [{_e(r.seq)}]</p>"
                     + (f"<p>conventions: {_e(seqs)}</p>" if len(rs) > 6 else "")]
            if cx:
                parts.append(f"<p>counterexample [{_e(r.seq)}]:</p><pre><code>{_e(cx.get('input'))}</code></pre>"
                             f"<p>exact bits:</p><pre><code>{_e(cx.get('input_hex'))}</code></pre>"
                             f"<p>output ({_e(counterexample_error(r))}):</p><pre><code>{_e(cx.get('output'))}"
                             "</code></pre>")
            flaky = r.not_reproduced or {}
            if flaky:
                runs = "".join(f"<li>{_e(line)}</li>" for line in run_lines(recorded_runs(flaky)))
                parts.append(f"<p>not reproduced (flaky) [{_e(r.seq)}]:</p><pre><code>{_e(flaky.get('input'))}"
                             f"</code></pre><ul>{runs}</ul>")
            if r.repro:
                parts.append(f'<p>{"call it again" if flaky else "reproduce"}:</p><pre><button class="copy" '
                             f'type="button">copy</button><code>{_e(r.repro)}</code></pre>')
            parts.append("</details>")
            if opened:
                self._opened[report.target] = True  # the first failure worth showing of each check is open
            self._body.append("".join(parts))
        if len(groups) > max_failures:
            self.add_text(f"... and {len(groups) - max_failures} more failing properties (all of them are in the "
                          "JSON beside this page).", note=True)
        for note in report.notes:
            self.add_text(note, note=True)
        found = [p for p in profiles if p is not None]
        if found:
            failing: dict[str, str] = {}
            for r in report.results:  # what the table says fails in the families the profile measures
                if r.status == "fail" and r.family in ("round-trip", "precision") and r.seq not in failing:
                    failing[r.seq] = f"{r.name} {_fmt_err(r.max_error)}"
            self.add_figure(self.lock_profile_figure(report.target),
                            lambda path: lock_profile_plot(found, path, failing=failing),
                            f"{report.target}: max |compose(decompose(R)) - R| (eulerlab's compose of its angles) for "
                            "rotations at exact distances from the lock: per convention the worst error at each "
                            "distance, those above the precision target or the tolerance in colour and named, and so "
                            "is every convention the table finds failing round-trip or precision, with what it found.")
        self.add_data(f"check {report.target}", {"report": report.to_json(),
                                                 "lock_profiles": [p.to_json() for p in found]})

    def _define_kinds(self) -> None:
        """The kinds of failure, defined once per page (before the first check that has one)."""
        if self._kinds_defined:
            return
        self._kinds_defined = True
        items = [*SEVERITY_MEANINGS.items(), ("marginal", f"a failure under {MARGINAL:g}x its bound: real, fixed last")]
        self._body.append('<dl class="kinds">' + "".join(f"<dt>{_e(k)}</dt><dd>{_e(v)}</dd>" for k, v in items)
                          + "</dl>")

    def add_fit(self, title: str, result: FitResult, *, degrees: bool = True,
                labels: Sequence[str] | None = None, truth: np.ndarray | None = None, max_rows: int = 50) -> None:
        """A fit table: per row the status, angles +- standard errors, residual, what is
        identifiable near the lock and, given ``truth`` ((n, k) radians), the truth beside it."""
        scale, unit = (180 / math.pi, "deg") if degrees else (1.0, "rad")
        cols = result.columns()  # the fit's one column form (as the Zarr / Parquet stores hold it)
        angles, stderr, status, residual, locked = (cols[c] for c in ("angles", "stderr", "status", "residual",
                                                                      "locked"))
        k = angles.shape[1]
        sigma = np.asarray(result.sigma, dtype=np.float64).reshape(-1)
        names = labels or [f"a{i + 1}" for i in range(k)]
        header = ["row", "status", *(f"{n} ({unit})" for n in names), "residual", "sigma", "lock"]
        if truth is not None:
            header.append(f"truth ({unit})")
        rows: list[list[object]] = []
        for i in range(min(len(angles), max_rows)):
            ok = status[i] == "ok"
            cells: list[object] = [i, status[i]]
            cells += [f"{angles[i, j] * scale:+.4f} ± {stderr[i, j] * scale:.2g}" if ok else "" for j in range(k)]
            cells += [f"{residual[i]:.2g}" if ok else "", f"{sigma[i]:.2g}" if ok else "",
                      result.identifiable(i, degrees=degrees) if ok and result.kappa.size and locked[i] else ""]
            if truth is not None:
                cells.append(", ".join(f"{v * scale:+.4f}" for v in np.reshape(truth, (-1, k))[i]))
            rows.append(cells)
        self._body.append(f"<h3>{_e(title)}</h3>")
        self.add_table(header, rows, numeric=range(2, 2 + k))
        if len(angles) > max_rows:
            self.add_text(f"first {max_rows} of {len(angles)} rows (all of them are in the JSON beside this page)",
                          note=True)
        self.add_data(f"fit {title}", {"seq": result.seq, "angles": angles, "stderr": stderr, "residual": residual,
                                       "sigma": sigma, "status": status, "locked": locked, "truth": truth})

    def add_series(self, title: str, series: SeriesResult, *, truth: np.ndarray | None = None) -> None:
        """The figure of a fitted series (see :func:`eulerlab.fitting.series_plot`)."""
        from ..fitting import series_plot

        self._body.append(f"<h3>{_e(title)}</h3>")
        self.add_figure("series", lambda path: series_plot(series, path, truth=truth, title=title),
                        "Fitted angles (truth dotted, near-lock samples shaded) and the identifiable combination.")
        self.add_data(f"series {title}", {"seq": series.seq, "t": series.timestamps, "angles": series.angles,
                                          "near_lock": series.near_lock, "truth": truth})

    def add_posterior(self, title: str, post: PosteriorResult, *, truth: np.ndarray | None = None) -> None:
        """The corner plot and a summary table (means, sd, intervals, ESS; the identifiable
        combination; the ridge)."""
        from ..fitting import corner_plot

        s = post.summary()
        deg = 180 / math.pi
        rows = [[f"a{k + 1}", f"{a['mean'] * deg:+.4f}", f"{a['sd'] * deg:.3g}",
                 f"[{a['interval'][0] * deg:+.4f}, {a['interval'][1] * deg:+.4f}]", f"{a['ess']:.0f}",
                 "" if truth is None else f"{truth[k] * deg:+.4f}"] for k, a in enumerate(s["angles"])]
        ident = s["identifiable"]
        lo, hi = ident["interval"]
        rows.append([f"{ident['combination']} (identifiable)", f"{ident['mean'] * deg:+.4f}",
                     f"{ident['sd'] * deg:.3g}", f"[{lo * deg:+.4f}, {hi * deg:+.4f}]", f"{ident['ess']:.0f}", ""])
        self._body.append(f"<h3>{_e(title)}</h3>")
        self.add_table(["quantity", "mean (deg)", "sd (deg)", "95% interval (deg)", "ESS", "truth (deg)"], rows,
                       numeric=(1, 2, 4, 5))
        d1, d3 = s["ridge"]["direction (a1, a3)"]
        self.add_text(f"ridge direction (a1, a3) = ({d1:+.3f}, {d3:+.3f}), elongation "
                      f"{s['ridge']['elongation']:.3g}; acceptance {post.acceptance:.2f}", note=True)
        self.add_figure("posterior", lambda path: corner_plot(post, path, truth=truth),
                        "emcee posterior (tangent-space sampler, Haar prior): the angles, and the identifiable "
                        "combination on the right. Black: the maximum-likelihood value; dashed: the 95% interval"
                        + ("; red: the truth the data were simulated from." if truth is not None else "."))
        self.add_data(f"posterior {title}", {"summary": s, "truth": truth})

    # -- output ----------------------------------------------------------------------------------

    def to_html(self) -> str:
        """The whole page as one string."""
        stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
        nav = " ".join(f'<a href="#{a}">{_e(t)}</a>' for a, t in self._toc)
        sub = f"{_e(self.subtitle)} &middot; " if self.subtitle else ""
        return ("<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8>"
                f'<meta name=generator content="{_GENERATOR} {_e(__version__)}">'
                '<meta name=viewport content="width=device-width, initial-scale=1">'
                f"<title>{_e(self.title)}</title><style>{_CSS}</style></head><body>"
                f'<h1>{_e(self.title)}</h1><p class="meta">{sub}eulerlab {_e(__version__)} &middot; {stamp}</p>'
                f"<nav>{nav}</nav>" + "\n".join(self._body) + f"<script>{_SCRIPT}</script></body></html>\n")

    @staticmethod
    def lock_profile_figure(target: str) -> str:
        """The name :meth:`add_check` gives the lock-profile figure of ``target`` (for :meth:`paths`)."""
        return "lock-profile-" + "".join(c if c.isalnum() else "-" for c in target).strip("-")

    @staticmethod
    def paths(path: str | Path, figures: Sequence[str] = (), *, option: str = "HTML report path") -> dict[str, Path]:
        """Where :meth:`write` puts each file for ``path``: ``{"page": ..., "data": ..., "figure NAME":
        ...}`` (``figures`` are figure names without ``.png``). Commands hand these to
        :func:`eulerlab.io._output.check_outputs` before the work starts.

        ``path`` is a directory (``index.html``, ``report.json`` and ``<figure>.png`` go in it) or a
        file ending in ``.html`` (``NAME.html``, ``NAME.data.json`` and ``NAME-<figure>.png`` go
        beside it, so a ``--json NAME.json`` of the same run is kept).

        Raises:
            ValueError: ``path`` is an existing file that does not end in ``.html`` (the message
                starts with ``option``).
        """
        target = Path(path)
        if target.suffix.lower() in (".html", ".htm"):
            out, prefix = target.parent, f"{target.stem}-"
            files = {"page": target, "data": target.with_name(f"{target.stem}.data.json")}
        else:
            if target.exists() and not target.is_dir():
                raise ValueError(f"{option} {str(target)!r} is a file; expected a folder or a file name ending "
                                 "in .html")
            out, prefix = target, ""
            files = {"page": target / "index.html", "data": target / "report.json"}
        files.update({f"figure {name}": out / f"{prefix}{name}.png" for name in figures})
        _refuse_foreign(files, named=target, option=option)
        return files

    def outputs(self, path: str | Path) -> list[Path]:
        """Every file :meth:`write` would write for ``path``, the page first (see :meth:`paths`)."""
        return list(self.paths(path, [fig.name for fig in self._figures]).values())

    def write(self, path: str | Path) -> Path:
        """Write the page, its PNG figures and the JSON behind it (strict JSON; see
        :mod:`eulerlab.io._output`); returns the page's path. Where the files go: :meth:`paths`.

        Everything is rendered before any file is touched, and all the files are renamed into place
        only once every one of them is complete: a failure leaves the previous report as it was.
        """
        files = self.paths(path, [fig.name for fig in self._figures])
        contents: dict[str | Path, str | bytes] = {}
        for fig in self._figures:
            contents[files[f"figure {fig.name}"]] = fig.png
        contents[files["data"]] = dumps({"title": self.title, "eulerlab": __version__, **self._data})
        contents[files["page"]] = self.to_html()  # last: the page appears once what it refers to is there
        atomic_write_many(contents)
        return files["page"]
