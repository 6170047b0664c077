"""Isolation of Python implementations under test: each runs in a worker process of its own.

A target named by a string (a file, a module, ``module:attr``, a Python adapter's name) is
imported in a worker (:mod:`eulerlab.targets._worker_main`) and called through arrays sent as
raw bytes, a whole batch per message, so isolation costs little. Whatever the target does stays in
the worker: a hang (each call has ``timeout`` seconds plus ``per_row`` per row; a Python-level
hang is interrupted inside the worker, one stuck in C code kills the worker), ``sys.exit`` or
``os._exit``, a segfault, a ``KeyboardInterrupt``, prints to stdout, or garbage answers. Each
becomes a failure of the row that caused it: the worker writes the row it is on to a small
shared file, so after a crash the parent knows which input did it, starts a fresh worker and
goes on with the other rows. Rules that keep a run finite (:mod:`eulerlab.targets._limits`):
after 3 crashes or hangs in one call the rest of that call is not tried (after 12 in all, one
ends a call), a target that hung twice and never answered is not called again (its calls fail at
once, saying so), and nothing runs past the run's deadline: a call in progress then is stopped
(the worker killed) and its rows, as every later call's, are not run.

What the target can reach of eulerlab is guarded too:

* The channel (:mod:`eulerlab.targets._frames`) is decoded without pickle and every frame
  carries an HMAC-SHA256 under a key only the parent and the worker know, so bytes the target
  writes on the channel's descriptors (garbage, a forged or truncated frame, an absurd length)
  never run code here and never crash eulerlab: the worker is killed and the row in progress
  fails, saying the target wrote on eulerlab's channel, as a crash does.
* Its stderr goes to a pipe that a thread drains into a buffer of the last 64 KiB (the last words
  quoted in failures): a target that floods stderr costs neither disk nor memory.
* The worker is a :class:`~eulerlab.targets._supervisor.Child`: it dies with eulerlab, however
  eulerlab ends (``kill -9`` included), also while it is stuck in a hung call.
* When a worker ends (killed, crashed, or closed), every process the target started dies too,
  also ones that left the process group (``setsid``) or double-forked: the worker is a child
  subreaper, and :func:`~eulerlab.targets._supervisor.kill_tree` finds the worker's group, descendants
  and the processes carrying its environment token, stops them and kills them.
* The progress record is a file with no name (a memfd; elsewhere a temporary file unlinked as
  soon as it is made) that the worker inherits as a descriptor: no temporary file is left behind
  however eulerlab ends. :meth:`Worker.close` kills the worker with its processes; so does the
  garbage collector once nothing can reach the :class:`Worker` (a target dropped without
  ``close()``, as after each :func:`~eulerlab.properties.check` of a spec, leaves no process), and
  so does the interpreter's exit (also on SIGTERM under
  :func:`~eulerlab.targets._supervisor.terminate_on_sigterm`).
"""

from __future__ import annotations

import os
import secrets
import selectors
import sys
import tempfile
import threading
import time
import weakref
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ProtocolError, TargetError, TargetFailure, TargetValueError
from ._contract import DIRECTIONS
from ._frames import (
    KEY_BYTES,
    MAX_FRAME_BYTES,
    PROGRESS_BYTES,
    BadFrame,
    Channel,
    Progress,
    pack_argument,
    unpack_argument,
)
from ._limits import DeathBudget, NotRun, RunDeadline, current_deadline
from ._supervisor import Child, StderrTail, signal_name, signals_deferred

__all__ = ["DEATHS_BEFORE_STRICT", "DEATHS_PER_CALL", "Worker"]

#: The worker's program: it imports :mod:`eulerlab.targets._worker_main` without running the
#: ``__init__`` of ``eulerlab`` and ``eulerlab.targets`` (which import the whole core: 0.15 s of CPU
#: at every worker start, measured 2026-12-22; ``make test`` starts about 300 workers). Each of the two
#: packages runs its ``__init__`` when a name only it defines is first looked up (by the worker loading
#: the target, or by the target), in the same module object, so a target sees the package it would
#: see anyway. Before anything else it arms its death with eulerlab (:mod:`eulerlab.targets._parent`):
#: it is started without a ``preexec_fn``, by vfork.
WORKER_PROGRAM = """\
import importlib.util, sys, types
class Deferred(types.ModuleType):
    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        self.__class__ = types.ModuleType
        self.__spec__.loader.exec_module(self)
        return getattr(self, name)
parent = None
for name in ("eulerlab", "eulerlab.targets"):
    module = importlib.util.module_from_spec(importlib.util.find_spec(name))
    module.__class__ = Deferred
    sys.modules[name] = module
    if parent is not None:
        setattr(parent, "targets", module)
    parent = module
from eulerlab.targets._parent import arm_from_environment
arm_from_environment()
from eulerlab.targets._worker_main import main
main()
"""

#: OpenBLAS's own threads in the worker: one, unless the user set a thread count (OpenBLAS reads these
#: variables in this order). Its helper threads start and spin with the numpy import, 0.10-0.14 CPU-s of
#: each worker start's 0.31-0.35 (measured 2026-12-22, 2 cores), and an Euler target's 3x3 products gain
#: nothing from them.
_BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def _worker_env() -> dict[str, str]:
    return {} if any(name in os.environ for name in _BLAS_THREADS) else {_BLAS_THREADS[0]: "1"}


#: deaths (crashes or hangs the worker did not survive) in one call before the rest is not tried;
#: once a worker has died DEATHS_BEFORE_STRICT times, one death ends a call
DEATHS_PER_CALL, DEATHS_BEFORE_STRICT = 3, 12
#: ``allowed(rows of the call)``: the seconds the row in progress may take before it is a hang
Allowed = Callable[[int], float]


@dataclass
class _Died(Exception):  # noqa: N818 - internal signal, not an error type
    reason: str
    row: int
    count: int
    hang: bool
    channel: bool = False  # the target wrote on the channel: ``row`` is where the worker was when it was read


class _Cut(Exception):  # noqa: N818 - internal signal: the run's deadline stopped the call (the worker was killed)
    def __init__(self, deadline: RunDeadline):
        super().__init__(deadline.text())
        self.text = deadline.text()


@dataclass
class _Stats:
    hangs: int = 0
    answered: bool = False


class _Held:
    """What a :class:`Worker` holds outside Python: its process and its progress record. Apart from
    the worker, so that a finalizer can release them without keeping the worker alive."""

    def __init__(self) -> None:
        self.child: Child | None = None
        self.progress_fd = _nameless_file(PROGRESS_BYTES)
        self.progress = Progress(self.progress_fd)

    def kill(self, stderr_wait: float = 1.0) -> int | None:
        """Kill the process with everything its target started and reap it; its exit status (None:
        there was none)."""
        with signals_deferred():
            child, self.child = self.child, None
            return None if child is None else child.kill(stderr_wait)

    def release(self, stderr_wait: float = 1.0) -> None:
        """Kill the process and free the progress record (idempotent)."""
        self.kill(stderr_wait)
        if self.progress_fd >= 0:
            self.progress.close()
            os.close(self.progress_fd)
            self.progress_fd = -1


class Worker:
    """One implementation under test in its own process, restarted after each death.

    Args:
        spec: what :func:`~eulerlab.targets._load.load_target` would load.
        seq: the sequence imposed on it (``--seq``), or None.
        timeout: seconds a call may take (plus ``per_row`` seconds per row of its batch).
        startup_timeout: seconds the import may take.
        library: for a ``lib:`` spec, the keyword arguments of
            :func:`~eulerlab.targets._library.load_library` (symbols, batched).

    Raises:
        TargetError: the target cannot be imported or is not an Euler implementation.
    """

    def __init__(self, spec: str, seq: str | None, *, timeout: float = 5.0, per_row: float = 1e-3,
                 startup_timeout: float = 60.0, library: dict[str, Any] | None = None):
        self.spec, self.seq, self.library = spec, seq, dict(library or {})
        self.timeout, self.per_row, self.startup_timeout = timeout, per_row, startup_timeout
        self.stats = {which: _Stats() for which in DIRECTIONS}
        self.budget = DeathBudget(DEATHS_PER_CALL, DEATHS_BEFORE_STRICT)
        self._held = _Held()
        # the finalizer runs once: at close(), at exit, or when the worker can no longer be reached
        # (then nothing waits for the dead worker's last words on stderr)
        self._release = weakref.finalize(self, self._held.release, 0.0)
        self._channel: Channel | None = None
        self._stderr: StderrTail | None = None  # the current or last worker's
        self._received = 0  # frames received from the current worker
        self._closed = False
        self._lock = threading.RLock()
        try:
            self.info: dict[str, Any] = self._start(first=True)
        except BaseException:
            self.close()  # no worker, no progress file
            raise

    @property
    def deaths(self) -> int:
        """How often the worker died (crashed, hung, or wrote on the channel) in all."""
        return self.budget.deaths

    # -- process ---------------------------------------------------------------------------------

    def _start(self, first: bool = False) -> dict[str, Any]:
        if self._closed:
            raise ProtocolError(f"{self.spec!r}: its worker was closed")
        self._held.progress.reset()
        self._received = 0
        child = self._held.child = Child([sys.executable, "-c", WORKER_PROGRAM],
                                         pass_fds=(self._held.progress_fd,), wide_pipes=True, env=_worker_env(),
                                         arms_itself=True)
        self._stderr = child.stderr
        assert child.proc.stdin is not None and child.proc.stdout is not None
        stdin, stdout = child.proc.stdin.fileno(), child.proc.stdout.fileno()
        key = secrets.token_bytes(KEY_BYTES)
        self._channel = Channel(key, stdout, stdin, parent=True)
        try:
            try:
                os.write(stdin, key)  # 32 bytes: fits any pipe's buffer at once
                self._channel.send({"spec": self.spec, "seq": self.seq, "library": self.library,
                                    "sys_path": list(sys.path), "progress_fd": self._held.progress_fd,
                                    "timeout": self.startup_timeout})
            except OSError:
                raise _Died(self._death(child), 0, 1, hang=False) from None
            reply = self._recv(lambda count: self.startup_timeout + 2.0)
        except _Died as died:
            self._kill()
            what = "did not finish importing" if died.hang else "died while importing"
            raise TargetError(f"{self.spec!r}: the worker {what} ({died.reason})") from None
        if reply[0] == "error":
            self._kill()
            raise TargetError(reply[1] if first else f"{self.spec!r} could not be imported again: {reply[1]}")
        return dict(reply[1])

    def _kill(self) -> int | None:
        """Kill the worker with everything its target started, reap it, and drain its stderr; its
        exit status (None: there was none)."""
        return self._held.kill()

    def close(self) -> None:
        """Stop the worker (and every process its target started) and release its progress record."""
        # another thread may be waiting on this worker (a SIGTERM unwinding the main thread):
        # kill it without the lock then, and that thread sees a closed worker
        locked = self._lock.acquire(timeout=2.0)
        try:
            self._closed = True
            child = self._held.child
            if locked:
                self._release.detach()
                self._held.release()
            elif child is not None:
                child.sweep()
        finally:
            if locked:
                self._lock.release()

    def _stderr_tail(self) -> str:
        line = self._stderr.last_line() if self._stderr is not None else None
        return f"; its last words: {line!r}" if line else ""

    def _death(self, child: Child) -> str:
        """How the worker ended (after its end of file, or a failed write to it); kills what is
        left of it (see :meth:`_kill`)."""
        deadline = time.monotonic() + 1.0
        while not child.exited() and time.monotonic() < deadline:
            time.sleep(0.01)
        closed_only = not child.exited()  # the channel closed, the process lives: the target closed it
        self._kill()
        code = child.proc.wait()
        if closed_only:
            return f"the target closed eulerlab's channel (the worker was killed){self._stderr_tail()}"
        if code < 0:
            return f"the worker process was killed by {signal_name(-code)}{self._stderr_tail()}"
        return f"the worker process exited with status {code}{self._stderr_tail()}"

    def _bad_frame(self, bad: BadFrame, blame: tuple[int, int]) -> _Died:
        assert self._held.child is not None
        self._held.child.sweep()
        row, count = blame
        return _Died(f"the target wrote on eulerlab's channel (bad frame: {bad}); the worker was killed",
                     row, count, hang=False, channel=True)

    def _recv(self, allowed: Allowed) -> tuple[Any, ...]:
        """The next reply; _Died on end of file or the worker's exit (a crash or an exit), on a
        bad frame (the target wrote on the channel), or when the row in progress has run past
        ``allowed(rows of its call)`` seconds (a hang); _Cut when the run's deadline passes first
        (the worker is killed)."""
        child, channel, run = self._held.child, self._channel, current_deadline()
        assert child is not None and channel is not None
        reader, fd = channel.reader, channel.in_fd
        sel = selectors.DefaultSelector()
        sel.register(fd, selectors.EVENT_READ)
        blame: tuple[int, int] | None = None  # progress when the frame now arriving began
        try:
            last, since = self._held.progress.get(), time.monotonic()
            while True:
                if sel.select(0.05):
                    if blame is None:
                        blame = self._held.progress.get()
                    try:
                        n = reader.read_from(fd)
                    except BadFrame as bad:
                        raise self._bad_frame(bad, blame) from None
                    if not n:
                        if reader.in_frame:
                            got, want = reader.progress
                            raise self._bad_frame(BadFrame(f"truncated: {got} of {want or 'at least 32'} bytes "
                                                           "arrived before the channel closed"), blame)
                        row, count = self._held.progress.get()
                        raise _Died(self._death(child), row, count, hang=False)
                    ok, value = reader.take()
                    if ok:
                        return self._answer(value, blame)
                    if not reader.in_frame:
                        blame = None
                    continue
                if child.exited():  # dead, though something it started may hold the channel open
                    while sel.select(0):  # what it wrote before it died
                        try:
                            if not reader.read_from(fd):
                                break
                        except BadFrame as bad:
                            raise self._bad_frame(bad, blame or self._held.progress.get()) from None
                        ok, value = reader.take()
                        if ok:
                            return self._answer(value, blame or self._held.progress.get())
                    row, count = self._held.progress.get()
                    raise _Died(self._death(child), row, count, hang=False)
                if run is not None and run.passed:
                    self._kill()
                    raise _Cut(run)
                if reader.in_frame and self._held.progress.sent() > self._received:
                    # the worker has written its whole answer and the pipe is drained, yet the
                    # frame is incomplete: bytes of the target's made it announce more
                    got, want = reader.progress
                    raise self._bad_frame(BadFrame(f"truncated: {got} of {want or 'at least 32'} bytes arrived "
                                                   "and the worker has finished writing"), blame or last)
                now_progress = self._held.progress.get()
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

    def _answer(self, value: Any, blame: tuple[int, int]) -> tuple[Any, ...]:
        """A decoded frame from the worker, which must be a reply: a tuple led by its kind."""
        self._received += 1
        if not isinstance(value, tuple) or not value or not isinstance(value[0], str):
            raise self._bad_frame(BadFrame(f"an answer of type {type(value).__name__}"), blame)
        return value

    def _request(self, req: dict[str, Any], allowed: Allowed) -> tuple[Any, ...]:
        """Send ``req`` (starting a worker first if none runs) and wait for the reply; _Cut at
        once where the run's deadline has passed (nothing is started then)."""
        run = current_deadline()
        if run is not None and run.passed:
            raise _Cut(run)
        if self._held.child is None:
            self._start()
        assert self._held.child is not None and self._channel is not None
        self._held.progress.set(-1, 0)  # no row yet: a death before the first row blames none
        try:
            self._channel.send(req)
        except OSError:
            row, count = self._held.progress.get()
            raise _Died(self._death(self._held.child), row, count, hang=False) from None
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
            except _Cut as cut:
                raise NotRun(cut.text) from None
            if reply[0] == "error":
                raise TargetError(reply[1])
            return dict(reply[1])

    def call(self, which: str, seq: str | None, inputs: np.ndarray, tail: tuple[int, ...],
             ) -> tuple[np.ndarray, list[str | None]]:
        """(values (n, *tail) with NaN where failed, per-row error texts) of ``which`` on ``inputs``.
        A batch too large for one frame of the channel goes in parts, each a call of its own."""
        n = inputs.shape[0]
        row_bytes = max(inputs[:1].nbytes, 8 * int(np.prod(tail)), 1)
        part = max(1, MAX_FRAME_BYTES // 8 // row_bytes)  # room for the answers' error texts too
        if n > part:
            answers = [self.call(which, seq, inputs[s : s + part], tail) for s in range(0, n, part)]
            return np.concatenate([v for v, _ in answers]), [e for _, errs in answers for e in errs]
        values = np.full((n, *tail), np.nan)
        errors: list[str | None] = [None] * n
        stats = self.stats[which]
        pending = np.arange(n)
        # single: one row per request, once the target wrote on the channel (the progress record
        # said which row was running when its bytes were read, which may be a row later)
        whole, single, deaths = True, False, 0
        with self._lock:
            limit = self.budget.limit()
            while pending.size:
                if deaths >= limit:
                    for i in pending:
                        errors[i] = f"not run: the worker died on {deaths} rows of this batch before this one"
                    break
                batch = pending[:1] if single else pending
                req = {"op": "call", "which": which, "seq": seq,
                       "inputs": inputs if batch.size == n else inputs[batch], "tail": tail,
                       "whole_first": whole, "timeout": self.timeout, "per_row": self.per_row,
                       "hangs_before": stats.hangs, "answered_before": stats.answered}
                try:
                    reply = self._request(req, self._allowed)
                except _Cut as cut:  # the run's time is up: this row and the rest are not run
                    for i in pending:
                        errors[i] = cut.text
                    break
                except _Died as died:
                    self._kill()
                    self.budget.died()
                    deaths += 1
                    stats.hangs += died.hang
                    if died.channel and not single:
                        single = True
                        continue
                    if single:
                        died.row, died.count = 0, 1
                    if died.count != 1 or not 0 <= died.row < batch.size:  # not on one row: go row by row
                        whole = False
                        continue
                    # row by row, the rows before the one it died on came back: it does answer (their
                    # answers died with the worker and are asked again)
                    stats.answered = stats.answered or died.row > 0
                    bad = int(batch[died.row])
                    errors[bad] = died.reason
                    pending = pending[pending != bad]
                    continue
                if reply[0] == "error":
                    for i in pending:
                        errors[i] = reply[1]
                    break
                _, vals, failed, texts, hangs, answered = reply
                if batch.size == n:
                    values[...] = vals
                else:
                    values[batch] = vals
                for i, text in zip(failed, texts):
                    errors[int(batch[i])] = text
                stats.hangs += hangs
                stats.answered = stats.answered or answered
                if not single:
                    break
                pending = pending[1:]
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
            except _Cut as cut:
                raise NotRun(cut.text) from None
            except _Died as died:
                self._kill()
                self.budget.died()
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


def _nameless_file(size: int) -> int:
    """A descriptor of a zeroed file of ``size`` bytes with no name (a memfd, or a temporary file
    unlinked at once): nothing on disk to remove, whatever ends this process."""
    if hasattr(os, "memfd_create"):
        fd = os.memfd_create("eulerlab-progress", os.MFD_CLOEXEC)
    else:
        shm = "/dev/shm" if os.access("/dev/shm", os.W_OK) else None
        fd, path = tempfile.mkstemp(prefix="eulerlab-progress-", dir=shm)
        os.unlink(path)
    os.ftruncate(fd, size)
    return fd


def _write_back(arg: Any, new: Any) -> None:
    """Make the caller's argument show what the target did to its copy."""
    if isinstance(arg, np.ndarray):
        if arg.flags.writeable:
            arg[...] = np.asarray(new).reshape(arg.shape)
    elif isinstance(arg, list):
        arg[:] = new
