"""Writing files that cannot lie or be lost: every file eulerlab writes goes to a temporary file
in the destination folder and is renamed over the destination only once complete (a crash or a
full disk leaves the old file, never half a new one), and a command checks all of its output
paths before any work starts (writable, not a folder, no two outputs on one path)."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path

__all__ = ["atomic_path", "atomic_write", "check_outputs"]


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; renamed onto ``path`` when the block ends
    without an exception, removed otherwise. The folder is created if missing."""
    dest = Path(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=".tmp" + dest.suffix, dir=dest.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, dest)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_write(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        if isinstance(data, str):
            tmp.write_text(data, encoding="utf-8")
        else:
            tmp.write_bytes(data)
    return Path(path)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_outputs(outputs: Mapping[str, str | Path | None]) -> None:
    """Check, before the work starts, that each output (option name -> path, None = not asked
    for) can be written: its folder exists or can be created and is writable, the path is not a
    folder, and no two outputs resolve to the same file.

    Raises:
        ValueError: naming the option, the path and the problem.
    """
    seen: dict[Path, str] = {}
    for option, path in outputs.items():
        if path is None:
            continue
        p = Path(path)
        if p.is_dir():
            raise ValueError(f"{option} {str(p)!r} is a folder; expected a file path")
        key = p.resolve()
        if key in seen:
            raise ValueError(f"{option} and {seen[key]} both write {str(p)!r}; give each output its own path")
        seen[key] = option
        folder = _existing_parent(p.parent)
        if not os.access(folder, os.W_OK | os.X_OK):
            raise ValueError(f"{option} {str(p)!r}: the folder {str(folder)!r} is not writable")
        if p.exists() and not os.access(p, os.W_OK):
            # a rename would still replace it, but the user protected it: say so instead
            raise ValueError(f"{option} {str(p)!r} exists and is read-only")


def _existing_parent(folder: Path) -> Path:
    folder = folder if str(folder) else Path(".")
    while not folder.exists():
        if folder.parent == folder:
            break
        folder = folder.parent
    if not folder.is_dir():
        raise ValueError(f"{str(folder)!r} is a file, so nothing can be written under it")
    return folder
