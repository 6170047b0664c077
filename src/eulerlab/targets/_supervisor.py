"""Child processes of eulerlab and what they leave behind: their last line on stderr, the signal
that ended them, a bounded stderr capture, killing a child with every process it started, and
turning SIGTERM into an orderly exit. Shared by the isolated worker and the adapter processes
(imports nothing of ours).

Killing a tree (:func:`kill_tree`, Linux): a child may start processes that leave its process
group (``setsid``) or its lineage (a double fork reparents the grandchild). A process counts as
the child's when it started no earlier than the child and is the child itself, in the child's
process group, a descendant of it, or carries the child's token in its environment (an
environment variable every descendant inherits unless it deliberately clears it). Each found
process is stopped (SIGSTOP, so it cannot fork again) and the search repeats until it finds no
new one; then all of them get SIGKILL. Elsewhere only the child's process group is killed.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator
from types import FrameType

__all__ = ["STDERR_TAIL_BYTES", "TOKEN_ENV", "StderrTail", "Terminated", "kill_tree", "last_line",
           "process_start", "signal_name", "terminate_on_sigterm"]

#: the environment variable that marks every process started under one child (see :func:`kill_tree`)
TOKEN_ENV = "EULERLAB_CHILD_TOKEN"
#: bytes of a child's stderr that :class:`StderrTail` keeps (the end of what it wrote)
STDERR_TAIL_BYTES = 64 << 10
_PROC = "/proc"


def last_line(data: bytes) -> str | None:
    """The last non-blank line (at most 200 characters) of ``data`` (UTF-8, bad bytes replaced), or None."""
    lines = [ln.strip() for ln in data.decode("utf-8", "replace").splitlines() if ln.strip()]
    return lines[-1][:200] if lines else None


def signal_name(signum: int) -> str:
    """``SIGSEGV`` for 11, ``signal 99`` for a number with no name."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


# -- a bounded stderr capture ---------------------------------------------------------------------


class StderrTail:
    """The last ``limit`` bytes a child writes on a pipe, whatever it writes in all.

    The child's stderr is the write end of a pipe; a daemon thread reads the read end ``fd``
    (which it owns and closes at end of file) as fast as the child writes and keeps only the
    end of it in memory (at most ``2 * limit`` bytes at any time). Nothing goes to disk, and a
    child that floods stderr is never blocked for long: the reader drains the pipe continuously.
    The thread blocks SIGINT and SIGTERM, so those reach the main thread (see
    :func:`terminate_on_sigterm`).

    Args:
        fd: the read end of the pipe.
        limit: bytes kept (default 64 KiB).
    """

    def __init__(self, fd: int, limit: int = STDERR_TAIL_BYTES):
        if limit <= 0:
            raise ValueError(f"limit must be a positive number of bytes, got {limit}")
        self._fd, self._limit = fd, limit
        self._buf = bytearray()
        self._lock = threading.Lock()
        self.total = 0  #: bytes read in all
        self._thread = threading.Thread(target=self._run, name="eulerlab-stderr", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        if hasattr(signal, "pthread_sigmask"):
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            while True:
                try:
                    chunk = os.read(self._fd, 1 << 20)
                except OSError:
                    break
                if not chunk:
                    break
                with self._lock:
                    self.total += len(chunk)
                    self._buf += chunk
                    if len(self._buf) > 2 * self._limit:
                        del self._buf[: -self._limit]
        finally:
            os.close(self._fd)

    def finish(self, timeout: float = 1.0) -> bool:
        """Wait up to ``timeout`` seconds for the end of file (every writer gone); True if reached."""
        self._thread.join(timeout)
        return not self._thread.is_alive()

    def data(self) -> bytes:
        """The last ``limit`` bytes read so far."""
        with self._lock:
            return bytes(self._buf[-self._limit :])

    def last_line(self) -> str | None:
        """The last non-blank line read so far (at most 200 characters), or None."""
        return last_line(self.data()[-4096:])


# -- killing a child with everything it started ---------------------------------------------------


def _stat(pid: str) -> tuple[int, int, str, int] | None:
    """(ppid, process group, state letter, start time in clock ticks after boot) of ``pid``, or None."""
    try:
        with open(f"{_PROC}/{pid}/stat", "rb") as f:
            text = f.read()
    except OSError:
        return None
    fields = text[text.rfind(b")") + 2 :].split()  # the command name may hold spaces and parentheses
    try:
        return int(fields[1]), int(fields[2]), fields[0].decode(), int(fields[19])
    except (IndexError, ValueError):
        return None


def process_start(pid: int) -> int | None:
    """When ``pid`` started, in clock ticks after boot (Linux), or None where that cannot be read."""
    info = _stat(str(pid))
    return info[3] if info else None


def _has_token(pid: int, marker: bytes) -> bool:
    try:
        with open(f"{_PROC}/{pid}/environ", "rb") as f:
            env = f.read()
    except OSError:  # gone, or not ours
        return False
    return env.startswith(marker) or b"\0" + marker in env


def _members(root: int, token: str | None, since: int, known: set[int]) -> set[int]:
    """The processes :func:`kill_tree` counts as ``root``'s (one pass over /proc)."""
    table: dict[int, tuple[int, int, str, int]] = {}
    for name in os.listdir(_PROC):
        if name.isdigit():
            info = _stat(name)
            if info is not None and info[3] >= since:
                table[int(name)] = info
    me = os.getpid()
    marker = f"{TOKEN_ENV}={token}\0".encode() if token else None
    found = {pid for pid, (ppid, pgrp, _, _) in table.items()
             if pid == root or pgrp == root or pid in known
             or (marker is not None and pid != me and _has_token(pid, marker))}
    children: dict[int, list[int]] = {}
    for pid, (ppid, _, _, _) in table.items():
        children.setdefault(ppid, []).append(pid)
    todo = list(found)
    while todo:  # descendants of everything found (a stopped process's children included)
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    found.discard(me)
    return {pid for pid in found if pid in table and table[pid][2] not in "ZX"}


def kill_tree(root: int, *, token: str | None = None, since: int | None = None, spare_root: bool = False,
              rounds: int = 50) -> set[int]:
    """SIGKILL ``root`` and every process it started (see the module docstring); the pids signalled.

    Call it before ``root`` is reaped (while it runs or is a zombie), so that its pid, and its
    process group's id, cannot have been reused by an unrelated process.

    Args:
        root: the child's pid (its process group's id too when it leads one).
        token: the value of :data:`TOKEN_ENV` in the child's environment, or None.
        since: the child's :func:`process_start`; older processes are never touched. None: read it now.
        spare_root: kill only what ``root`` started, not ``root`` itself (a process cleaning up
            after itself passes its own pid).
        rounds: passes over /proc at most (each stops what it finds; one that finds nothing new ends).
    """
    if since is None:
        since = process_start(root)
    if since is None or not os.path.isdir(_PROC):  # no /proc: the process group is all we can find
        with contextlib.suppress(OSError):
            os.killpg(root, signal.SIGKILL)
        if not spare_root:
            with contextlib.suppress(OSError):
                os.kill(root, signal.SIGKILL)
        return {root}
    stopped: set[int] = set()
    for _ in range(rounds):
        new = _members(root, token, since, stopped) - stopped
        if spare_root:
            new.discard(root)
        if not new:
            break
        for pid in new:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGSTOP)
        stopped |= new
    for pid in stopped:
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)
    return stopped


# -- SIGTERM ----------------------------------------------------------------------------------------


class Terminated(SystemExit):  # noqa: N818 - named for what happened, as SystemExit is
    """Raised in the main thread by SIGTERM inside :func:`terminate_on_sigterm`; exit status 143
    (128 + SIGTERM, what a shell reports for a process SIGTERM ended)."""

    def __init__(self, signum: int = signal.SIGTERM):
        super().__init__(128 + signum)
        self.signum = signum


@contextlib.contextmanager
def terminate_on_sigterm(message: str | None = "eulerlab: terminated by SIGTERM") -> Iterator[None]:
    """While active, SIGTERM raises :class:`Terminated` (a ``SystemExit(143)``) in the main thread.

    What SIGTERM would otherwise skip then runs as the exception unwinds: ``finally`` blocks,
    context managers and, once the interpreter exits, ``atexit`` handlers (eulerlab's worker
    processes are killed there, with every process they started, and their temporary files
    removed). Only the first SIGTERM raises; more while unwinding inside the block are ignored,
    so they cannot cut the cleanup short. ``message`` (if not None) is written as one line on
    stderr when :class:`Terminated` leaves the block. The previous handler is restored on exit.
    Outside the main thread (where Python cannot install signal handlers) it does nothing.

    Usage::

        with terminate_on_sigterm():
            return run(args)
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    fired: list[int] = []

    def handler(signum: int, frame: FrameType | None) -> None:
        if not fired:
            fired.append(signum)
            raise Terminated(signum)

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    except Terminated:
        if message is not None:
            with contextlib.suppress(OSError, ValueError):
                sys.stderr.write(message + "\n")
                sys.stderr.flush()
        raise
    finally:
        signal.signal(signal.SIGTERM, previous)
