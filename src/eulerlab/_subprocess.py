"""What a child process left behind, for error messages: its last line on stderr and the signal
that ended it. Shared by the isolated worker and the adapter processes (imports nothing of ours)."""

from __future__ import annotations

import os
import signal
from typing import IO

__all__ = ["last_stderr_line", "signal_name"]


def last_stderr_line(stderr: IO[bytes], tail: int = 4096) -> str | None:
    """The last non-blank line (at most 200 characters) of the file a child's stderr goes to, or None."""
    stderr.flush()
    stderr.seek(0, os.SEEK_END)
    stderr.seek(max(0, stderr.tell() - tail))
    lines = [ln.strip() for ln in stderr.read().decode("utf-8", "replace").splitlines() if ln.strip()]
    return lines[-1][:200] if lines else None


def signal_name(signum: int) -> str:
    """``SIGSEGV`` for 11, ``signal 99`` for a number with no name."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"
