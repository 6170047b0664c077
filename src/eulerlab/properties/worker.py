"""Isolation of Python implementations under test: each runs in a worker process of its own.

A target named by a string (a file, a module, ``module:attr``, a Python adapter's name) is
imported in a worker (:mod:`eulerlab.properties._worker_main`) and called through pickled
arrays, a whole batch per message, so isolation costs little. Whatever the target does stays in
the worker: a hang (each call has ``timeout`` seconds plus ``per_row`` per row; a Python-level
hang is interrupted inside the worker, one stuck in C code kills the worker), ``sys.exit`` or
``os._exit``, a segfault, a ``KeyboardInterrupt``, prints to stdout, or garbage answers. Each
becomes a failure of the row that caused it: the worker writes the row it is on to a small
shared file, so after a crash the parent knows which input did it, starts a fresh worker and
goes on with the other rows. Rules that keep a run finite: after 3 crashes or hangs in one call
the rest of that call is not tried, and a target that hung twice and never answered is not
called again (its calls fail at once, saying so).
"""

from __future__ import annotations

import atexit
import fcntl
import os
import pickle
import selectors
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._subprocess import last_stderr_line, signal_name
from ..errors import ProtocolError, TargetError, TargetFailure, TargetValueError
from ._frames import PROGRESS_BYTES, Progress, pack_argument, split_frame, unpack_argument, write_frame

__all__ = ["Worker"]

#: deaths (crashes or hangs the worker did not survive) in one call before the rest is not tried;
#: once a worker has died DEATHS_BEFORE_STRICT times, one death ends a call
DEATHS_PER_CALL, DEATHS_BEFORE_STRICT = 3, 12
_LIVE: set[Worker] = set()


@dataclass
class _Died(Exception):  # noqa: N818 - internal signal, not an error type
    reason: str
    row: int
    count: int
    hang: bool


@dataclass
class _Stats:
    hangs: int = 0
    answered: bool = False


class Worker:
    """One implementation under test in its own process, restarted after each death.

    Args:
        spec: what :func:`~eulerlab.properties.target.load_target` would load.
        seq: the sequence imposed on it (``--seq``), or None.
        timeout: seconds a call may take (plus ``per_row`` seconds per row of its batch).
        startup_timeout: seconds the import may take.
        library: for a ``lib:`` spec, the keyword arguments of
            :func:`~eulerlab.adapters.shared_library.load_library` (symbols, batched).

    Raises:
        TargetError: the target cannot be imported or is not an Euler implementation.
    """

    def __init__(self, spec: str, seq: str | None, *, timeout: float = 5.0, per_row: float = 1e-3,
                 startup_timeout: float = 60.0, library: dict[str, Any] | None = None):
        self.spec, self.seq, self.library = spec, seq, dict(library or {})
        self.timeout, self.per_row, self.startup_timeout = timeout, per_row, startup_timeout
        self.stats = {"compose": _Stats(), "decompose": _Stats()}
        self.deaths = 0
        self._proc: subprocess.Popen[bytes] | None = None
        self._buf = bytearray()  # grows in place: a large reply arrives in many pipe-sized reads
        self._lock = threading.RLock()
        shm = "/dev/shm" if os.access("/dev/shm", os.W_OK) else None
        fd, self._progress_path = tempfile.mkstemp(prefix="eulerlab-progress-", dir=shm)
        os.write(fd, b"\0" * PROGRESS_BYTES)
        os.close(fd)
        self._progress = Progress(self._progress_path)
        self._stderr = tempfile.TemporaryFile()
        _LIVE.add(self)
        self.info: dict[str, Any] = self._start(first=True)

    # -- process ---------------------------------------------------------------------------------

    def _start(self, first: bool = False) -> dict[str, Any]:
        self._progress.set(0, 1)
        self._stderr.seek(0)
        self._stderr.truncate()
        self._buf = bytearray()
        self._proc = subprocess.Popen([sys.executable, "-m", "eulerlab.properties._worker_main"],
                                      stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr,
                                      start_new_session=True)
        assert self._proc.stdin is not None and self._proc.stdout is not None
        for pipe in (self._proc.stdin, self._proc.stdout):
            _widen(pipe.fileno())
        try:
            write_frame(self._proc.stdin, {"spec": self.spec, "seq": self.seq, "library": self.library,
                                           "sys_path": list(sys.path),
                                           "progress": self._progress_path, "timeout": self.startup_timeout})
            reply = self._recv(lambda count: self.startup_timeout + 2.0)
        except _Died as died:
            self._kill()
            what = "did not finish importing" if died.hang else "died while importing"
            raise TargetError(f"{self.spec!r}: the worker {what} ({died.reason})") from None
        if reply[0] == "error":
            self._kill()
            raise TargetError(reply[1] if first else f"{self.spec!r} could not be imported again: {reply[1]}")
        return dict(reply[1])

    def _kill(self) -> None:
        proc, self._proc = self._proc, None
        if proc is None:
            return
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # the target's own children too
            except OSError:
                proc.kill()
        proc.wait()
        for pipe in (proc.stdin, proc.stdout):
            if pipe is not None:
                try:
                    pipe.close()
                except OSError:
                    pass

    def close(self) -> None:
        """Stop the worker and remove its progress file."""
        with self._lock:
            self._kill()
            _LIVE.discard(self)
            self._progress.close()
            try:
                os.unlink(self._progress_path)
            except OSError:
                pass
            self._stderr.close()

    def _stderr_tail(self) -> str:
        line = last_stderr_line(self._stderr)
        return f"; its last words: {line!r}" if line else ""

    def _death(self, proc: subprocess.Popen[bytes]) -> str:
        code = proc.wait()
        if code < 0:
            return f"the worker process was killed by {signal_name(-code)}{self._stderr_tail()}"
        return f"the worker process exited with status {code}{self._stderr_tail()}"

    def _recv(self, allowed: Any) -> tuple[Any, ...]:
        """The next reply; _Died on EOF (a crash or an exit) or when the row in progress has run
        past ``allowed(rows of its call)`` seconds (a hang)."""
        proc = self._proc
        assert proc is not None and proc.stdout is not None
        fd = proc.stdout.fileno()
        sel = selectors.DefaultSelector()
        sel.register(fd, selectors.EVENT_READ)
        try:
            last, since = self._progress.get(), time.monotonic()
            while True:
                frame = self._frame()
                if frame is not None:
                    return frame
                if sel.select(0.05):
                    chunk = os.read(fd, 1 << 20)
                    if not chunk:
                        row, count = self._progress.get()
                        raise _Died(self._death(proc), row, count, hang=False)
                    self._buf += chunk
                    continue
                now_progress = self._progress.get()
                if now_progress != last:
                    last, since = now_progress, time.monotonic()
                elif time.monotonic() - since > allowed(max(last[1], 1)):
                    row, count = last
                    self._kill()
                    limit = allowed(max(count, 1))
                    raise _Died(f"did not return within {limit:.3g} s (hang; the worker was killed)", row, count,
                                hang=True)
        finally:
            sel.close()

    def _frame(self) -> tuple[Any, ...] | None:
        data = split_frame(self._buf)
        if data is None:
            return None
        try:
            return tuple(pickle.loads(data))
        except Exception as exc:  # noqa: BLE001 - something wrote on the channel behind our back
            raise ProtocolError(f"garbage on the worker's channel ({exc})") from None

    def _request(self, req: dict[str, Any], allowed: Any) -> tuple[Any, ...]:
        if self._proc is None:
            self._start()
        assert self._proc is not None and self._proc.stdin is not None
        self._progress.set(-1, 0)  # no row yet: a death before the first row blames none
        try:
            write_frame(self._proc.stdin, req)
        except OSError:
            row, count = self._progress.get()
            raise _Died(self._death(self._proc), row, count, hang=False) from None
        return self._recv(allowed)

    def _allowed(self, count: int) -> float:
        # the worker's own timer fires at timeout + per_row * count; the parent waits a little longer
        return self.timeout + self.per_row * count + 1.0 + 0.5 * self.timeout

    # -- requests --------------------------------------------------------------------------------

    def describe(self, seq: str) -> dict[str, Any]:
        """The target's attributes for another sequence (multi-convention adapters)."""
        with self._lock:
            try:
                reply = self._request({"op": "describe", "seq": seq}, lambda count: self.startup_timeout)
            except _Died as died:
                self._kill()
                raise TargetError(f"{self.spec!r} for {seq!r}: {died.reason}") from None
            if reply[0] == "error":
                raise TargetError(reply[1])
            return dict(reply[1])

    def call(self, which: str, seq: str | None, inputs: np.ndarray, tail: tuple[int, ...],
             ) -> tuple[np.ndarray, list[str | None]]:
        """(values (n, *tail) with NaN where failed, per-row error texts) of ``which`` on ``inputs``."""
        n = inputs.shape[0]
        values = np.full((n, *tail), np.nan)
        errors: list[str | None] = [None] * n
        stats = self.stats[which]
        pending = np.arange(n)
        whole, deaths = True, 0
        with self._lock:
            while pending.size:
                if deaths >= (DEATHS_PER_CALL if self.deaths < DEATHS_BEFORE_STRICT else 1):
                    for i in pending:
                        errors[i] = f"not run: the worker died on {deaths} rows of this batch before this one"
                    break
                req = {"op": "call", "which": which, "seq": seq, "inputs": inputs[pending], "tail": tail,
                       "whole_first": whole, "timeout": self.timeout, "per_row": self.per_row,
                       "hangs_before": stats.hangs, "answered_before": stats.answered}
                try:
                    reply = self._request(req, self._allowed)
                except _Died as died:
                    self._kill()
                    self.deaths += 1
                    deaths += 1
                    stats.hangs += died.hang
                    if died.count != 1 or not 0 <= died.row < pending.size:  # not on one row: go row by row
                        whole = False
                        continue
                    # row by row, the rows before the one it died on came back: it does answer (their
                    # answers died with the worker and are asked again)
                    stats.answered = stats.answered or died.row > 0
                    bad = int(pending[died.row])
                    errors[bad] = died.reason
                    pending = pending[pending != bad]
                    continue
                if reply[0] == "error":
                    for i in pending:
                        errors[i] = reply[1]
                    break
                _, vals, errs, hangs, answered = reply
                values[pending] = vals
                for j, e in zip(pending, errs):
                    errors[j] = e
                stats.hangs += hangs
                stats.answered = stats.answered or answered
                break
        return values, errors

    def raw(self, which: str, seq: str | None, arg: Any) -> np.ndarray:
        """``which(arg)`` exactly as given; the answer as a numeric array. A ValueError of the
        target is raised as TargetValueError (a ValueError), anything else it raises as TargetFailure, a crash or a hang
        as ProtocolError. If the target modified ``arg``, the change is copied back into it."""
        stats = self.stats[which]
        if not stats.answered and stats.hangs >= 2:
            raise ProtocolError(f"not run: the target hung on {stats.hangs} calls and has not answered any")
        with self._lock:
            req = {"op": "raw", "which": which, "seq": seq, "arg": pack_argument(arg), "timeout": self.timeout}
            try:
                reply = self._request(req, self._allowed)
            except _Died as died:
                self._kill()
                self.deaths += 1
                stats.hangs += died.hang
                raise ProtocolError(died.reason) from None
        if reply[0] == "error":
            raise TargetFailure(reply[1])
        mutated = reply[-1]
        if mutated is not None:
            _write_back(arg, unpack_argument(mutated))
        if reply[0] == "raw-error":
            _, is_value_error, text, hang, _ = reply
            stats.hangs += hang
            raise (TargetValueError if is_value_error else TargetFailure)(text)
        stats.answered = True
        return np.asarray(reply[1])


def _widen(fd: int) -> None:
    """Give a pipe 1 MiB of buffer (Linux), so a batch crosses it in a few reads, not hundreds."""
    try:
        fcntl.fcntl(fd, getattr(fcntl, "F_SETPIPE_SZ", 1031), 1 << 20)
    except OSError:
        pass  # not Linux, or above the system's limit: the default buffer works, a little slower


def _write_back(arg: Any, new: Any) -> None:
    """Make the caller's argument show what the target did to its copy."""
    if isinstance(arg, np.ndarray):
        if arg.flags.writeable:
            arg[...] = np.asarray(new).reshape(arg.shape)
    elif isinstance(arg, list):
        arg[:] = new


@atexit.register
def _stop_all() -> None:
    for w in list(_LIVE):
        w.close()
