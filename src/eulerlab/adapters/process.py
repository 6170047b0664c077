"""Implementations in other languages: eulerlab's line protocol over a subprocess.

The protocol (version 1; the full text is ``docs/PROTOCOL.md``): one request line in, one
response line out, numbers as shortest round-trip decimals, ``NaN`` / ``Infinity`` /
``-Infinity`` for non-finite values::

    compose <seq> <n> a11 a12 a13 a21 ...        n rows of k angles (k = len(seq))
    decompose <seq> <n> r11 r12 ... r33 ...      n rows of 9 entries, row-major
    -> ok <n> <row> <row> ...                    each row: its values, or one token "!message"
                                                 (the implementation refused that row; no spaces)

A program may first write one line ``hello eulerlab-protocol 1 key=value ...`` declaring its
``name``, ``version``, ``conventions``, ``ops``, ``degrees`` and ``batch`` (rows per request); a
program that does not is just as valid. A refused row counts as a ValueError (the right answer
to bad input), like a Python implementation's.

The adapter process is isolated: a crash, a hang (timeout), a panic or garbage on stdout becomes
an exception of that call, which the engine turns into a per-row failure of the property with the
input that caused it (it retries the batch row by row), and the run goes on with a fresh process.
Built-in adapters (:mod:`eulerlab.adapters.native`) and any program (``exec:COMMAND``, see
:func:`executable`) go through the same code.
"""

from __future__ import annotations

import atexit
import math
import os
import select
import shlex
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._cache import cache_root
from .._subprocess import last_stderr_line, signal_name
from ..conventions import convention
from ..errors import ProtocolError, RowErrors, TargetError, TargetValueError
from ._base import BatchedAdapter

__all__ = ["HELLO_KEYS", "PROTOCOL_VERSION", "AdapterProcess", "ProcessAdapter", "ProtocolError", "cache_dir",
           "executable", "format_number", "format_numbers", "parse_hello", "parse_response"]

#: the protocol version this eulerlab speaks (``docs/PROTOCOL.md``)
PROTOCOL_VERSION = 1
#: the fields a ``hello`` line may declare
HELLO_KEYS = ("name", "version", "conventions", "ops", "degrees", "batch")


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


def format_numbers(values: np.ndarray) -> str:
    """All values of an array, space separated (fast path: repr of finite floats)."""
    flat = values.ravel().tolist()
    if np.isfinite(values).all():
        return " ".join(map(repr, flat))
    return " ".join(format_number(v) for v in flat)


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


class AdapterProcess:
    """One running adapter process, restarted after a crash or a timeout.

    Lines are read from the raw pipe with a buffer of our own, so a ``hello`` line and a response
    that arrive together are both seen (a buffered text reader would hide the second from
    ``select``). What the program writes on stderr is kept (the last 64 KiB) for error messages.
    """

    def __init__(self, command: list[str], cwd: Path | None = None):
        self.command = command
        self.cwd = cwd
        self.proc: subprocess.Popen[bytes] | None = None
        self.lock = threading.Lock()
        self.hello: dict[str, str] | None = None
        self._buf = bytearray()
        self._stderr = tempfile.TemporaryFile()

    def start(self) -> subprocess.Popen[bytes]:
        """The running process (started now if it is not running)."""
        if self.proc is None or self.proc.poll() is not None:
            self._buf = bytearray()
            self._stderr.seek(0)
            self._stderr.truncate()
            try:
                self.proc = subprocess.Popen(self.command, cwd=self.cwd, stdin=subprocess.PIPE,
                                             stdout=subprocess.PIPE, stderr=self._stderr, start_new_session=True)
            except OSError as exc:
                raise ProtocolError(f"cannot start {' '.join(self.command)!r}: {exc.strerror or exc}") from None
        return self.proc

    def kill(self) -> None:
        """Stop the process (if running) and close its pipes."""
        if self.proc is not None:
            if self.proc.poll() is None:
                try:
                    os.killpg(self.proc.pid, signal.SIGKILL)  # the program's own children too
                except OSError:
                    self.proc.kill()
                self.proc.wait()
            for pipe in (self.proc.stdin, self.proc.stdout):
                if pipe is not None:
                    try:
                        pipe.close()
                    except OSError:
                        pass
        self.proc = None

    def close(self) -> None:
        """Stop the process and release its stderr file (the object is not used again)."""
        self.kill()
        self._stderr.close()

    def last_words(self) -> str:
        """``; it said on stderr: '...'`` (its last stderr line), or ``""``."""
        line = last_stderr_line(self._stderr)
        return f"; it said on stderr: {line!r}" if line else ""

    def exit_text(self, proc: subprocess.Popen[bytes]) -> str:
        """How ``proc`` ended: ``exit status N`` or ``killed by SIGNAME`` (waits for it)."""
        code = proc.wait()
        return f"killed by {signal_name(-code)}" if code < 0 else f"exit status {code}"

    def _line(self, proc: subprocess.Popen[bytes], deadline: float) -> str | None:
        """The next line (without its newline); None when ``deadline`` passes first; ProtocolError on EOF."""
        assert proc.stdout is not None
        fd = proc.stdout.fileno()
        while True:
            nl = self._buf.find(b"\n")
            if nl >= 0:
                line = bytes(self._buf[:nl])
                del self._buf[: nl + 1]
                return line.decode("utf-8", "replace").rstrip("\r")
            ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                return None
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                text = self.exit_text(proc)
                self.kill()
                raise ProtocolError(f"the adapter process crashed ({text}){self.last_words()}")
            self._buf += chunk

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
            line = self._line(proc, time.monotonic() + timeout)
            if line is None:
                return None
            if not self._take_hello(line):
                self.kill()
                raise ProtocolError(f"it wrote {line[:200]!r} before any request; expected nothing, or one line "
                                    "'hello eulerlab-protocol 1 ...'")
            return self.hello

    def request(self, line: str, timeout: float) -> str:
        """Send one line, return the response line; ProtocolError on crash, hang or EOF. A ``hello``
        line before the response is taken as the program's handshake."""
        with self.lock:
            proc = self.start()
            assert proc.stdin is not None
            try:
                proc.stdin.write(line.encode() + b"\n")
                proc.stdin.flush()
            except (BrokenPipeError, OSError):
                text = self.exit_text(proc)
                self.kill()
                raise ProtocolError(f"the adapter process died ({text}){self.last_words()}") from None
            deadline = time.monotonic() + timeout
            while True:
                out = self._line(proc, deadline)
                if out is None:
                    self.kill()
                    raise ProtocolError(f"the adapter process did not answer within {timeout:.1f} s (hang)")
                if not self._take_hello(out):
                    return out


def parse_hello(line: str) -> dict[str, str]:
    """The ``key=value`` fields of a ``hello eulerlab-protocol VERSION key=value ...`` line.

    Raises:
        ProtocolError: not a hello line of a protocol version this eulerlab speaks.
    """
    toks = line.split()
    if len(toks) < 3 or toks[0] != "hello" or toks[1] != "eulerlab-protocol":
        raise ProtocolError(f"expected 'hello eulerlab-protocol {PROTOCOL_VERSION} key=value ...', got {line[:200]!r}")
    if toks[2] != str(PROTOCOL_VERSION):
        raise ProtocolError(f"the program speaks protocol version {toks[2]!r}; this eulerlab speaks "
                            f"{PROTOCOL_VERSION}")
    fields: dict[str, str] = {}
    for tok in toks[3:]:
        key, eq, value = tok.partition("=")
        if not eq or key not in HELLO_KEYS:
            raise ProtocolError(f"hello: unexpected field {tok!r}; expected key=value with a key among "
                                f"{', '.join(HELLO_KEYS)}")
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
        compose_only / decompose_only: the implementation offers only one direction.
        timeout: seconds per call, plus ``per_row`` seconds per row of the batch.
        batch: the most rows per request (0: no limit); larger batches are split.
        build_dir: where a built-in adapter is built (None: the command runs in ``cwd``).
        cwd: the working directory of an ``exec:`` program (None: eulerlab's).
    """

    name: str = ""
    language: str = ""
    argv: tuple[str, ...] = ()
    compose_only: bool = False
    decompose_only: bool = False
    timeout: float = 10.0
    per_row: float = 2e-4
    batch: int = 0
    build_dir: str | None = None
    cwd: str | None = None
    extra: dict[str, Any] = field(default_factory=dict, hash=False, compare=False)

    def _build(self) -> Path | None:
        if self.language == "exec":
            return Path(self.cwd) if self.cwd else None
        return Path(self.build_dir) if self.build_dir else cache_dir() / self.name

    def _process(self) -> AdapterProcess:
        build = self._build()
        argv = tuple(a.replace("{build}", str(build)) for a in self.argv)
        if self.language != "exec" and argv not in _PROCESSES and not (Path(argv[0]).exists() or shutil.which(argv[0])):
            raise ProtocolError(f"{self.name} is not built: run `eulerlab adapters build {self.name}`")
        if argv not in _PROCESSES:
            _PROCESSES[argv] = AdapterProcess(list(argv), cwd=build if build is not None and build.is_dir() else None)
        return _PROCESSES[argv]

    def _call(self, op: str, data: np.ndarray, width_in: int, width_out: int) -> np.ndarray:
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
        resp = self._process().request(line, self.timeout + self.per_row * n)
        values, refused = parse_response(resp, n, width_out)
        if any(refused):
            if n == 1:  # a refusal of the one row: the protocol's ValueError
                raise TargetValueError(f"{self.name} refused it: {refused[0]}")
            raise RowErrors(values, refused)  # the caller reshapes the (n, width) values
        return values

    def compose(self, angles: Any) -> Any:
        """(k,) or (n, k) radians -> (3, 3) or (n, 3, 3), computed by the library's process."""
        a = np.asarray(angles, dtype=float)
        k = len(self.convention)
        out = self._call("compose", a, k, 9)
        return out.reshape(*a.shape[:-1], 3, 3)

    def decompose(self, matrix: Any) -> Any:
        """(3, 3) or (n, 3, 3) -> (k,) or (n, k) radians, computed by the library's process."""
        m = np.asarray(matrix, dtype=float)
        k = len(self.convention)
        out = self._call("decompose", m, 9, k)
        return out.reshape(*m.shape[:-2], k)


def executable(command: str, seq: str | None, *, timeout: float = 10.0, startup_timeout: float = 10.0,
               ) -> ProcessAdapter:
    """The program ``command`` (split like a shell would, run in the current directory) as an
    implementation under test, after its first answers were checked.

    Without ``seq`` the program must declare its conventions in a ``hello`` line. Each direction
    it offers is asked once (``compose`` of small angles, ``decompose`` of the identity): an answer
    that is not ``ok 1`` with the right number of values is a usage error, not a finding. With
    ``seq`` nothing waits for a hello: a hello that arrives before the first answer counts.

    Raises:
        TargetError: the command is empty or does not start, the program dies or does not answer
            in the protocol, its hello is malformed or lacks ``seq``, or a first answer has the
            wrong width; each message names what was expected and what came back.
    """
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
        if not adapter.decompose_only:
            _first_answer(*(first or _ask(proc, "compose", adapter.convention, timeout)), 9)
        if not adapter.compose_only:
            _first_answer(*_ask(proc, "decompose", adapter.convention, timeout), k)
    except (ProtocolError, ValueError) as exc:
        proc.close()
        _PROCESSES.pop(argv, None)
        if isinstance(exc, TargetError):
            raise
        raise TargetError(f"{spec}: {exc}") from None
    return adapter


_PROBES = {"compose": [0.1, 0.2, 0.3], "decompose": np.eye(3).ravel().tolist()}


def _ask(proc: AdapterProcess, op: str, seq: str, timeout: float) -> tuple[str, str]:
    """(request, answer) of the first call of ``op``: a plain input, with time for a JIT to warm up."""
    values = _PROBES[op][: len(seq)] if op == "compose" else _PROBES[op]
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
    ops = tuple(hello.get("ops", "compose,decompose").split(","))
    if not ops or not set(ops) <= {"compose", "decompose"}:
        raise TargetError(f"{spec}: hello ops={hello.get('ops')!r}; expected compose, decompose or compose,decompose")
    degrees = _hello_int(spec, hello, "degrees", 0)
    if degrees not in (0, 1):
        raise TargetError(f"{spec}: hello degrees={degrees}; expected 0 (radians) or 1 (degrees)")
    return ProcessAdapter(convention=seq, conventions=declared or (seq,), name=spec, language="exec", argv=argv,
                          compose_only="decompose" not in ops, decompose_only="compose" not in ops,
                          timeout=timeout, batch=_hello_int(spec, hello, "batch", 0), degrees=bool(degrees),
                          extra={"hello": hello})


def _hello_int(spec: str, hello: dict[str, str], key: str, default: int) -> int:
    text = hello.get(key)
    if text is None:
        return default
    if not text.isdigit():
        raise TargetError(f"{spec}: hello {key}={text!r}; expected a non-negative whole number")
    return int(text)
