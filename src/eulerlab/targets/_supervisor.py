"""The one supervisor of eulerlab's child processes: the worker of a Python or ``lib:`` target
(:mod:`eulerlab.targets._worker`) and the program of an ``exec:`` target or a built-in adapter
(:mod:`eulerlab.targets._exec`) are each a :class:`Child`, started, watched and killed here.

A child is started

* in a session (and process group) of its own, with a token in its environment
  (:data:`~eulerlab.targets._tree.TOKEN_ENV`), so that :func:`~eulerlab.targets._tree.kill_tree`
  finds every process it starts, also ones that leave its group or double-fork;
* so that it dies with eulerlab (Linux): the child arms ``PR_SET_PDEATHSIG`` (SIGKILL) before
  it runs its program (:mod:`eulerlab.targets._parent`), so however eulerlab ends, ``kill -9``
  included, the kernel kills the child too, a worker stuck in a hung call of its target
  included. The signal follows the end of the *thread* that started the child, so children are
  started from the main thread or, for other threads, from one launcher thread that lives as
  long as the process;
* by ``vfork``, never by a ``fork`` of eulerlab: eulerlab's worker arms itself, and a program
  eulerlab did not write is started through a small Python program that arms itself and then
  executes the program in its own place (:data:`_EXEC_ARMED`). A fork of a process with threads
  can deadlock (jax runs threads, and warns of it), and a fork copies the page tables of a process
  that may hold a gigabyte. Measured 2026-12-25: a program started and killed took 13-16 ms by a
  fork of a process that had just run one jax array (15-17 ms of CPU) and takes 21-26 ms through
  the launcher (22-26 ms of CPU, most of it Python's start); the fork of a worker-sized process
  cost 20-80 ms;
* with its stderr on a pipe that a :class:`StderrTail` drains (its last words for failures);
* with SIGINT and SIGTERM held while it is started or killed (:func:`signals_deferred`), so their
  exception cannot leave a child that nobody knows of, or one half killed.

:meth:`Child.kill` kills it with everything it started before it is reaped (its pid cannot have
been reused then). The rules that keep a run finite (each call's end, the run's deadline, the
death budget that bounds restarts) are in :mod:`eulerlab.targets._limits`; both transports apply
them. SIGTERM becomes an orderly exit under :func:`terminate_on_sigterm`.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import queue
import secrets
import signal
import subprocess
import sys
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType

from . import _parent
from ._parent import PARENT_ENV, die_with
from ._tree import TOKEN_ENV, kill_tree, process_start

__all__ = ["STDERR_TAIL_BYTES", "Child", "StderrTail", "Terminated", "last_line", "signal_name", "signals_deferred",
           "terminate_on_sigterm"]

#: bytes of a child's stderr that :class:`StderrTail` keeps (the end of what it wrote)
STDERR_TAIL_BYTES = 64 << 10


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


# -- a supervised child -----------------------------------------------------------------------------


class Child:
    """One child process under supervision (see the module docstring).

    Args:
        argv: the program and its arguments.
        cwd: its working directory (None: eulerlab's).
        pass_fds: descriptors it inherits besides its stdin, stdout and stderr.
        wide_pipes: give its pipes 1 MiB of buffer (Linux), so a big message crosses in a few reads.
        env: variables set in its environment besides eulerlab's own.
        arms_itself: the program runs :func:`eulerlab.targets._parent.arm_from_environment` first
            thing (eulerlab's worker does), so it is started without a ``preexec_fn``.

    Attributes:
        proc: the process (stdin and stdout are pipes; stderr is drained by ``stderr``).
        token: the value of :data:`~eulerlab.targets._tree.TOKEN_ENV` in its environment.
        stderr: the end of what it wrote on stderr.

    Raises:
        OSError: the program cannot be started.
    """

    def __init__(self, argv: Sequence[str], *, cwd: str | Path | None = None, pass_fds: Sequence[int] = (),
                 wide_pipes: bool = False, env: Mapping[str, str] | None = None, arms_itself: bool = False):
        self.argv = list(argv)
        self.token = secrets.token_hex(16)
        err_r, err_w = os.pipe()
        try:
            with signals_deferred():  # a SIGTERM now would leave a child nobody knows of
                self.proc = _LAUNCHER.popen(self.argv, cwd=cwd, pass_fds=tuple(pass_fds), stderr=err_w,
                                            env={**os.environ, **(env or {}), TOKEN_ENV: self.token},
                                            arms_itself=arms_itself)
                self._since = process_start(self.proc.pid)
        except BaseException:
            os.close(err_r)
            raise
        finally:
            os.close(err_w)
        assert self.proc.stdin is not None and self.proc.stdout is not None
        if wide_pipes:
            for fd in (err_r, self.proc.stdin.fileno(), self.proc.stdout.fileno()):
                _widen(fd)
        self.stderr = StderrTail(err_r)

    @property
    def pid(self) -> int:
        """The child's process id."""
        return self.proc.pid

    def exited(self) -> bool:
        """True once the child has ended (it is not reaped: its pid stays reserved)."""
        if self.proc.returncode is not None:
            return True
        try:
            return os.waitid(os.P_PID, self.proc.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is not None
        except ChildProcessError:
            return True

    def sweep(self) -> None:
        """SIGKILL the child and everything it started, without reaping it (safe from any thread)."""
        reaped = self.proc.returncode is not None  # then its pid may be another process's
        kill_tree(self.proc.pid, token=self.token, since=self._since, spare_root=reaped, reaped=reaped)

    def kill(self, stderr_wait: float = 1.0) -> int:
        """Kill the child with everything it started, reap it, close its pipes and wait up to
        ``stderr_wait`` seconds for the end of its stderr; its exit status (negative: a signal)."""
        with signals_deferred():
            # before it is reaped its pid cannot have been reused; once reaped (by a poll), only
            # what carries its token or sits in its group is killed
            self.sweep()
            code = self.proc.wait()
            for pipe in (self.proc.stdin, self.proc.stdout):
                if pipe is not None:
                    with contextlib.suppress(OSError):
                        pipe.close()
        self.stderr.finish(stderr_wait)
        return code


@dataclass(frozen=True, kw_only=True)
class _Spawn:
    """What starting one child takes (see :meth:`_Launcher.popen`)."""

    argv: list[str]
    cwd: str | Path | None
    pass_fds: tuple[int, ...]
    stderr: int
    env: dict[str, str]
    arms_itself: bool

    def popen(self) -> subprocess.Popen[bytes]:
        """The child, in a session of its own, stdin and stdout pipes, armed to die with this process
        (:mod:`eulerlab.targets._parent`): by itself, given this pid, or by :data:`_EXEC_ARMED`
        before it executes the program (without a Python to run that, by a ``preexec_fn``)."""
        me = os.getpid()
        env = {**self.env, PARENT_ENV: str(me)}
        if self.arms_itself:
            return self._popen(self.argv, env, self.pass_fds)
        if not sys.executable:
            # a preexec_fn: Python starts the child by a fork of this process, not by vfork
            return self._popen(self.argv, self.env, self.pass_fds, preexec=die_with(me))
        errors_r, errors_w = os.pipe()
        try:
            try:
                proc = self._popen([sys.executable, "-I", "-S", "-c", _EXEC_ARMED, _parent.__file__,
                                    str(errors_w), *self.argv], env, (*self.pass_fds, errors_w))
            finally:
                os.close(errors_w)
            failed = _read_to_end(errors_r)  # end of file: the program runs (or the child ended before)
        finally:
            os.close(errors_r)
        if failed:
            proc.wait()
            for pipe in (proc.stdin, proc.stdout):
                if pipe is not None:
                    pipe.close()
            code = int(failed)
            raise OSError(code, os.strerror(code), self.argv[0])
        return proc

    def _popen(self, argv: list[str], env: dict[str, str], pass_fds: tuple[int, ...],
               preexec: Callable[[], None] | None = None) -> subprocess.Popen[bytes]:
        return subprocess.Popen(argv, cwd=self.cwd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,  # noqa: S603
                                stderr=self.stderr, pass_fds=pass_fds, env=env, start_new_session=True,
                                preexec_fn=preexec)  # noqa: PLW1509 - async-signal-safe enough: one prctl


#: The program that starts a program eulerlab did not write (an ``exec:`` program, an adapter):
#: ``python -I -S -c _EXEC_ARMED <_parent.py> <fd> PROGRAM ARGS...``. It loads
#: :mod:`eulerlab.targets._parent` from its file (no eulerlab import: 20-25 ms a start), arms
#: itself, gives SIGPIPE and SIGXFSZ back their defaults (Python ignores them; subprocess restores
#: them for the programs it starts) and executes the program in its place, with the same pid. An
#: exec that fails writes its errno on ``fd`` and exits 127; one that succeeds closes ``fd``.
_EXEC_ARMED = """\
import importlib.util, os, signal, sys
spec = importlib.util.spec_from_file_location("eulerlab_parent", sys.argv[1])
parent = importlib.util.module_from_spec(spec)
spec.loader.exec_module(parent)
parent.arm_from_environment()
for name in ("SIGPIPE", "SIGXFSZ"):
    if hasattr(signal, name):
        signal.signal(getattr(signal, name), signal.SIG_DFL)
errors = int(sys.argv[2])
os.set_inheritable(errors, False)
try:
    os.execvp(sys.argv[3], sys.argv[3:])
except OSError as exc:
    os.write(errors, str(exc.errno or 0).encode())
os._exit(127)
"""


def _read_to_end(fd: int) -> bytes:
    chunks = []
    while chunk := os.read(fd, 64):
        chunks.append(chunk)
    return b"".join(chunks)


class _Launcher:
    """Starts the children of eulerlab: those of the main thread there, those of other threads in
    one daemon thread that lives as long as the process (``PR_SET_PDEATHSIG`` fires when the
    thread that started a child ends: a child of a short-lived thread would die with it)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._jobs: queue.SimpleQueue[tuple[_Spawn, list[subprocess.Popen[bytes] | BaseException],
                                            threading.Event]] = queue.SimpleQueue()
        self._thread: threading.Thread | None = None

    def popen(self, argv: list[str], *, cwd: str | Path | None, pass_fds: tuple[int, ...], stderr: int,
              env: dict[str, str], arms_itself: bool) -> subprocess.Popen[bytes]:
        """Start ``argv`` (see :meth:`_Spawn.popen`) from a thread that outlives it."""
        job = _Spawn(argv=argv, cwd=cwd, pass_fds=pass_fds, stderr=stderr, env=env, arms_itself=arms_itself)
        if threading.current_thread() is threading.main_thread():
            return job.popen()
        with self._lock:
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._serve, name="eulerlab-launcher", daemon=True)
                self._thread.start()
        box: list[subprocess.Popen[bytes] | BaseException] = []
        done = threading.Event()
        self._jobs.put((job, box, done))
        done.wait()
        if isinstance(box[0], BaseException):
            raise box[0]
        return box[0]

    def _serve(self) -> None:
        if hasattr(signal, "pthread_sigmask"):
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        while True:
            job, box, done = self._jobs.get()
            try:
                box.append(job.popen())
            except BaseException as exc:  # noqa: BLE001 - handed to the thread that asked
                box.append(exc)
            done.set()


_LAUNCHER = _Launcher()


@contextlib.contextmanager
def signals_deferred() -> Iterator[None]:
    """SIGINT and SIGTERM wait until the block is done (in the main thread; eulerlab's own
    threads block them for good), so their exception cannot leave a child half started or half
    killed."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _widen(fd: int) -> None:
    """Give a pipe 1 MiB of buffer (Linux), so a batch crosses it in a few reads, not hundreds."""
    try:
        fcntl.fcntl(fd, getattr(fcntl, "F_SETPIPE_SZ", 1031), 1 << 20)
    except OSError:
        pass  # not Linux, or above the system's limit: the default buffer works, a little slower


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
