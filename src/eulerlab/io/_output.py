"""Writing files that cannot lie or be lost.

Every file eulerlab writes (JSON, Markdown, HTML, PNG, CSV) goes through this module:

- **atomic**: the bytes go to a temporary file in the destination folder, which is renamed over the
  destination only once it is complete (:func:`atomic_path`, :func:`atomic_write`,
  :func:`atomic_write_many`). A crash, an exception, a full disk or a SIGTERM (the CLI turns it into an
  exception) leaves the old file as it was and no temporary file behind, never half a new one.
- **in place where a file is not a file**: a destination that is a device (``/dev/null``, a terminal),
  a FIFO or a socket, or a name of one of this process's open descriptors (``/dev/stdout``,
  ``/dev/stderr``, ``/dev/fd/N``, ``/proc/self/fd/N``), is never replaced: the complete bytes are
  written into it (into the descriptor itself, at its offset, so ``--json /dev/stdout > out.json``
  fills ``out.json``). Only regular files are replaced, and only by their complete new content.
- **checked before the work starts**: a command hands every output path to :func:`check_outputs`
  first; a path under a regular file, a folder given as a file, a folder nothing can be created in,
  two outputs on one file, or an output on one of the command's inputs is a ``ValueError`` naming the
  option, the path and the problem (the CLI prints it as one line and exits 2).
- **strict JSON**: :func:`write_json` writes :func:`eulerlab._json.dumps` (never the ``NaN`` /
  ``Infinity`` tokens; see :mod:`eulerlab._json`).

Messages never interpret markup in user text: :func:`say` prints plain text through rich, so a file
named ``a[red]b.csv`` is shown as is, with control characters (a terminal escape sequence in a file
name or a target's message) shown as visible escapes (:func:`eulerlab._text.printable`).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import shutil
import stat
import sys
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from .._json import dumps
from .._text import printable

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from rich.console import Console

__all__ = ["atomic_path", "atomic_write", "atomic_write_many", "check_outputs", "names_stdout", "save_figure", "say",
           "write_json", "wrote"]

_TMP_SUFFIX = ".tmp"


#: A name of an open descriptor of this process: /dev/fd/N, /proc/self/fd/N, /proc/<our pid>/fd/N.
_FD_NAME = re.compile(r"^/(?:dev/fd|proc/(?:self|thread-self|(?P<pid>\d+))/fd)/(?P<fd>\d+)$")
#: symlink hops followed before a path is taken as it is (the kernel's own limit is 40)
_MAX_HOPS = 40


@dataclass(frozen=True, kw_only=True)
class _InPlace:
    """A destination written into, never replaced: a descriptor of this process (``fd``) or a
    device, FIFO or socket node (``node``)."""

    fd: int | None = None
    node: Path | None = None

    def describe(self) -> str:
        return f"descriptor {self.fd}" if self.fd is not None else f"the {_node_kind(self.node)} {str(self.node)!r}"


def _node_kind(path: Path | None) -> str:
    try:
        mode = os.stat(path).st_mode if path is not None else 0
    except OSError:
        return "file"
    return ("FIFO" if stat.S_ISFIFO(mode) else "socket" if stat.S_ISSOCK(mode)
            else "character device" if stat.S_ISCHR(mode) else "block device" if stat.S_ISBLK(mode) else "file")


def _in_place(path: str | Path) -> _InPlace | None:
    """How ``path`` is written in place, or None for a regular (or not yet existing) file.

    Symlinks are followed one hop at a time, so ``/dev/stdout`` (-> ``/proc/self/fd/1`` -> the
    file the shell redirected to) is recognised as descriptor 1 before the last hop would name
    the redirect's file, which replacing would detach from the shell's descriptor."""
    text = os.path.abspath(os.fspath(path))
    for _ in range(_MAX_HOPS):
        m = _FD_NAME.match(text)
        if m and (m["pid"] is None or int(m["pid"]) == os.getpid()):
            return _InPlace(fd=int(m["fd"]))
        if not os.path.islink(text):
            break
        text = os.path.normpath(os.path.join(os.path.dirname(text), os.readlink(text)))
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    if stat.S_ISREG(mode) or stat.S_ISDIR(mode):
        return None
    return _InPlace(node=Path(path))


def names_stdout(path: str | Path | None) -> bool:
    """Whether ``path`` names this process's standard output (``/dev/stdout``, ``/dev/fd/1``, ...):
    a command writing a result there sends its messages to stderr, so the result stays whole."""
    if path is None or not os.fspath(path).strip():
        return False
    where = _in_place(path)
    return where is not None and where.fd == 1


def _destination(path: str | Path) -> Path:
    """Where the bytes for a regular file ``path`` go: the file a symlink points to (the link is
    kept), else ``path``."""
    dest = Path(path)
    if dest.is_symlink():
        dest = dest.resolve()
    if dest.is_dir():
        raise IsADirectoryError(f"{str(path)!r} is a folder; expected a file path")
    return dest


def _temp_beside(dest: Path) -> Path:
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=_TMP_SUFFIX, dir=dest.parent)
    os.close(fd)
    # mkstemp makes 0600: keep the permissions of the file replaced, else the usual ones
    mode = stat.S_IMODE(dest.stat().st_mode) if dest.exists() else 0o666 & ~_umask()
    os.chmod(tmp, mode)
    return Path(tmp)


def _copy_into(src: Path, where: _InPlace) -> None:
    """Write the bytes of the file ``src`` into a descriptor or node, in place."""
    for stream in (sys.stdout, sys.stderr):  # what was printed before comes first
        with contextlib.suppress(Exception):
            stream.flush()
    if where.fd is not None:
        try:
            out = os.fdopen(os.dup(where.fd), "wb")
        except OSError as exc:
            raise OSError(exc.errno, f"cannot write to descriptor {where.fd}: {exc.strerror}") from None
    else:
        assert where.node is not None
        out = open(where.node, "wb")  # noqa: SIM115 - closed below; a device or FIFO is not truncated
    with out, open(src, "rb") as inp:
        shutil.copyfileobj(inp, out, 1 << 20)


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to (``.NAME.XXXX.tmp`` in the same folder, so the
    rename cannot cross file systems); renamed onto ``path`` when the block ends without an
    exception, removed otherwise. The folder is created if missing; a file replaced keeps its
    permissions, and a symlink is kept (the file it points to is replaced).

    A device, FIFO, socket or descriptor name (see the module docstring) is not replaced: the
    temporary file is then made in the system's temporary folder, and its complete bytes are
    written into the destination when the block ends.

    Writers that pick the format from the file name (matplotlib's ``savefig``) must be told the
    format explicitly: the temporary name ends in ``.tmp``.
    """
    where = _in_place(path)
    if where is not None:
        fd, name = tempfile.mkstemp(prefix=".eulerlab-out.", suffix=_TMP_SUFFIX)
        os.close(fd)
        tmp = Path(name)
        try:
            yield tmp
            _copy_into(tmp, where)
        finally:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        return
    dest = _destination(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temp_beside(dest)
    try:
        yield tmp
        os.replace(tmp, dest)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_write(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        _write(tmp, data)
    return Path(path)


def _write(path: Path, data: str | bytes) -> None:
    if isinstance(data, str):
        path.write_text(data, encoding="utf-8")
    else:
        path.write_bytes(data)


def atomic_write_many(files: Mapping[str | Path, str | bytes]) -> list[Path]:
    """Write several files that belong together (a page and its figures): every temporary file is
    written first, and only when all of them are complete are they renamed into place, in the
    given order. If any write fails, no destination is touched and no temporary file remains
    (only a failing rename, after all the writes succeeded, can leave the set half replaced).
    A device, FIFO or descriptor among them is written into in place, in its turn (see
    :func:`atomic_path`). Returns the destination paths."""
    places = [_in_place(p) for p in files]
    dests = [_destination(p) if w is None else Path(p) for p, w in zip(files, places)]
    regular = [d.resolve() for d, w in zip(dests, places) if w is None]
    if len(set(regular)) != len(regular):
        raise ValueError(f"two of the files to write are the same file: {[str(d) for d in dests]}")
    temps: list[Path] = []
    try:
        for dest, where, data in zip(dests, places, files.values(), strict=True):
            if where is None:
                dest.parent.mkdir(parents=True, exist_ok=True)
                tmp = _temp_beside(dest)
            else:
                fd, name = tempfile.mkstemp(prefix=".eulerlab-out.", suffix=_TMP_SUFFIX)
                os.close(fd)
                tmp = Path(name)
            temps.append(tmp)
            _write(tmp, data)
        for tmp, dest, where in zip(list(temps), dests, places, strict=True):
            if where is None:
                os.replace(tmp, dest)
            else:
                _copy_into(tmp, where)
                os.unlink(tmp)
            temps.remove(tmp)
    except BaseException:
        for tmp in temps:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        raise
    return [Path(p) for p in files]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def save_figure(fig: Figure, path: str | Path, *, dpi: int = 100, format: str | None = None) -> Path:
    """Save a matplotlib figure to ``path`` atomically and close it; returns the path. The format
    is ``format``, else the path's suffix (``.png``, ``.pdf``, ``.svg``, ...), else PNG; it is passed
    to ``savefig`` explicitly because the temporary file's name ends in ``.tmp``."""
    import matplotlib.pyplot as plt

    out = Path(path)
    fmt = format or (out.suffix[1:].lower() if out.suffix else "png")
    try:
        with atomic_path(out) as tmp:
            fig.savefig(tmp, dpi=dpi, format=fmt)
    finally:
        plt.close(fig)
    return out


# -- checking outputs before the work ------------------------------------------------------------


def check_outputs(outputs: Mapping[str, str | Path | None], *,
                  inputs: Mapping[str, str | Path | None] | None = None) -> None:
    """Check, before the work starts, that each output (option name -> path; None = not asked
    for) can be written:

    - the path does not name a folder (an existing one, or one spelled with a trailing slash);
    - nothing on the way to it is a regular file (``notes.txt/out.json``);
    - a file can be created in its nearest existing folder (tried for real, with a temporary file
      that is removed at once: permission bits do not stop root, a read-only mount does);
    - an existing file there is not read-only;
    - no two outputs resolve to the same file (``--json r.json --markdown r.json``);
    - no output is one of ``inputs`` (option name -> path; the files the command reads).

    A device, FIFO or descriptor name (written in place, see the module docstring) must be
    writable (a descriptor: open for writing); several outputs may share one (``/dev/null``).
    Folders that do not exist yet are not created here (the writers create them).

    Raises:
        ValueError: naming the option, the path and the problem.
    """
    seen: dict[Path, str] = {}
    for option, path in (inputs or {}).items():
        if path is not None and Path(path).is_file():
            seen[Path(path).resolve()] = option
    reading = set(seen.values())
    for option, path in outputs.items():
        if path is None:
            continue
        text = os.fspath(path)
        p = Path(text)
        if not text.strip():
            raise ValueError(f"{option} {text!r}: the path is empty")
        where = _in_place(text)
        if where is not None:
            _check_in_place(option, text, where)
            continue
        if p.is_dir() or text.endswith(("/", os.sep)):
            raise ValueError(f"{option} {text!r} is a folder; expected a file path")
        key = p.resolve()
        if key in seen:
            other = seen[key]
            what = "reads" if other in reading else "writes"
            raise ValueError(f"{option} {text!r} is also the file that {other} {what}; give each output its own path")
        seen[key] = option
        folder = _existing_parent(option, text, p.parent)
        _probe(option, text, folder)
        if p.exists() and not os.access(p, os.W_OK):
            raise ValueError(f"{option} {text!r} exists and is read-only")


def _check_in_place(option: str, text: str, where: _InPlace) -> None:
    if where.fd is not None:
        try:
            flags = fcntl.fcntl(where.fd, fcntl.F_GETFL)
        except OSError:
            raise ValueError(f"{option} {text!r} names descriptor {where.fd}, which is not open") from None
        if flags & os.O_ACCMODE == os.O_RDONLY:
            raise ValueError(f"{option} {text!r} names descriptor {where.fd}, which is open for reading only")
    elif not os.access(text, os.W_OK):
        raise ValueError(f"{option} {text!r} is {where.describe()} that cannot be written (permission denied)")


def _existing_parent(option: str, text: str, folder: Path) -> Path:
    folder = folder if str(folder) else Path(".")
    while not folder.exists() and not folder.is_symlink():
        if folder.parent == folder:
            break
        folder = folder.parent
    if not folder.is_dir():
        raise ValueError(f"{option} {text!r}: {str(folder)!r} is a file, not a folder, so nothing can be "
                         "written under it")
    return folder


def _probe(option: str, text: str, folder: Path) -> None:
    try:
        fd, tmp = tempfile.mkstemp(prefix=".eulerlab-probe.", suffix=_TMP_SUFFIX, dir=folder)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ValueError(f"{option} {text!r}: cannot create files in the folder {str(folder)!r} "
                         f"({reason})") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)


# -- strict JSON -----------------------------------------------------------------------------------


def write_json(path: str | Path, data: object, *, indent: int | None = 1) -> Path:
    """Write ``data`` to ``path`` as strict JSON (:func:`dumps`), atomically; returns the path. The
    text is built before the file is touched, so data that cannot be written leaves the old file."""
    return atomic_write(path, dumps(data, indent=indent))


# -- messages ------------------------------------------------------------------------------------------


def say(console: Console, *parts: object, style: str | None = None) -> None:
    """Print ``parts`` (joined by spaces) as plain text on one line: no markup, no highlighting,
    control characters and bidirectional overrides as visible escapes, so user text (file names,
    target names, details) is shown as given and cannot drive the terminal."""
    from rich.text import Text

    console.print(Text(printable(" ".join(str(p) for p in parts)), style=style or ""), soft_wrap=True)


def wrote(console: Console, paths: str | Path | Sequence[str | Path]) -> None:
    """Print ``wrote PATH`` for each path written, as plain text (see :func:`say`)."""
    for p in [paths] if isinstance(paths, str | Path) else paths:
        say(console, "wrote", p)
