"""Outputs that cannot lie or be lost (issue 11): every file eulerlab writes is written atomically,
checked before the work starts, strict JSON (null plus a ``<key>_nonfinite`` field, never NaN or
Infinity tokens); two outputs of one run never share a path; messages print user text as is."""

from __future__ import annotations

import json
import math
import shutil
from io import StringIO
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

from eulerlab import _json
from eulerlab._text import markdown_cell
from eulerlab.cli import main
from eulerlab.conformance._html import HtmlReport
from eulerlab.io import _output
from eulerlab.properties._results import CheckReport, PropertyResult

ROOT = Path(__file__).resolve().parents[1]
CORPUS = Path(__file__).parent / "corpus"
NAN, INF = float("nan"), float("inf")


def _strict_loads(text: str) -> Any:
    """``json.loads`` that refuses the NaN / Infinity / -Infinity tokens."""
    def refuse(token: str) -> None:
        raise AssertionError(f"non-strict JSON token {token!r} in the output")
    return json.loads(text, parse_constant=refuse)


def _leftovers(folder: Path) -> list[str]:
    """Temporary files (``.NAME.XXXX.tmp``, probes) left anywhere under ``folder``."""
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*.tmp"))


def _console() -> tuple[Console, StringIO]:
    buf = StringIO()
    return Console(file=buf, width=200), buf


# -- strict JSON ---------------------------------------------------------------------------------

STRICT_CASES = {
    "finite-unchanged": ({"a": 1.5, "b": None, "c": "x"}, {"a": 1.5, "b": None, "c": "x"}),
    "inf": ({"max_error": INF}, {"max_error": None, "max_error_nonfinite": "inf"}),
    "minus-inf": ({"e": -INF}, {"e": None, "e_nonfinite": "-inf"}),
    "nan": ({"e": NAN}, {"e": None, "e_nonfinite": "nan"}),
    "numpy-scalar": ({"e": np.float32("inf"), "n": np.int64(3)}, {"e": None, "e_nonfinite": "inf", "n": 3}),
    "array": ({"error": np.array([0.5, INF, NAN, -INF])},
              {"error": [0.5, None, None, None], "error_nonfinite": {"inf": [[1]], "nan": [[2]], "-inf": [[3]]}}),
    "matrix": ({"m": [[1.0, NAN], [0.0, 1.0]]}, {"m": [[1.0, None], [0.0, 1.0]], "m_nonfinite": {"nan": [[0, 1]]}}),
    "finite-array-no-sibling": ({"m": np.eye(2)}, {"m": [[1.0, 0.0], [0.0, 1.0]]}),
    "objects-in-a-list": ({"rows": [{"x": INF}, {"x": 1.0}]},
                          {"rows": [{"x": None, "x_nonfinite": "inf"}, {"x": 1.0}]}),
    "tuple-and-path-keys": ({1: (1, 2), "p": Path("a/b")}, {"1": [1, 2], "p": "a/b"}),
    "sibling-right-after-its-key": ({"a": INF, "z": 1}, {"a": None, "a_nonfinite": "inf", "z": 1}),
}


@pytest.mark.parametrize("data, expected", STRICT_CASES.values(), ids=STRICT_CASES.keys())
def test_strict_json(data: Any, expected: Any) -> None:
    got = _json.strict_json(data)
    assert got == expected and list(got) == list(expected), f"strict_json({data!r}) = {got!r}, expected {expected!r}"
    assert _strict_loads(_json.dumps(data)) == expected
    assert _json.strict_json(got) == got, "strict_json applied twice should change nothing"


@pytest.mark.parametrize("data", [[NAN], INF, (1.0, -INF)], ids=["list", "bare-number", "tuple"])
def test_strict_json_refuses_a_nonfinite_number_outside_an_object(data: Any) -> None:
    with pytest.raises(ValueError, match="outside an object"):
        _json.strict_json(data)


def test_strict_json_refuses_a_sibling_that_says_something_else() -> None:
    with pytest.raises(ValueError, match="'e_nonfinite'.*already holds 'nan'"):
        _json.strict_json({"e": INF, "e_nonfinite": "nan"})


def test_report_json_keeps_nonfinite_as_null_with_reason(tmp_path: Path) -> None:
    cx = {"input": [1.0, 2.0, 3.0], "input_hex": ["0x1p+0"], "output": [NAN, 0.0, INF], "error": INF}
    report = CheckReport("impl.py", ["ZYX"], [PropertyResult("round-trip[near-lock]", "round-trip", "ZYX", "fail",
                                                             INF, cx, "NaN out")])
    data = _strict_loads(_json.dumps(report.to_json()))
    prop = data["properties"][0]
    assert (prop["max_error"], prop["max_error_nonfinite"]) == (None, "inf"), prop
    c = prop["counterexample"]
    assert (c["error"], c["error_nonfinite"]) == (None, "inf"), c
    assert c["output"] == [None, 0.0, None] and c["output_nonfinite"] == {"nan": [[0]], "inf": [[2]]}, c
    path = report.write_json(tmp_path / "r.json")
    assert _strict_loads(path.read_text()) == data


# -- atomic writes ------------------------------------------------------------------------------


class Boom(RuntimeError):
    """The failure injected half way through a write."""


def test_atomic_path_keeps_the_old_file_when_the_write_fails(tmp_path: Path) -> None:
    dest = tmp_path / "r.json"
    dest.write_text("old")
    with pytest.raises(Boom), _output.atomic_path(dest) as tmp:
        tmp.write_text('{"half": ')  # a serializer that dies after writing part of the file
        raise Boom
    assert dest.read_text() == "old", "a failed write must leave the old file as it was"
    assert _leftovers(tmp_path) == [], "a failed write must remove its temporary file"


class _Rows:
    """Rows of a block as a sink takes them: their JSON bytes, numbered from the block's start."""

    def __init__(self, texts: list[str]):
        self.texts = texts

    def columns(self, timestamps: Any = None) -> dict[str, Any]:
        return {}

    def json_bytes(self, start: int = 0, *, lines: Any = None, timestamps: Any = None, scale: float = 1.0) -> bytes:
        return ",\n".join(f'{{"row": {start + i}, "x": {t}}}' for i, t in enumerate(self.texts)).encode()


class _Block:
    def __init__(self, start: int, size: int):
        self.start, self.size, self.lines, self.timestamps, self.done, self.total = start, size, None, None, 0, 0


def test_json_rows_streams_head_rows_and_tail_as_bytes(tmp_path: Path) -> None:
    """``--json``'s sink writes the head, each block's rows (an empty block adds nothing, not even a
    separator), the tail, byte for byte, and moves the document into place only on close; abort
    leaves the old file as it was and no temporary file."""
    from eulerlab.io import JsonRows

    dest = tmp_path / "r.json"
    sink = JsonRows(dest, '{"head": "\u00e9", "rows": [\n')
    for start, texts in ((0, ["1", "2"]), (2, []), (2, ["3.5"])):
        sink.write(_Rows(texts), _Block(start, len(texts)))
    assert not dest.exists(), "nothing is in place before close"
    sink.close("\n]}\n")
    want = '{"head": "\u00e9", "rows": [\n{"row": 0, "x": 1},\n{"row": 1, "x": 2},\n{"row": 2, "x": 3.5}\n]}\n'
    assert dest.read_bytes() == want.encode(), dest.read_bytes()
    assert _strict_loads(dest.read_text())["rows"][2] == {"row": 2, "x": 3.5}
    sink = JsonRows(dest, "[")
    sink.write(_Rows(["9"]), _Block(0, 1))
    sink.abort()
    assert dest.read_bytes() == want.encode(), "an aborted document must leave the old file as it was"
    assert _leftovers(tmp_path) == [] and [p.name for p in tmp_path.iterdir()] == ["r.json"]


def test_atomic_write_replaces_with_normal_permissions(tmp_path: Path) -> None:
    dest = _output.atomic_write(tmp_path / "new" / "r.md", "# new\n")
    assert dest.read_text() == "# new\n" and _leftovers(tmp_path) == []
    mode = dest.stat().st_mode & 0o777
    assert mode == 0o666 & ~_output._umask(), f"expected the umask's permissions, got {oct(mode)} (mkstemp's 0600?)"


def test_write_json_with_unserialisable_data_leaves_the_old_file(tmp_path: Path) -> None:
    dest = tmp_path / "r.json"
    dest.write_text("old")
    with pytest.raises(TypeError):
        _output.write_json(dest, {"x": object()})
    assert dest.read_text() == "old" and _leftovers(tmp_path) == []


def test_atomic_write_many_touches_nothing_when_one_file_fails(tmp_path: Path,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "page.html").write_text("old page")
    real = Path.write_bytes

    def failing(self: Path, data: bytes) -> int:
        real(self, data[:3])  # half written
        raise Boom

    monkeypatch.setattr(Path, "write_bytes", failing)
    with pytest.raises(Boom):
        _output.atomic_write_many({tmp_path / "a.json": "{}", tmp_path / "fig.png": b"\x89PNG...",
                                   tmp_path / "page.html": "new page"})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["page.html"], "no file may appear when one write fails"
    assert (tmp_path / "page.html").read_text() == "old page"


def test_save_figure_keeps_the_old_png_when_savefig_fails(tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dest = tmp_path / "fig.png"
    dest.write_bytes(b"old png")
    fig = plt.figure()
    fig.canvas.mpl_connect("draw_event", lambda event: (_ for _ in ()).throw(Boom()))  # raises while drawing
    with pytest.raises(Boom):
        _output.save_figure(fig, dest)
    assert dest.read_bytes() == b"old png" and _leftovers(tmp_path) == []
    assert not plt.fignum_exists(fig.number), "the figure should be closed even when saving fails"


def test_save_figure_writes_the_format_of_the_suffix(tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    png = _output.save_figure(plt.figure(), tmp_path / "a.png")
    svg = _output.save_figure(plt.figure(), tmp_path / "a.svg")
    assert png.read_bytes().startswith(b"\x89PNG"), "a .png path should get PNG bytes"
    assert b"<svg" in svg.read_bytes()[:500], "a .svg path should get SVG, not PNG written to a .svg name"


def _page_with_figure() -> HtmlReport:
    page = HtmlReport("t")
    page.add_figure("fig", lambda p: _output.atomic_write(p, b"\x89PNG fake"))
    page.add_data("d", {"e": INF})
    return page


def test_html_write_failure_leaves_the_previous_report(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "r.html").write_text("old page")
    page = _page_with_figure()
    monkeypatch.setattr(HtmlReport, "to_html", lambda self: (_ for _ in ()).throw(Boom()))
    with pytest.raises(Boom):
        page.write(tmp_path / "r.html")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.html"] and (tmp_path / "r.html").read_text() == "old page"


@pytest.mark.parametrize("name, expected", [
    ("r.html", ["r.html", "r.data.json", "r-fig.png", "r-fig-2.png"]),
    ("out", ["out/index.html", "out/report.json", "out/fig.png", "out/fig-2.png"]),
], ids=["html-file", "folder"])
def test_html_outputs_are_what_write_writes(name: str, expected: list[str], tmp_path: Path) -> None:
    page = _page_with_figure()
    page.add_figure("fig", lambda p: _output.atomic_write(p, b"\x89PNG other"))  # same name: must not overwrite
    listed = [str(p.relative_to(tmp_path)) for p in page.outputs(tmp_path / name)]
    assert listed == expected, f"outputs() listed {listed}, expected {expected}"
    page.write(tmp_path / name)
    written = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert written == sorted(expected), f"write() wrote {written}, outputs() said {expected}"
    data = _strict_loads((tmp_path / expected[1]).read_text())
    assert data["d"] == {"e": None, "e_nonfinite": "inf"}, data


def test_html_paths_refuse_an_existing_file_as_folder(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(ValueError, match=r"--html '.*notes.txt' is a file; expected a folder"):
        HtmlReport.paths(tmp_path / "notes.txt", option="--html")


# -- checked before the work ----------------------------------------------------------------------

BAD_OUTPUTS = {
    "under-a-file": ({"--json": "{d}/notes.txt/out.json"},
                     "--json '{d}/notes.txt/out.json': '{d}/notes.txt' is a file"),
    "existing-folder": ({"--json": "{d}/folder"}, "--json '{d}/folder' is a folder"),
    "trailing-slash": ({"--json": "{d}/new/"}, "--json '{d}/new/' is a folder"),
    "two-outputs-one-file": ({"--json": "{d}/a.json", "--markdown": "{d}/a.json"},
                             "--markdown '{d}/a.json' is also the file that --json writes"),
    "same-file-other-spelling": ({"--json": "{d}/a.json", "--markdown": "{d}/folder/../a.json"},
                                 "is also the file that --json writes"),
    "empty": ({"--json": ""}, "--json '': the path is empty"),
    "no-such-root": ({"--json": "/proc/no/such/out.json"}, "cannot create files in the folder '/proc'"),
}


@pytest.mark.parametrize("outputs, message", BAD_OUTPUTS.values(), ids=BAD_OUTPUTS.keys())
def test_check_outputs_refuses(outputs: dict[str, str], message: str, tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("x")
    (tmp_path / "folder").mkdir()
    with pytest.raises(ValueError) as err:
        _output.check_outputs({k: v.format(d=tmp_path) for k, v in outputs.items()})
    assert message.format(d=tmp_path) in str(err.value), f"expected {message!r} in {str(err.value)!r}"
    assert not (tmp_path / "new").exists(), "checking must not create folders"


def test_check_outputs_refuses_overwriting_an_input(tmp_path: Path) -> None:
    (tmp_path / "impl.py").write_text("x")
    with pytest.raises(ValueError, match="--markdown .*impl.py' is also the file that TARGET reads"):
        _output.check_outputs({"--markdown": tmp_path / "impl.py"}, inputs={"TARGET": tmp_path / "impl.py"})


def test_check_outputs_accepts_new_folders_and_leaves_nothing(tmp_path: Path) -> None:
    _output.check_outputs({"--json": tmp_path / "a" / "b" / "r.json", "--markdown": None,
                           "--html": tmp_path / "r.html"}, inputs={"TARGET": "scipy"})
    assert list(tmp_path.iterdir()) == [], "the check must leave no probe file and create no folder"


CLI_BAD_OUTPUTS = {
    "json-under-a-file": (["--json", "{d}/notes.txt/out.json"], "--json '{d}/notes.txt/out.json'", "is a file"),
    "json-folder": (["--json", "{d}/folder/"], "--json '{d}/folder/'", "is a folder"),
    "json-and-markdown": (["--json", "{d}/a.json", "--markdown", "{d}/a.json"], "--markdown '{d}/a.json'",
                          "also the file that --json writes"),
    "json-is-the-page-data": (["--json", "{d}/r.data.json", "--html", "{d}/r.html"], "--html (page data)",
                              "also the file that --json writes"),
    "html-is-a-file": (["--html", "{d}/notes.txt"], "--html '{d}/notes.txt'", "is a file"),
    "markdown-is-the-target": (["--markdown", "{d}/impl.py"], "--markdown '{d}/impl.py'", "TARGET reads"),
}


class _Started(Exception):  # noqa: N818 - the sentinel of the work a command starts
    """Raised where a command starts its work (the patches below): reached only once its outputs are checked."""


def _refuse_to_start(*args: object, **kwargs: object) -> None:
    raise _Started


def _impl(tmp_path: Path) -> Path:
    shutil.copy(ROOT / "examples" / "my_euler.py", tmp_path / "impl.py")
    return tmp_path / "impl.py"


@pytest.mark.parametrize("options, names, problem", CLI_BAD_OUTPUTS.values(), ids=CLI_BAD_OUTPUTS.keys())
def test_check_refuses_bad_outputs_before_loading_the_target(options: list[str], names: str, problem: str,
                                                             tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    import eulerlab.properties

    monkeypatch.setattr(eulerlab.properties, "load_target", _refuse_to_start)
    (tmp_path / "notes.txt").write_text("x")
    (tmp_path / "folder").mkdir()
    argv = ["check", str(_impl(tmp_path)), *(o.format(d=tmp_path) for o in options)]
    assert main(argv, console=_console()[0]) == 2  # _Started: the target was loaded before the outputs were checked
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, f"expected one error line, got {lines}"
    assert names.format(d=tmp_path) in lines[0] and problem in lines[0], \
        f"expected the option, path ({names.format(d=tmp_path)!r}) and problem ({problem!r}) in {lines[0]!r}"


OTHER_COMMANDS = {  # the command with bad outputs, and with good ones
    "matrix": (["matrix", "--json", "{d}/a", "--markdown", "{d}/a"], ["matrix", "--json", "{d}/a"]),
    "demo": (["demo", "--out", "{d}/notes.txt/report"], ["demo", "--out", "{d}/report"]),
}


def _stop_the_work(monkeypatch: pytest.MonkeyPatch) -> None:
    import eulerlab.adapters

    monkeypatch.setattr(eulerlab.adapters, "load", _refuse_to_start)  # both commands load adapters first
    monkeypatch.setattr(eulerlab.adapters, "names", _refuse_to_start)


@pytest.mark.parametrize("argv", [bad for bad, _ in OTHER_COMMANDS.values()], ids=OTHER_COMMANDS.keys())
def test_other_commands_check_outputs_first(argv: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    _stop_the_work(monkeypatch)
    (tmp_path / "notes.txt").write_text("x")
    assert main([a.format(d=tmp_path) for a in argv], console=_console()[0]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --") and str(tmp_path) in err, f"expected an error naming the option: {err!r}"


@pytest.mark.parametrize("argv", [["check", "{impl}", "--json", "{d}/r.json"], *(good for _, good in
                                                                                OTHER_COMMANDS.values())],
                         ids=["check", *OTHER_COMMANDS])
def test_with_good_outputs_the_work_starts_where_the_tests_above_stop_it(argv: list[str], tmp_path: Path,
                                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    """The control of the two tests above: their patches sit where the commands start their work."""
    import eulerlab.properties

    monkeypatch.setattr(eulerlab.properties, "load_target", _refuse_to_start)
    _stop_the_work(monkeypatch)
    with pytest.raises(_Started):
        main([a.format(d=tmp_path, impl=_impl(tmp_path)) for a in argv], console=_console()[0])


# -- end to end: one run, every output ----------------------------------------------------------


def test_check_with_every_output_keeps_them_all(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A target whose decompose returns NaN near the lock: --json, --markdown and --html together."""
    target = CORPUS / "bug_asin_unclamped.py"
    json_path, md, page = tmp_path / "r.json", tmp_path / "r.md", tmp_path / "r.html"
    console, buf = _console()
    code = main(["check", str(target), "--budget", "1", "--json", str(json_path), "--markdown", str(md),
                 "--html", str(page)], console=console)
    assert code == 1, f"the check should fail (exit 1), got {code}:\n{buf.getvalue()[-2000:]}"
    data_file = tmp_path / "r.data.json"
    for f in (json_path, md, page, data_file):
        assert f.exists(), f"{f.name} was not written; found {sorted(p.name for p in tmp_path.iterdir())}"
    report = _strict_loads(json_path.read_text())
    assert set(report) >= {"target", "seq", "properties"} and report["target"] == str(target), \
        f"--json should hold the check report, not the page data: keys {sorted(report)}"
    nonfinite = [p for p in report["properties"] if "max_error_nonfinite" in p]
    assert nonfinite and all(p["max_error"] is None for p in nonfinite), \
        "NaN outputs should give max_error null with max_error_nonfinite"
    page_data = _strict_loads(data_file.read_text())
    assert page_data["title"] == f"eulerlab check {target}" and f"check {target}" in page_data, sorted(page_data)
    assert md.read_text().startswith(f"# eulerlab check {markdown_cell(str(target))}")
    assert _leftovers(tmp_path) == [], f"temporary files left behind: {_leftovers(tmp_path)}"
    printed = buf.getvalue()
    for f in (json_path, md, page, data_file):
        assert str(f) in printed, f"the command should say it wrote {f}:\n{printed[-600:]}"


# -- messages print user text as is ------------------------------------------------------------------


def test_check_prints_a_markup_like_target_name_as_is(tmp_path: Path) -> None:
    impl = tmp_path / "a[red]b.py"
    shutil.copy(ROOT / "examples" / "my_euler.py", impl)
    out = tmp_path / "o[bold]x.json"
    console, buf = _console()
    assert main(["check", str(impl), "--budget", "0.5", "--json", str(out)], console=console) == 1
    printed = buf.getvalue()
    assert str(impl) in printed, f"the table title should show {impl} as is:\n{printed[:400]}"
    assert "load_target('" in printed and printed.count("a[red]b.py") >= 2, \
        f"the reproduction snippets should name a[red]b.py as is:\n{printed}"
    assert f"wrote {out}" in printed, f"expected 'wrote {out}' as is:\n{printed[-400:]}"
    assert out.exists()


@pytest.mark.parametrize("argv, shown", [
    (["fit", "{d}/x[bold]y.csv", "--seq", "ZYX"], "x[bold]y.csv"),
    (["check", "{d}/x[/]y.py"], "x[/]y.py"),  # a closing tag with nothing open: rich used to raise
    (["check", "{d}/a[red]b.py", "--markdown", "{d}/a[red]b.py"], "a[red]b.py"),
], ids=["fit-missing-file", "check-closing-tag", "check-output-is-target"])
def test_error_messages_print_user_text_as_is(argv: list[str], shown: str, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    shutil.copy(ROOT / "examples" / "my_euler.py", tmp_path / "a[red]b.py")
    assert main([a.format(d=tmp_path) for a in argv], console=_console()[0]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and shown in err, f"expected {shown!r} shown as is in {err!r}"


def test_render_prints_details_and_notes_as_is() -> None:
    from eulerlab.conformance._report import render

    r = PropertyResult("range[x]", "range", "ZYX", "fail", 2.0, None, "detail with [bold]tags[/bold] and [/]")
    report = CheckReport("t[red]", ["ZYX"], [r], notes=["pip install 'eulerlab[thirdparty]'"])
    console, buf = _console()
    render(report, console)
    printed = buf.getvalue()
    for text in ("t[red]", "[bold]tags[/bold] and [/]", "'eulerlab[thirdparty]'", "range[x] [ZYX]"):
        assert text in printed, f"{text!r} should be printed as is:\n{printed}"


def test_progress_descriptions_are_plain_text() -> None:
    from eulerlab.cli._progress import progress_bar

    console, _ = _console()
    bar = progress_bar(console)
    task = bar.add_task("checking a[red]b.py [/]")
    text = bar.columns[1].render(bar.tasks[task])
    assert "a[red]b.py [/]" in text.plain, f"the description should be shown as is, got {text.plain!r}"


def test_say_prints_plain_text() -> None:
    console, buf = _console()
    _output.say(console, "wrote", Path("a[red]b.csv"))
    _output.wrote(console, ["x[/]", "y"])
    assert buf.getvalue().splitlines() == ["wrote a[red]b.csv", "wrote x[/]", "wrote y"], buf.getvalue()


def test_lock_profile_plot_is_atomic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The plotting functions go through save_figure: a failing savefig leaves the old PNG."""
    import matplotlib.figure

    from eulerlab.properties._lock_profile import LockProfile
    from eulerlab.properties._plots import lock_profile_plot

    dest = tmp_path / "lock.png"
    dest.write_bytes(b"old png")

    def savefig(self: object, fname: Path, **kwargs: object) -> None:
        assert kwargs.get("format") == "png", f"savefig to a temp name needs an explicit format, got {kwargs}"
        Path(fname).write_bytes(b"\x89PNG half")
        raise Boom

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", savefig)
    profile = LockProfile("t", "ZYX", np.array([0.0, 1e-9, 1e-3]), np.array([1e-16, math.inf, 1e-12]),
                          np.array([False, True, False]))
    with pytest.raises(Boom):
        lock_profile_plot([profile], dest)
    assert dest.read_bytes() == b"old png" and _leftovers(tmp_path) == []


def test_lock_profile_plot_overlays_the_conventions_and_names_those_to_look_at(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """One set of axes for every convention: those above the tolerance or the precision target are
    named in the legend with their worst error, the others counted under one grey entry."""
    import matplotlib.figure

    from eulerlab.properties import _plots
    from eulerlab.properties._lock_profile import LockProfile

    drawn: list[matplotlib.figure.Figure] = []
    save = _plots.save_figure
    monkeypatch.setattr(_plots, "save_figure", lambda fig, path, **kw: (drawn.append(fig), save(fig, path, **kw))[1])
    d = np.array([0.0, 1e-12, 1e-6, 1e-2])
    worst = {"ZYX": 0.3, "XYZ": 2e-13, "ZXZ": 1e-16, "yxy": 0.0}
    profiles = [LockProfile("t", seq, d, np.full(4, w), np.zeros(4, bool)) for seq, w in worst.items()]
    profiles[0].error[1] = math.inf  # a failed call: a cross
    path = _plots.lock_profile_plot(profiles, tmp_path / "lock.png")
    assert path.read_bytes().startswith(b"\x89PNG"), "expected a PNG"
    (fig,) = drawn
    assert len(fig.axes) == 1, f"expected one set of axes for all 4 conventions, got {len(fig.axes)}"
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    expected = ["ZYX: worst inf", "XYZ: worst 2e-13", "2 within the precision target", "raised or non-finite"]
    assert all(e in legend for e in expected), f"expected legend entries {expected}, got {legend}"
    assert not any(e.startswith(("ZXZ", "yxy")) for e in legend), f"conventions within the target are named: {legend}"
    title = " ".join(fig.axes[0].get_title().split())
    assert "4 convention(s): 1 above the tolerance, 1 above the precision target only" in title, title


def test_atomic_write_keeps_permissions_and_symlinks(tmp_path: Path) -> None:
    real = tmp_path / "real.json"
    real.write_text("old")
    real.chmod(0o640)
    link = tmp_path / "link.json"
    link.symlink_to(real)
    _output.atomic_write(link, "new")
    assert link.is_symlink(), "writing through a symlink should keep the link"
    assert real.read_text() == "new" and oct(real.stat().st_mode & 0o777) == oct(0o640), \
        f"the file replaced should keep its permissions 0o640, got {oct(real.stat().st_mode & 0o777)}"
    assert _leftovers(tmp_path) == []


def test_explore_checks_its_plot_path_before_work(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from eulerlab.cli import main as cli_main

    blocker = tmp_path / "notes.txt"
    blocker.write_text("x")
    code = cli_main(["explore", "--seq", "ZYX", "--middle", "89.9", "--degrees", "--plot", str(blocker / "e.png")],
                    console=Console(file=StringIO(), width=200))
    err = capsys.readouterr().err
    assert code == 2 and "--plot" in err, f"expected exit 2 naming --plot, got {code}: {err!r}"
