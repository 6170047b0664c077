"""Adapters for libraries in other languages: a small line protocol over a subprocess.

The protocol (one request line in, one response line out, numbers as shortest round-trip
decimals, ``NaN`` / ``Infinity`` / ``-Infinity`` for non-finite values)::

    compose <seq> <n> a11 a12 a13 a21 ...        n rows of k angles (k = len(seq))
    decompose <seq> <n> r11 r12 ... r33 ...      n rows of 9 entries, row-major
    -> ok <n> <row> <row> ...                    each row: its values, or one token "!message"
                                                 (the library raised on that row; no spaces)

The adapter process is isolated: a crash, a hang (timeout), a panic or garbage on stdout becomes
an exception of that call, which the engine turns into a per-row failure of the property with the
input that caused it (it retries the batch row by row), and the run goes on with a fresh process.
"""

from __future__ import annotations

import atexit
import math
import os
import selectors
import shutil
import subprocess
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ProtocolError, RowErrors
from ._base import BatchedAdapter

__all__ = ["AdapterProcess", "ProcessAdapter", "ProtocolError", "cache_dir", "format_number", "format_numbers",
           "parse_response"]


def cache_dir() -> Path:
    """Where native adapters are built: ``EULERLAB_CACHE`` or ``~/.cache/eulerlab``."""
    return Path(os.environ.get("EULERLAB_CACHE", Path.home() / ".cache" / "eulerlab")) / "adapters"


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
    """Values (n, width) and per-row error texts from one response line."""
    toks = line.split()
    if len(toks) < 2 or toks[0] != "ok" or toks[1] != str(n):
        raise ProtocolError(f"expected 'ok {n} ...', got {line[:200]!r}")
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
    except (IndexError, ValueError) as exc:
        raise ProtocolError(f"malformed response ({exc}): {line[:200]!r}") from None
    if pos != len(toks):
        raise ProtocolError(f"{len(toks) - pos} extra tokens in the response: {line[:200]!r}")
    return values, errors


class AdapterProcess:
    """One running adapter process, restarted after a crash or a timeout."""

    def __init__(self, command: list[str], cwd: Path | None = None):
        self.command = command
        self.cwd = cwd
        self.proc: subprocess.Popen[str] | None = None
        self.lock = threading.Lock()

    def _start(self) -> subprocess.Popen[str]:
        if self.proc is None or self.proc.poll() is not None:
            self.proc = subprocess.Popen(self.command, cwd=self.cwd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                         stderr=subprocess.DEVNULL, text=True, bufsize=1)
        return self.proc

    def kill(self) -> None:
        """Stop the process (if running) and close its pipes."""
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
            for pipe in (self.proc.stdin, self.proc.stdout):
                if pipe is not None:
                    try:
                        pipe.close()
                    except OSError:
                        pass
        self.proc = None

    def request(self, line: str, timeout: float) -> str:
        """Send one line, return the response line; ProtocolError on crash, hang or EOF."""
        with self.lock:
            proc = self._start()
            assert proc.stdin is not None and proc.stdout is not None
            try:
                proc.stdin.write(line + "\n")
                proc.stdin.flush()
            except (BrokenPipeError, OSError):
                code = proc.poll()
                self.kill()
                raise ProtocolError(f"the adapter process died (exit status {code})") from None
            sel = selectors.DefaultSelector()
            sel.register(proc.stdout, selectors.EVENT_READ)
            ready = sel.select(timeout)
            sel.close()
            if not ready:
                self.kill()
                raise ProtocolError(f"the adapter process did not answer within {timeout:.1f} s (hang)")
            out = proc.stdout.readline()
            if not out:
                code = proc.wait()
                self.kill()
                raise ProtocolError(f"the adapter process crashed (exit status {code})")
            return out


_PROCESSES: dict[tuple[str, ...], AdapterProcess] = {}


@atexit.register
def _stop_all() -> None:
    for p in _PROCESSES.values():
        p.kill()


@dataclass(frozen=True)
class ProcessAdapter(BatchedAdapter):
    """A library in another language behind the line protocol.

    Attributes:
        name: adapter name (``three``, ``glam``, ...).
        language: ``javascript``, ``rust``, ``c++`` or ``java``.
        argv: the command that runs the built adapter, relative to its build directory
            (``{build}`` is replaced by that directory).
        compose_only / decompose_only: the library offers only one direction.
        timeout: seconds per call, plus ``per_row`` seconds per row of the batch.
    """

    name: str = ""
    language: str = ""
    argv: tuple[str, ...] = ()
    compose_only: bool = False
    timeout: float = 10.0
    per_row: float = 2e-4
    build_dir: str | None = None
    extra: dict[str, Any] = field(default_factory=dict, hash=False, compare=False)

    def _build(self) -> Path:
        return Path(self.build_dir) if self.build_dir else cache_dir() / self.name

    def _process(self) -> AdapterProcess:
        build = self._build()
        argv = tuple(a.replace("{build}", str(build)) for a in self.argv)
        if argv[0] not in _PROCESSES and not (Path(argv[0]).exists() or shutil.which(argv[0])):
            raise ProtocolError(f"{self.name} is not built: run `eulerlab adapters build {self.name}`")
        if argv not in _PROCESSES:
            _PROCESSES[argv] = AdapterProcess(list(argv), cwd=build if build.is_dir() else None)
        return _PROCESSES[argv]

    def _call(self, op: str, data: np.ndarray, width_in: int, width_out: int) -> np.ndarray:
        rows = data.reshape(-1, width_in)
        n = rows.shape[0]
        line = f"{op} {self.convention} {n} " + format_numbers(rows)
        resp = self._process().request(line, self.timeout + self.per_row * n)
        values, errors = parse_response(resp, n, width_out)
        if any(errors):
            if n == 1:
                raise ProtocolError(f"{self.name} raised: {errors[0]}")
            raise RowErrors(values, errors)  # the caller reshapes the (n, width) values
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
