"""Fault injection, outputs (issue 25): an output never removes or replaces anything that is not
its own previous result. Devices, FIFOs and names of open descriptors (``/dev/stdout``) are
written into in place; a regular file is replaced only by complete new content; every case runs
the real CLI (in-process, or as a subprocess where a shell redirect is the point)."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import threading
from io import StringIO
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console

from eulerlab import compose
from eulerlab.cli import main
from eulerlab.io._output import atomic_write_many, check_outputs, write_json

ROOT = Path(__file__).resolve().parents[1]
EULERLAB = [sys.executable, "-m", "eulerlab.cli"]


@pytest.fixture
def matrices(tmp_path: Path) -> Path:
    path = tmp_path / "m.npy"
    np.save(path, compose(np.random.default_rng(1).uniform(-1, 1, (4, 3)), "ZYX"))
    return path


def _run(argv: list[str]) -> tuple[int, str]:
    out = StringIO()
    code = main(argv, console=Console(file=out, width=200))
    return code, out.getvalue()


def _null_device(folder: Path) -> Path:
    """A character device of our own with /dev/null's numbers (root may make one): a test that
    regresses replaces this node, never the system's /dev/null."""
    node = folder / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        with open(node, "wb") as f:  # a nodev mount refuses to open it
            f.write(b"")
    except OSError as exc:
        pytest.skip(f"cannot make a device node here ({exc.strerror})")
    return node


class _FifoReader(threading.Thread):
    """Reads a FIFO to its end in the background, as a consumer process would."""

    def __init__(self, path: Path):
        super().__init__(daemon=True)
        self.path, self.data = path, b""

    def run(self) -> None:
        with open(self.path, "rb") as f:
            self.data = f.read()

    def finish(self) -> None:
        """Wait for the end of the data; if nothing opened the FIFO to write, end the read."""
        self.join(5)
        if self.is_alive():
            os.close(os.open(self.path, os.O_WRONLY | os.O_NONBLOCK))
            self.join(5)


OUTPUT_OPTIONS = [
    pytest.param(["fit", "{m}", "--seq", "ZYX", "--table", "none", "--json"], "json", id="fit--json"),
    pytest.param(["posterior", "{m}", "--seq", "ZYX", "--sigma", "0.05", "--samples", "640", "--target-ess", "200",
                  "--json"], "json", id="posterior--json"),  # a chain that converges: exit 0
    pytest.param(["explore", "--seq", "ZYX", "--middle", "1.5", "--plot"], "png", id="explore--plot"),
]


def _argv(template: list[str], m: Path, dest: Path | str) -> list[str]:
    return [a.format(m=m) for a in template] + [str(dest)]


def _looks_like(kind: str, data: bytes) -> bool:
    if kind == "png":
        return data.startswith(b"\x89PNG\r\n\x1a\n")
    json.loads(data)
    return True


@pytest.mark.parametrize(("template", "kind"), OUTPUT_OPTIONS)
def test_a_device_node_stays_a_device(template: list[str], kind: str, matrices: Path, tmp_path: Path) -> None:
    node = _null_device(tmp_path)
    code, text = _run(_argv(template, matrices, node))
    mode = os.stat(node).st_mode
    assert code == 0, f"expected exit 0 writing into a device, got {code}: {text}"
    assert stat.S_ISCHR(mode), f"expected {node} to stay a character device, it is now mode {oct(mode)}"
    assert not list(tmp_path.glob(".*.tmp")), f"temporary files left: {list(tmp_path.glob('.*'))}"


@pytest.mark.parametrize(("template", "kind"), OUTPUT_OPTIONS)
def test_a_fifo_gets_the_whole_output_and_stays_a_fifo(template: list[str], kind: str, matrices: Path,
                                                       tmp_path: Path) -> None:
    fifo = tmp_path / f"out.{kind}"  # a figure's format is read from the name
    os.mkfifo(fifo)
    reader = _FifoReader(fifo)
    reader.start()
    code, text = _run(_argv(template, matrices, fifo))
    reader.finish()
    assert code == 0, f"expected exit 0 writing into a FIFO, got {code}: {text}"
    assert stat.S_ISFIFO(os.stat(fifo).st_mode), f"expected {fifo} to stay a FIFO"
    assert _looks_like(kind, reader.data), f"expected a whole {kind} through the FIFO, got {reader.data[:80]!r}"


def test_two_outputs_may_share_a_device(matrices: Path, tmp_path: Path) -> None:
    node = _null_device(tmp_path)
    check_outputs({"--json": node, "--markdown": node})  # no "the same file" refusal for a device
    code, text = _run(["check", "eulerlab", "--seq", "ZYX", "--json", str(node), "--markdown", str(node)])
    assert code == 0 and stat.S_ISCHR(os.stat(node).st_mode), f"exit {code}, {node} mode {os.stat(node).st_mode:o}"


@pytest.mark.parametrize("redirect", ["truncate", "append"])
def test_dev_stdout_fills_the_shells_redirect(redirect: str, matrices: Path, tmp_path: Path) -> None:
    """``--json /dev/stdout > out.json``: the bytes go into the redirect's file through descriptor
    1 (the file keeps its inode, and with ``>>`` what it held before)."""
    out = tmp_path / "out.txt"
    out.write_bytes(b"kept line\n")
    inode = out.stat().st_ino
    with open(out, "ab" if redirect == "append" else "wb") as f:
        proc = subprocess.run([*EULERLAB, "fit", str(matrices), "--seq", "ZYX", "--table", "none", "--json",
                               "/dev/stdout"], stdout=f, stderr=subprocess.PIPE, cwd=tmp_path, timeout=120)
    data = out.read_bytes()
    assert proc.returncode == 0, f"expected exit 0, got {proc.returncode}: {proc.stderr.decode()}"
    assert out.stat().st_ino == inode, "the redirect's file was replaced by another file"
    assert data.startswith(b"kept line\n") == (redirect == "append"), f"unexpected start of the file: {data[:40]!r}"
    start = data.index(b"{")
    doc, _ = json.JSONDecoder().raw_decode(data[start:].decode())
    assert doc["summary"]["fitted"] == 4, f"expected the 4 fitted rows in the JSON, got {doc['summary']}"


@pytest.mark.parametrize(("name", "message"), [
    ("/dev/fd/{closed}", "which is not open"),
    ("/proc/self/fd/{closed}", "which is not open"),
    ("/dev/fd/{readonly}", "open for reading only"),
])
def test_a_descriptor_name_that_cannot_be_written_is_one_line(name: str, message: str, matrices: Path,
                                                               tmp_path: Path) -> None:
    readonly = os.open(matrices, os.O_RDONLY)
    closed = os.dup(readonly)
    os.close(closed)
    try:
        path = name.format(closed=closed, readonly=readonly)
        with pytest.raises(ValueError, match=message):
            check_outputs({"--json": path})
        code, _ = _run(["fit", str(matrices), "--seq", "ZYX", "--json", path])
        assert code == 2, f"expected exit 2 for --json {path}, got {code}"
    finally:
        os.close(readonly)
    assert matrices.stat().st_size > 0, "the input was touched"


def test_a_regular_file_through_a_symlink_is_replaced_and_the_link_kept(tmp_path: Path) -> None:
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    write_json(link, {"a": 1})
    assert link.is_symlink() and json.loads(real.read_text()) == {"a": 1}, "expected the link kept, the file new"


def test_many_files_with_a_fifo_among_them(tmp_path: Path) -> None:
    fifo = tmp_path / "page.fifo"
    os.mkfifo(fifo)
    reader = _FifoReader(fifo)
    reader.start()
    atomic_write_many({tmp_path / "a.json": "{}", fifo: "<html></html>"})
    reader.finish()
    assert reader.data == b"<html></html>" and stat.S_ISFIFO(os.stat(fifo).st_mode), f"got {reader.data!r}"
    assert (tmp_path / "a.json").read_text() == "{}"
    assert not list(tmp_path.glob(".*.tmp")), "temporary files left"


def _html_check(dest: Path) -> tuple[int, str]:
    return _run(["check", "eulerlab", "--seq", "ZYX", "--html", str(dest)])


@pytest.mark.parametrize(("layout", "foreign"), [
    ("folder", "index.html"),
    ("folder", "report.json"),
    ("file", "site.data.json"),
], ids=["a-folder's-own-index", "a-folder's-own-json", "a-json-beside-the-page"])
def test_an_html_report_never_replaces_files_it_did_not_write(layout: str, foreign: str, tmp_path: Path) -> None:
    """``--html FOLDER`` writes index.html and report.json into it: a user's own files of those
    names (a web site's index) are refused, and nothing in the folder changes."""
    folder = tmp_path / "site"
    folder.mkdir()
    theirs = folder / foreign
    theirs.write_text("<html>my thesis</html>" if foreign.endswith(".html") else '{"mine": 1}')
    (folder / "notes.txt").write_text("keep")
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    code, text = _html_check(folder if layout == "folder" else folder / "site.html")
    after = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert code == 2, f"expected exit 2 (refused before the work), got {code}: {text[-400:]}"
    assert after == before, f"expected the folder untouched, it changed: {sorted(after)} vs {sorted(before)}"


@pytest.mark.parametrize("layout", ["folder", "file"])
def test_an_html_report_replaces_its_own_earlier_report(layout: str, tmp_path: Path) -> None:
    dest = tmp_path / "rep" if layout == "folder" else tmp_path / "rep.html"
    for run in range(2):
        code, text = _html_check(dest)
        assert code == 0, f"run {run}: expected the report (re)written, got exit {code}: {text[-400:]}"
    page = dest / "index.html" if layout == "folder" else dest
    assert 'name=generator content="eulerlab' in page.read_text(), "expected the page to carry eulerlab's mark"


def test_a_hostile_file_name_reaches_the_terminal_escaped(matrices: Path, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    """A file name holding a terminal escape sequence (set the window title, ring the bell) is
    shown with visible escapes in the progress bar, the messages and the error line."""
    hostile = tmp_path / "evil\x1b]0;pwned\x07\u202e.npy"
    hostile.write_bytes(matrices.read_bytes())
    out = StringIO()
    code = main(["fit", str(hostile), "--seq", "ZYX", "--table", "none", "--json", str(tmp_path / "o.json")],
                console=Console(file=out, force_terminal=True, width=200))
    missing = main(["fit", str(hostile) + ".missing", "--seq", "ZYX"], console=Console(file=StringIO()))
    shown = out.getvalue() + capsys.readouterr().err
    assert code == 0 and missing == 2, f"expected exits 0 and 2, got {code} and {missing}"
    for raw in ("\x1b]0;", "\x07", "\u202e"):
        assert raw not in shown, f"expected {raw!r} escaped, found it raw in:\n{shown[-800:]!r}"
    assert "\\x1b]0;pwned\\x07" in shown, f"expected the name with visible escapes, got:\n{shown[-800:]!r}"
