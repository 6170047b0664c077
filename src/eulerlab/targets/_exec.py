"""Implementations in other languages: eulerlab's line protocol over a subprocess.

The protocol (version 2; the full text is ``docs/PROTOCOL.md``): one request line in, one
response line out, numbers as shortest round-trip decimals, ``NaN`` / ``Infinity`` /
``-Infinity`` for non-finite values::

    compose <seq> <n> a11 a12 a13 a21 ...        n rows of k angles (k = len(seq))
    decompose <seq> <n> r11 r12 ... r33 ...      n rows of 9 entries, row-major
    from_quaternion <seq> <n> q1 q2 q3 q4 ...    n rows of 4 components (version 2) -> k angles
    to_quaternion <seq> <n> a11 a12 a13 ...      n rows of k angles (version 2) -> 4 components
    -> ok <n> <row> <row> ...                    each row: its values, or one token "!message"
                                                 (the implementation refused that row; no spaces)

A program may first write one line ``hello eulerlab-protocol 2 key=value ...`` declaring its
``name``, ``version``, ``conventions``, ``ops``, ``quaternion_layout`` (``wxyz`` or ``xyzw``,
with a quaternion op), ``degrees`` and ``batch`` (rows per request); a program that does not is
just as valid (its ops are compose and decompose). Version 1 hellos are read as before (no
quaternion ops). A refused row counts as a ValueError (the right answer
to bad input), like a Python implementation's.

The adapter process is isolated: a crash, a hang (timeout), a panic or garbage on stdout becomes
an exception of that call, which the engine turns into a per-row failure of the property with the
input that caused it (it retries the batch row by row), and the run goes on with a fresh process.
Nothing a program does can stall or swamp eulerlab: the request is written and the answer read
under the call's deadline (a program that stops reading its input is killed with its process
group when it passes: "stopped reading its input: N bytes of M written within T s"), a reply
line longer than :data:`REPLY_BYTES` (plus :data:`REPLY_BYTES_PER_ROW` a row) is garbage, only
the last :data:`STDERR_BYTES` of its stderr are kept, and Ctrl-C stops a call at once (and the
program). The program is a :class:`~eulerlab.targets._supervisor.Child` (it dies with eulerlab,
however eulerlab ends) and keeps to the rules of :mod:`eulerlab.targets._limits`: no call runs
past the run's deadline (one in progress then is stopped and its rows are not run), and one call
(its batch and the row-by-row retry after a death) starts the program again at most 3 times (once
it died 12 times in all, once): the rest of the call is not run. Built-in adapters
(:mod:`eulerlab.adapters._native`) and any program (``exec:COMMAND``, see :func:`executable`) go
through the same code.
"""

from __future__ import annotations

import atexit
import contextlib
import math
import os
import select
import shlex
import shutil
import subprocess
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import orjson
from numpy.typing import ArrayLike, NDArray

from .._cache import cache_root
from ..conventions import convention
from ..errors import ProtocolError, RowErrors, TargetError, TargetValueError
from ._adapter import BatchedAdapter
from ._contract import DIRECTIONS, QUATERNION_LAYOUTS
from ._limits import DeathBudget, NotRun, RunDeadline, call_end
from ._supervisor import STDERR_TAIL_BYTES, Child, StderrTail, last_line, signal_name

__all__ = ["HELLO_KEYS", "PROTOCOL_VERSION", "REPLY_BYTES", "STDERR_BYTES", "AdapterProcess", "ProcessAdapter",
           "ProtocolError", "cache_dir", "check_timeout", "executable", "format_number", "format_numbers",
           "parse_hello", "parse_response"]

#: the protocol version this eulerlab speaks (``docs/PROTOCOL.md``); it reads version 1 hellos too
PROTOCOL_VERSION = 2
#: the fields a ``hello`` line may declare (``quaternion_layout`` from version 2 on)
HELLO_KEYS = ("name", "version", "conventions", "ops", "quaternion_layout", "degrees", "batch")


def cache_dir() -> Path:
    """Where native adapters are built: ``adapters/`` in the cache folder (``EULERLAB_CACHE`` or
    ``~/.cache/eulerlab``, see :func:`eulerlab._cache.cache_root`)."""
    return cache_root() / "adapters"


def format_number(x: float) -> str:
    """One float for the line protocol: shortest round-trip repr, ``NaN``, ``Infinity``, ``-Infinity``."""
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Infinity" if x > 0 else "-Infinity"
    return repr(float(x))


def _parse_number(tok: str) -> float:
    t = tok.strip().lower()
    if t in ("nan", "-nan"):
        return math.nan
    if t in ("infinity", "inf", "+infinity"):
        return math.inf
    if t in ("-infinity", "-inf"):
        return -math.inf
    return float(tok)


def format_numbers(values: ArrayLike) -> str:
    """All values of an array as float64, space separated, each the shortest text that reads back as
    the same double (``NaN``, ``Infinity``, ``-Infinity`` for the others).

    The finite case is one ``orjson`` call on the whole array (the numbers formatted in C, about 10x
    faster than ``repr`` per number; a check sends millions of numbers to a program). orjson may
    write ``0.00001`` where ``repr`` writes ``1e-05``: both are the same double to every reader the
    protocol names (strtod, ``parse::<f64>``, ``Number``, ``Double.parseDouble``, ``ParseFloat``)."""
    flat = np.ascontiguousarray(values, dtype=np.float64).ravel()
    if np.isfinite(flat).all():
        return orjson.dumps(flat, option=orjson.OPT_SERIALIZE_NUMPY)[1:-1].replace(b",", b" ").decode("ascii")
    return " ".join(format_number(v) for v in flat.tolist())


def parse_response(line: str, n: int, width: int) -> tuple[np.ndarray, list[str | None]]:
    """Values (n, width) and per-row refusal texts from one response line.

    Raises:
        ProtocolError: the line is not ``ok <n>`` followed by n rows of ``width`` numbers or
            ``!message`` tokens; the message says which.
    """
    toks = line.split()
    expected = f"'ok {n}' and {n} row(s) of {width} numbers or '!message'"
    if len(toks) < 2 or toks[0] != "ok" or toks[1] != str(n):
        raise ProtocolError(f"expected {expected}, got {line[:200]!r}")
    if len(toks) == 2 + n * width and "!" not in line:  # fast path: every row answered
        try:
            return np.array(list(map(float, toks[2:]))).reshape(n, width), [None] * n
        except ValueError as exc:
            raise ProtocolError(f"malformed response ({exc}): {line[:200]!r}") from None
    values = np.full((n, width), np.nan)
    errors: list[str | None] = [None] * n
    pos = 2
    try:
        for i in range(n):
            if toks[pos].startswith("!"):
                errors[i] = toks[pos][1:].replace("_", " ") or "error"
                pos += 1
                continue
            values[i] = [_parse_number(t) for t in toks[pos : pos + width]]
            pos += width
    except (IndexError, ValueError):
        raise ProtocolError(f"expected {expected}, got {len(toks) - 2} value(s) that do not fit: "
                            f"{line[:200]!r}") from None
    if pos != len(toks):
        raise ProtocolError(f"expected {expected}, got {len(toks) - pos} extra value(s): {line[:200]!r}")
    return values, errors


#: the longest reply line read, plus REPLY_BYTES_PER_ROW per row asked: a longer one is garbage
REPLY_BYTES, REPLY_BYTES_PER_ROW = 1 << 20, 1 << 10
#: how much of a program's stderr is kept (its end) for error messages
STDERR_BYTES = STDERR_TAIL_BYTES
#: deaths (crash, hang, input not read, garbage) of a program that has not answered a request since
#: it was loaded after which its calls fail at once instead of starting it again
DEATHS_UNANSWERED = 2
#: deaths in one call after which the rest of the call is not run; once the program died
#: DEATHS_BEFORE_STRICT times, one death ends a call
DEATHS_PER_CALL, DEATHS_BEFORE_STRICT = 3, 12


def check_timeout(name: str, value: object) -> float:
    """``value`` as seconds: a real number > 0, or ``math.inf`` for no limit.

    Raises:
        ValueError: naming ``name``, the value and what is allowed (zero, negative, NaN, not a number).
    """
    real = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool | np.bool_)
    seconds = float(value) if real else math.nan  # type: ignore[arg-type]
    if not seconds > 0:
        raise ValueError(f"{name} must be a number of seconds > 0 (math.inf: no limit), got {value!r}")
    return seconds


def _wait(deadline: float) -> float | None:
    """The select() timeout until ``deadline`` (a time.monotonic() value; inf: None, no limit)."""
    return None if math.isinf(deadline) else max(0.0, deadline - time.monotonic())


class AdapterProcess:
    """One running adapter process, restarted after a crash or a timeout.

    Lines are read from the raw pipe with a buffer of our own, so a ``hello`` line and a response
    that arrive together are both seen (a buffered text reader would hide the second from
    ``select``). Every write to the program is non-blocking and under the call's deadline (a
    program that stops reading its input is killed, with its process group, when the deadline
    passes), and stdout is drained while a request is written, so neither side waits on the
    other. A reply line longer than its limit is garbage: the program is killed. What it writes
    on stderr is drained by a thread; the last :data:`STDERR_BYTES` are kept for error messages.
    A program that died :data:`DEATHS_UNANSWERED` times without answering a request since it was
    loaded is not started again (its calls fail at once, saying why); within one call
    (:meth:`calls`) it is started again at most :data:`DEATHS_PER_CALL` times (see
    :class:`~eulerlab.targets._limits.DeathBudget`), and no request runs past the run's deadline.
    """

    def __init__(self, command: list[str], cwd: Path | None = None):
        self.command = command
        self.cwd = cwd
        self.proc: subprocess.Popen[bytes] | None = None
        self.lock = threading.Lock()
        self.hello: dict[str, str] | None = None
        self.budget = DeathBudget(DEATHS_PER_CALL, DEATHS_BEFORE_STRICT)
        self._buf = bytearray()
        self._child: Child | None = None
        self._stderr: StderrTail | None = None
        self._last_stderr = b""
        self.deaths = 0  # since the last answer
        self.answered = False  # a request answered since it was loaded (see executable)
        self.last_death = ""

    def start(self) -> subprocess.Popen[bytes]:
        """The running process (started now if it is not running)."""
        if self.proc is None or self.proc.poll() is not None:
            if self.proc is not None:
                self.kill()
            self._buf = bytearray()
            try:
                child = Child(self.command, cwd=self.cwd)
            except OSError as exc:
                raise ProtocolError(f"cannot start {' '.join(self.command)!r}: {exc.strerror or exc}") from None
            self._child, self.proc, self._stderr = child, child.proc, child.stderr
            assert self.proc.stdin is not None
            os.set_blocking(self.proc.stdin.fileno(), False)
        return self.proc

    def kill(self) -> None:
        """Stop the process (if running), with everything it started, and close its pipes."""
        child, self._child, self.proc = self._child, None, None
        if child is not None:
            child.kill()
            self._last_stderr = child.stderr.data()
            self._stderr = None

    @contextlib.contextmanager
    def calls(self) -> Iterator[None]:
        """One call of the implementation (its requests, a retry row by row included): the
        program's deaths in it are counted against :data:`DEATHS_PER_CALL`."""
        with self.budget.call():
            yield

    def close(self) -> None:
        """Stop the process (the object is not used again)."""
        self.kill()

    def stderr_tail(self) -> bytes:
        """The end (at most :data:`STDERR_BYTES`) of what the current or last process wrote on stderr."""
        return self._stderr.data() if self._stderr is not None else self._last_stderr

    def last_words(self) -> str:
        """``; it said on stderr: '...'`` (its last stderr line), or ``""``."""
        if self._stderr is not None:
            self._stderr.finish(0.2)  # a dying child's last words may be in flight
        line = last_line(self.stderr_tail()[-4096:])
        return f"; it said on stderr: {line!r}" if line else ""

    def exit_text(self, proc: subprocess.Popen[bytes]) -> str:
        """How ``proc`` ended: ``exit status N`` or ``killed by SIGNAME`` (waits for it, at most 2 s
        before it is killed: a program that closed its stdout but lives on)."""
        try:
            code = proc.wait(2.0)
        except subprocess.TimeoutExpired:
            self.kill()
            code = proc.wait()
        return f"killed by {signal_name(-code)}" if code < 0 else f"exit status {code}"

    def _died(self, text: str) -> ProtocolError:
        """Kill the process; the ProtocolError of a death described by ``text`` (counted)."""
        self.kill()
        self.deaths += 1
        self.budget.died()
        self.last_death = text
        return ProtocolError(text)

    def _cut(self, run: RunDeadline) -> NotRun:
        """Kill the process, stopped by the run's deadline (not a death: the time was the run's)."""
        self.kill()
        return NotRun(run.text())

    def _read(self, proc: subprocess.Popen[bytes], limit: int) -> None:
        """Read what stdout holds into the buffer; ProtocolError on EOF or a line past ``limit`` bytes."""
        assert proc.stdout is not None
        chunk = os.read(proc.stdout.fileno(), 1 << 20)
        if not chunk:
            text = self.exit_text(proc)
            raise self._died(f"the adapter process crashed ({text}){self.last_words()}")
        self._buf += chunk
        if len(self._buf) > limit and self._buf.find(b"\n", 0, limit + 1) < 0:
            head = bytes(self._buf[:60]).decode("utf-8", "replace")
            raise self._died(f"the adapter process wrote a line of more than {limit} bytes without a newline "
                             f"(an endless line?), starting {head!r}; it was stopped")

    def _line(self, proc: subprocess.Popen[bytes], deadline: float, limit: int = REPLY_BYTES) -> str | None:
        """The next line (without its newline); None when ``deadline`` passes first; ProtocolError on
        EOF or a line longer than ``limit`` bytes."""
        assert proc.stdout is not None
        fd = proc.stdout.fileno()
        while True:
            nl = self._buf.find(b"\n", 0, limit + 1)
            if nl >= 0:
                line = bytes(self._buf[:nl])
                del self._buf[: nl + 1]
                return line.decode("utf-8", "replace").rstrip("\r")
            ready, _, _ = select.select([fd], [], [], _wait(deadline))
            if not ready:
                return None
            self._read(proc, limit)

    def _send(self, proc: subprocess.Popen[bytes], data: bytes, deadline: float, timeout: float,
              limit: int, run: RunDeadline | None = None) -> None:
        """Write ``data`` before ``deadline``, reading stdout meanwhile (a program may answer, or say
        hello, before it has read everything); ProtocolError when it dies or stops reading, NotRun
        when ``deadline`` is the run's (``run``) and passes first."""
        assert proc.stdin is not None and proc.stdout is not None
        out, inp = proc.stdin.fileno(), proc.stdout.fileno()
        view, done = memoryview(data), 0
        while done < len(data):
            readable, writable, _ = select.select([inp], [out], [], _wait(deadline))
            if not readable and not writable:
                if run is not None:
                    raise self._cut(run)
                raise self._died(f"the adapter process stopped reading its input: {done} bytes of {len(data)} "
                                 f"written within {timeout:.3g} s")
            if readable:
                self._read(proc, limit)
            if writable:
                try:
                    done += os.write(out, view[done: done + (1 << 16)])
                except BlockingIOError:
                    pass
                except OSError:  # EPIPE: it closed its input or died
                    text = self.exit_text(proc)
                    raise self._died(f"the adapter process died ({text}){self.last_words()}") from None

    def _take_hello(self, line: str) -> bool:
        if not line.startswith("hello"):
            return False
        self.hello = parse_hello(line)
        return True

    def greet(self, timeout: float) -> dict[str, str] | None:
        """Start the process and wait up to ``timeout`` s for its optional ``hello`` line."""
        with self.lock:
            proc = self.start()
            if self.hello is not None:
                return self.hello
            try:
                line = self._line(proc, time.monotonic() + timeout)
            except BaseException:
                self.kill()
                raise
            if line is None:
                return None
            if not self._take_hello(line):
                self.kill()
                raise ProtocolError(f"it wrote {line[:200]!r} before any request; expected nothing, or one line "
                                    "'hello eulerlab-protocol 1 ...'")
            return self.hello

    def request(self, line: str, timeout: float, *, limit: int = REPLY_BYTES) -> str:
        """Send one line, return the response line, both within ``timeout`` s (inf: no limit);
        ProtocolError on a crash, a hang, input not read, EOF or a reply longer than ``limit``
        bytes. A ``hello`` line before the response is taken as the program's handshake. Any
        other exception (a KeyboardInterrupt) kills the process too: its stream is out of step.
        NotRun (a ProtocolError reading ``"not run: ..."``) where the run's deadline passes first
        (or has passed: nothing is sent) or the call's death budget is spent."""
        with self.lock:
            if not self.answered and self.deaths >= DEATHS_UNANSWERED:
                raise ProtocolError(f"not run: the adapter process died on its last {self.deaths} requests "
                                    f"and has answered none since it was loaded (the last: {self.last_death})")
            if self.budget.spent():
                raise NotRun(f"not run: the adapter process died on {self.budget.in_call()} requests of this "
                             f"call before this one (the last: {self.last_death})")
            deadline, run = call_end(timeout)
            proc = self.start()
            try:
                self._send(proc, line.encode() + b"\n", deadline, timeout, limit, run)
                while True:
                    out = self._line(proc, deadline, limit)
                    if out is None:
                        if run is not None:
                            raise self._cut(run)
                        raise self._died(f"the adapter process did not answer within {timeout:.3g} s (hang)")
                    if not self._take_hello(out):
                        self.deaths, self.answered = 0, True
                        return out
            except ProtocolError:
                raise
            except BaseException:
                self.kill()
                raise


def parse_hello(line: str) -> dict[str, str]:
    """The ``key=value`` fields of a ``hello eulerlab-protocol VERSION key=value ...`` line.

    The protocol version is the field ``protocol`` of the result (``"1"`` or ``"2"``).

    Raises:
        ProtocolError: not a hello line of a protocol version this eulerlab speaks, or a field
            that version does not have.
    """
    toks = line.split()
    if len(toks) < 3 or toks[0] != "hello" or toks[1] != "eulerlab-protocol":
        raise ProtocolError(f"expected 'hello eulerlab-protocol {PROTOCOL_VERSION} key=value ...', got {line[:200]!r}")
    if toks[2] not in ("1", "2"):
        raise ProtocolError(f"the program speaks protocol version {toks[2]!r}; this eulerlab speaks 1 and "
                            f"{PROTOCOL_VERSION}")
    keys = HELLO_KEYS if toks[2] == "2" else tuple(k for k in HELLO_KEYS if k != "quaternion_layout")
    fields: dict[str, str] = {"protocol": toks[2]}
    for tok in toks[3:]:
        key, eq, value = tok.partition("=")
        if not eq or key not in keys:
            raise ProtocolError(f"hello: unexpected field {tok!r}; expected key=value with a key among "
                                f"{', '.join(keys)} (protocol version {toks[2]})")
        fields[key] = value
    return fields


_PROCESSES: dict[tuple[str, ...], AdapterProcess] = {}


@atexit.register
def _stop_all() -> None:
    for p in _PROCESSES.values():
        p.close()


@dataclass(frozen=True)
class ProcessAdapter(BatchedAdapter):
    """An implementation in another language behind the line protocol.

    Attributes:
        name: adapter name (``three``, ``glam``, ...) or the ``exec:`` spec.
        language: ``js``, ``rust``, ``cpp``, ``java``, or ``exec`` for any program.
        argv: the command that runs it; ``{build}`` is replaced by the build directory.
        ops: the functions the implementation offers (the others are methods here, not offered).
        quaternion_layout: the order of the quaternion functions' components, None without them.
        timeout: seconds per call (writing the request and reading the answer), plus ``per_row``
            seconds per row of the batch; ``math.inf``: no limit.
        batch: the most rows per request (0: no limit); larger batches are split.
        build_dir: where a built-in adapter is built (None: the command runs in ``cwd``).
        cwd: the working directory of an ``exec:`` program (None: eulerlab's).
    """

    name: str = ""
    language: str = ""
    argv: tuple[str, ...] = ()
    ops: tuple[str, ...] = ("compose", "decompose")
    quaternion_layout: str | None = None
    timeout: float = 10.0
    per_row: float = 2e-4
    batch: int = 0
    build_dir: str | None = None
    cwd: str | None = None
    extra: dict[str, object] = field(default_factory=dict, hash=False, compare=False)

    @property
    def label(self) -> str:
        """The adapter's name, or the ``exec:`` spec, in messages."""
        return self.name or "the program"

    @property
    def target_functions(self) -> tuple[str, ...]:
        """The functions the program offers (its ``ops``)."""
        return self.ops

    def __post_init__(self) -> None:
        """Refuse a timeout that would fail every call (zero, negative, NaN) or a negative ``per_row``."""
        check_timeout(f"{self.name or 'the adapter'}: timeout", self.timeout)
        if not (self.per_row >= 0 and math.isfinite(self.per_row)):
            raise ValueError(f"{self.name or 'the adapter'}: per_row must be a finite number of seconds >= 0, "
                             f"got {self.per_row!r}")

    def _build(self) -> Path | None:
        if self.language == "exec":
            return Path(self.cwd) if self.cwd else None
        return Path(self.build_dir) if self.build_dir else cache_dir() / self.name

    def _argv(self, build: Path | None) -> tuple[str, ...]:
        return tuple(a.replace("{build}", str(build)) for a in self.argv)

    def _process(self) -> AdapterProcess:
        build = self._build()
        argv = self._argv(build)
        if self.language != "exec" and argv not in _PROCESSES and not (Path(argv[0]).exists() or shutil.which(argv[0])):
            raise ProtocolError(f"{self.name} is not built: run `eulerlab adapters build {self.name}`")
        if argv not in _PROCESSES:
            _PROCESSES[argv] = AdapterProcess(list(argv), cwd=build if build is not None and build.is_dir() else None)
        return _PROCESSES[argv]

    def close(self) -> None:
        """Stop the program's process, if it runs (the next call starts it again)."""
        proc = _PROCESSES.pop(self._argv(self._build()), None)
        if proc is not None:
            proc.close()

    def calls(self) -> contextlib.AbstractContextManager[None]:
        """One call of the implementation, for the death budget (see :meth:`AdapterProcess.calls`);
        nothing where the program cannot be run (the call says why)."""
        try:
            return self._process().calls()
        except ProtocolError:
            return contextlib.nullcontext()

    def deaths(self) -> int:
        """How often the program died (crash, hang, input not read, garbage) in all."""
        try:
            return self._process().budget.deaths
        except ProtocolError:  # not built: it never ran
            return 0

    def _call(self, op: str, data: np.ndarray, width_in: int, width_out: int) -> np.ndarray:
        with self.calls():
            return self._call_in_scope(op, data, width_in, width_out)

    def _call_in_scope(self, op: str, data: np.ndarray, width_in: int, width_out: int) -> np.ndarray:
        rows = data.reshape(-1, width_in)
        n = rows.shape[0]
        if self.batch and n > self.batch:  # the program takes at most `batch` rows per request
            parts: list[np.ndarray] = []
            errors: list[str | None] = []
            for i in range(0, n, self.batch):
                try:
                    parts.append(self._call(op, rows[i: i + self.batch], width_in, width_out))
                    errors += [None] * len(parts[-1])
                except RowErrors as partial:
                    parts.append(np.asarray(partial.values, dtype=float).reshape(-1, width_out))
                    errors += partial.errors
                except (TargetValueError, ProtocolError) as exc:  # a one-row chunk refused or crashed
                    parts.append(np.full((len(rows[i: i + self.batch]), width_out), np.nan))
                    errors += [str(exc)] * len(parts[-1])
            values = np.concatenate(parts)
            if any(errors):
                raise RowErrors(values, errors)
            return values
        line = f"{op} {self.convention} {n} " + format_numbers(rows)
        resp = self._process().request(line, self.timeout + self.per_row * n,
                                       limit=REPLY_BYTES + REPLY_BYTES_PER_ROW * n)
        values, refused = parse_response(resp, n, width_out)
        if any(refused):
            if n == 1:  # a refusal of the one row: the protocol's ValueError
                raise TargetValueError(f"{self.name} refused it: {refused[0]}")
            raise RowErrors(values, refused)  # the caller reshapes the (n, width) values
        return values

    def compose(self, angles: ArrayLike) -> NDArray[np.float64]:
        """(k,) or (n, k) radians -> (3, 3) or (n, 3, 3), computed by the library's process."""
        a = np.asarray(angles, dtype=float)
        k = len(self.convention)
        out = self._call("compose", a, k, 9)
        return out.reshape(*a.shape[:-1], 3, 3)

    def decompose(self, matrix: ArrayLike) -> NDArray[np.float64]:
        """(3, 3) or (n, 3, 3) -> (k,) or (n, k) radians, computed by the library's process."""
        m = np.asarray(matrix, dtype=float)
        k = len(self.convention)
        out = self._call("decompose", m, 9, k)
        return out.reshape(*m.shape[:-2], k)

    def from_quaternion(self, quaternion: ArrayLike) -> NDArray[np.float64]:
        """(4,) or (n, 4) in ``quaternion_layout`` -> (k,) or (n, k) radians, computed by the program."""
        q = np.asarray(quaternion, dtype=float)
        k = len(self.convention)
        return self._call("from_quaternion", q, 4, k).reshape(*q.shape[:-1], k)

    def to_quaternion(self, angles: ArrayLike) -> NDArray[np.float64]:
        """(k,) or (n, k) radians -> (4,) or (n, 4) in ``quaternion_layout``, computed by the program."""
        a = np.asarray(angles, dtype=float)
        return self._call("to_quaternion", a, len(self.convention), 4).reshape(*a.shape[:-1], 4)


def executable(command: str, seq: str | None, *, timeout: float = 10.0, startup_timeout: float = 10.0,
               ) -> ProcessAdapter:
    """The program ``command`` (split like a shell would, run in the current directory) as an
    implementation under test, after its first answers were checked.

    Without ``seq`` the program must declare its conventions in a ``hello`` line. Each direction
    it offers is asked once (``compose`` of small angles, ``decompose`` of the identity): an answer
    that is not ``ok 1`` with the right number of values is a usage error, not a finding. With
    ``seq`` nothing waits for a hello: a hello that arrives before the first answer counts.

    ``timeout`` is the seconds one call may take (``math.inf``: no limit), ``startup_timeout`` the
    seconds to wait for the hello when ``seq`` is not given.

    Raises:
        ValueError: ``timeout`` or ``startup_timeout`` is not a number of seconds > 0.
        TargetError: the command is empty or does not start, the program dies or does not answer
            in the protocol, its hello is malformed or lacks ``seq``, or a first answer has the
            wrong width; each message names what was expected and what came back.
    """
    check_timeout("timeout", timeout)
    check_timeout("startup_timeout", startup_timeout)
    try:
        argv = tuple(shlex.split(command))
    except ValueError as exc:
        raise TargetError(f"exec:{command}: cannot split the command ({exc})") from None
    if not argv:
        raise TargetError("exec: needs a command, e.g. exec:'./my-adapter --flag' or exec:'node adapter.js'")
    spec = f"exec:{command}"
    proc = AdapterProcess(list(argv))
    try:
        hello = proc.greet(startup_timeout if seq is None else 0.0)
        first = None
        if hello is None and seq is not None:  # ask at once; a hello, if any, comes before the answer
            try:
                first = _ask(proc, "compose", convention(seq).seq, timeout)
            except ProtocolError:
                if proc.hello is not None:  # what its hello says wrong explains more than what came after
                    _from_hello(spec, argv, seq, proc.hello, timeout)
                raise
            hello = proc.hello
        adapter = _from_hello(spec, argv, seq, hello or {}, timeout)
        if proc.proc is not None and proc.proc.poll() is not None and seq is None:
            raise TargetError(f"{spec}: it exited ({proc.exit_text(proc.proc)}) before any request"
                              f"{proc.last_words()}")
        previous = _PROCESSES.get(argv)
        if previous is not None:  # the same command loaded again: one process per command
            previous.close()
        _PROCESSES[argv] = proc
        k = len(adapter.convention)
        widths = {"compose": 9, "decompose": k, "from_quaternion": k, "to_quaternion": 4}
        for op in adapter.ops:
            asked = first if op == "compose" and first is not None else _ask(proc, op, adapter.convention, timeout)
            _first_answer(*asked, widths[op])
        proc.answered = False  # the probes do not count: has it answered a request of the run?
    except (ProtocolError, ValueError) as exc:
        proc.close()
        _PROCESSES.pop(argv, None)
        if isinstance(exc, TargetError):
            raise
        raise TargetError(f"{spec}: {exc}") from None
    return adapter


_PROBES = {"compose": [0.1, 0.2, 0.3], "decompose": np.eye(3).ravel().tolist(),
           "from_quaternion": [0.5, 0.5, 0.5, 0.5], "to_quaternion": [0.1, 0.2, 0.3]}


def _ask(proc: AdapterProcess, op: str, seq: str, timeout: float) -> tuple[str, str]:
    """(request, answer) of the first call of ``op``: a plain input, with time for a JIT to warm up."""
    values = _PROBES[op][: len(seq)] if op in ("compose", "to_quaternion") else _PROBES[op]
    line = f"{op} {seq} 1 " + format_numbers(np.array(values))
    try:
        return line, proc.request(line, 2 * timeout + 2.0)
    except ProtocolError as exc:
        raise ProtocolError(f"asked {line!r}: {exc}") from None


def _first_answer(line: str, answer: str, width: int) -> None:
    """ProtocolError unless ``answer`` is ``ok 1`` and one row of ``width`` values (or a refusal)."""
    try:
        parse_response(answer, 1, width)
    except ProtocolError as exc:
        raise ProtocolError(f"asked {line!r}: {exc}") from None


def _from_hello(spec: str, argv: tuple[str, ...], seq: str | None, hello: dict[str, str],
                timeout: float) -> ProcessAdapter:
    """The adapter the hello (possibly empty) and ``--seq`` describe; TargetError where they conflict."""
    declared = tuple(c for c in hello.get("conventions", "").split(",") if c)
    try:
        for c in declared:
            convention(c)
        if seq is None and not declared:
            raise TargetError(f"{spec}: pass --seq (the convention it implements), or have the program declare it in "
                              f"a first line 'hello eulerlab-protocol {PROTOCOL_VERSION} conventions=ZYX'")
        seq = convention(seq).seq if seq is not None else declared[0]
    except TargetError:
        raise
    except ValueError as exc:
        raise TargetError(f"{spec}: hello conventions: {exc}") from None
    if declared and seq not in declared:
        raise TargetError(f"{spec} declares {', '.join(declared)} in its hello; {seq!r} is not among them")
    version = hello.get("protocol", "1")
    offered = DIRECTIONS if version == "2" else ("compose", "decompose")
    ops = tuple(hello.get("ops", "compose,decompose").split(","))
    if not ops or not set(ops) <= set(offered):
        raise TargetError(f"{spec}: hello ops={hello.get('ops')!r}; expected some of {','.join(offered)} "
                          f"(protocol version {version}), comma separated")
    layout = hello.get("quaternion_layout")
    quaternions = [op for op in ops if "quaternion" in op]
    if quaternions and layout not in QUATERNION_LAYOUTS:
        raise TargetError(f"{spec}: hello ops={','.join(ops)} with quaternion_layout={layout!r}; expected "
                          f"quaternion_layout={' or '.join(QUATERNION_LAYOUTS)} (the order of the components)")
    if layout is not None and not quaternions:
        raise TargetError(f"{spec}: hello quaternion_layout={layout} without from_quaternion or to_quaternion in ops")
    degrees = _hello_int(spec, hello, "degrees", 0)
    if degrees not in (0, 1):
        raise TargetError(f"{spec}: hello degrees={degrees}; expected 0 (radians) or 1 (degrees)")
    return ProcessAdapter(convention=seq, conventions=declared or (seq,), name=spec, language="exec", argv=argv,
                          ops=tuple(op for op in DIRECTIONS if op in ops), quaternion_layout=layout,
                          timeout=timeout, batch=_hello_int(spec, hello, "batch", 0), degrees=bool(degrees),
                          extra={"hello": hello})


def _hello_int(spec: str, hello: dict[str, str], key: str, default: int) -> int:
    text = hello.get(key)
    if text is None:
        return default
    if not text.isdigit():
        raise TargetError(f"{spec}: hello {key}={text!r}; expected a non-negative whole number")
    return int(text)
