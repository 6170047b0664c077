"""Implementations in a shared library with a C ABI: ``eulerlab check lib:PATH.so``.

The library exports plain C functions; by default, one row per call, radians, row-major::

    void compose(const double *in, double *out);    /* k angles, in argument order -> 9 entries */
    void decompose(const double *in, double *out);  /* 9 entries -> k angles */

and, with a ``quaternion_layout`` (``--quaternion-layout wxyz|xyzw``: the order of the components)::

    void from_quaternion(const double *in, double *out);  /* 4 components -> k angles */
    void to_quaternion(const double *in, double *out);    /* k angles -> 4 components */

or, with ``batched=True`` (``--batched``), ``void SYMBOL(const double *in, double *out, size_t n)``
for ``n`` rows at once. A function refuses a row (bad input) by writing NaN into that row's outputs.

It is loaded with :mod:`ctypes` inside eulerlab's isolated worker process (``load_target``
does that for every ``lib:`` spec), so a segfault, an ``abort()`` or an endless loop is a
failure of the input that caused it, never of the run.

A function may write its outputs and nothing else. Every call gets an output area of its own,
filled with a marker value, in a mapping of its own (:class:`_GuardedArea`): a canary zone before
the outputs and one behind them fill the rest of its pages, and :data:`GUARD_BYTES` of
inaccessible (``PROT_NONE``) pages lie on either side. One-row-per-call functions are called on
such an area row after row (each answer is copied out and the area marked again before the next
row), batched functions on one area holding all ``n`` rows. So:

- an entry left unwritten is caught on its row ("left output entry 1 of row 0 unwritten");
- a write into a canary zone is caught after the call, with how far it went ("wrote past its 3
  output entries: 17 doubles past the end of its 3-double output"; "wrote before ...");
- a write farther out, up to :data:`GUARD_BYTES` either side, faults: the worker dies of SIGSEGV on
  that row, which the worker reports as a crash of the row (a crash in a batch is retried row by
  row, which names the row). Where the platform allows (Linux), the fault handler says on stderr
  first that the write hit a guard page and how far from the outputs, so the failure reads
  "killed by SIGSEGV; its last words: 'eulerlab: f faulted writing past the output buffer, 10000
  doubles past its 3-double output (a guard page)'".

Writes farther than :data:`GUARD_BYTES` from the outputs land in memory no guard can cover. The
input is copied into a guarded area of the same kind (a row at a time for one-row-per-call
functions), so neither the caller's array nor the next row's input can be changed by a function
that writes into its ``const`` input, and a read or write far past the input faults instead of
reading or corrupting the worker's memory.
"""

from __future__ import annotations

import ctypes
import mmap
import os
import platform
import sys
import threading
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import convention
from ..errors import TargetError
from ._contract import DIRECTIONS, QUATERNION_LAYOUTS

__all__ = ["DEFAULT_SYMBOLS", "GUARD_BYTES", "SharedLibrary", "load_library"]

#: the symbols looked up when none is named (the quaternion ones where a layout is given)
DEFAULT_SYMBOLS = {which: which for which in DIRECTIONS}
#: a NaN with a payload no arithmetic produces ("eulrlab!" in the low bytes): an untouched entry
_MARKER = np.uint64(0x7FF4_7572_6C61_6221)
_MARKER_BYTES = _MARKER.tobytes()
#: the least canary behind the outputs, in bytes (a write this close behind is named, not a fault)
_CANARY_BYTES = 1024
#: inaccessible bytes on either side of an output area: a write this far out faults
GUARD_BYTES = 4 << 20
_PAGE = mmap.PAGESIZE
_PROT_NONE = 0


def _libc() -> Any:
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.mprotect.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
        libc.mprotect.restype = ctypes.c_int
        return libc
    except (OSError, AttributeError):  # no mprotect (not POSIX): canaries only
        return None


_LIBC = _libc()


class _GuardedArea:
    """``count`` doubles (8 bytes each) in pages of their own, marked, with canaries and guard pages.

    Layout, low to high addresses: ``GUARD_BYTES`` inaccessible, the front canary (the rest of the
    first page, at least one double), the ``count`` doubles, the back canary (``_CANARY_BYTES``,
    ending on a page boundary), ``GUARD_BYTES`` inaccessible. ``address`` is that of the first
    double. Only the accessible pages are ever read or written through ``self.map``.
    """

    def __init__(self, count: int, *, back: int = _CANARY_BYTES):
        size = 8 * count
        self.count = count
        self.rw = -(-(size + back + 8) // _PAGE) * _PAGE  # accessible bytes: whole pages
        guard = GUARD_BYTES if _LIBC is not None else 0
        self.map = mmap.mmap(-1, guard + self.rw + guard)
        self._anchor: Any = ctypes.c_char.from_buffer(self.map)
        self.base = ctypes.addressof(self._anchor)
        self.lo = guard  # offsets into self.map of the accessible pages
        self.hi = guard + self.rw
        self.start = self.hi - back - size  # offset of the first double
        self.end = self.start + size
        self.address = self.base + self.start
        self.template = _MARKER_BYTES * (self.rw // 8)
        self.map[self.lo:self.hi] = self.template
        self.guarded = guard > 0 and all(
            _LIBC.mprotect(self.base + off, guard, _PROT_NONE) == 0 for off in (0, self.hi))

    def fill(self, data: bytes | memoryview) -> None:
        """Write ``data`` (exactly the area's bytes) into the outputs' place."""
        self.map[self.start:self.end] = data

    def mark(self) -> None:
        """Mark every accessible entry again (before the area is used for another call)."""
        self.map[self.lo:self.hi] = self.template

    def outputs(self) -> bytes:
        """The bytes of the ``count`` doubles as they are now."""
        return self.map[self.start:self.end]

    def stray(self) -> tuple[int, int]:
        """(doubles written before the outputs, doubles written past them): how far the farthest
        changed canary entry lies from the outputs, 0 where that canary is intact."""
        mm, t = self.map, self.template
        if mm[self.lo:self.start] == t[: self.start - self.lo] and mm[self.end:self.hi] == t[: self.hi - self.end]:
            return 0, 0  # both canaries intact (a byte comparison, not a scan of the outputs)
        words = np.frombuffer(mm[self.lo:self.hi], dtype=np.uint64)
        first, last = (self.start - self.lo) // 8, (self.end - self.lo) // 8
        changed = np.flatnonzero(words != _MARKER)
        before = changed[changed < first]
        after = changed[changed >= last]
        return (int(first - before[0]) if before.size else 0, int(after[-1] - last + 1) if after.size else 0)

    def region(self) -> tuple[int, int]:
        """The addresses of the whole mapping, guard pages included: [low, high)."""
        return self.base, self.base + len(self.map)

    def close(self) -> None:
        """Unmap the area (its addresses must not be used again)."""
        _FAULTS.forget(self)
        self._anchor = None  # releases the buffer export, so the map can close
        try:
            self.map.close()
        except BufferError:  # a view still exported: unmapped when collected
            pass


def _unwritten(values: np.ndarray) -> np.ndarray:
    marked: np.ndarray = values.view(np.uint64) == _MARKER
    return marked


class _FaultNotes:
    """Names the guard page a SIGSEGV hit, on stderr, before the worker dies of it (Linux only).

    A C-level handler (installed once, through ctypes ``sigaction``) looks the faulting address up
    among the areas in use; it writes one line such as ``eulerlab: compose faulted at 80000 bytes
    past the end of its 3-double output (a guard page)`` and puts the previous handler back, so the
    fault happens again on return and ends the process as before (or reaches faulthandler).
    """

    _SA_SIGINFO, _SA_ONSTACK = 0x4, 0x0800_0000

    def __init__(self) -> None:
        self.areas: dict[int, tuple[int, int, int, int, str, str, int]] = {}
        self.lock = threading.Lock()
        self.installed = False
        self.old: Any = None
        self.callback: Any = None

    def note(self, area: _GuardedArea, name: str, kind: str) -> None:
        """Name ``area`` for a fault in its guard pages: the function ``name`` and what the area is
        to it (``kind``: "output" or "input")."""
        lo, hi = area.region()
        with self.lock:
            self.areas[id(area)] = (lo, hi, area.address, area.address + 8 * area.count, name, kind, area.count)
        if not self.installed:
            self._install()

    def forget(self, area: _GuardedArea) -> None:
        """The area is unmapped: its addresses may be anyone's now."""
        with self.lock:
            self.areas.pop(id(area), None)

    def _install(self) -> None:
        self.installed = True  # one try, whatever its outcome
        if _LIBC is None or not sys.platform.startswith("linux") or \
                platform.machine() not in ("x86_64", "aarch64", "i686", "ppc64le", "s390x", "riscv64"):
            return  # the struct layout and flag values below are Linux's asm-generic ones

        class Sigaction(ctypes.Structure):
            _fields_ = [("handler", ctypes.c_void_p), ("mask", ctypes.c_ubyte * 128), ("flags", ctypes.c_int),
                        ("restorer", ctypes.c_void_p)]

        offset = 16 if ctypes.sizeof(ctypes.c_void_p) == 8 else 12  # si_addr in siginfo_t
        libc = _LIBC
        old = Sigaction()

        def on_fault(signum: int, info: int, context: int) -> None:
            libc.sigaction(signum, ctypes.byref(old), None)  # the next fault (on return) goes the old way
            address = ctypes.c_void_p.from_address(info + offset).value or 0
            for lo, hi, start, end, name, kind, count in list(self.areas.values()):
                if lo <= address < hi:
                    where, gap = ("past", address - end) if address >= end else ("before", start - address)
                    verb = "writing" if kind == "output" else "reading or writing"
                    doubles = gap // 8 + 1 if address >= end else -(-gap // 8)
                    os.write(2, f"\neulerlab: {name} faulted {verb} {where} the {kind} buffer, {doubles} doubles "
                                f"{where} its {count}-double {kind} (a guard page)\n".encode())
                    break

        self.callback = ctypes.CFUNCTYPE(None, ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)(on_fault)
        new = Sigaction()
        new.handler = ctypes.cast(self.callback, ctypes.c_void_p).value
        new.flags = self._SA_SIGINFO | self._SA_ONSTACK
        libc.sigaction.argtypes = [ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p]
        if libc.sigaction(11, ctypes.byref(new), ctypes.byref(old)) == 0:  # SIGSEGV
            self.old = old


_FAULTS = _FaultNotes()


@dataclass(frozen=True, kw_only=True)
class SharedLibrary:
    """One convention of a C-ABI library (see the module docstring for the signatures and guards).

    The engine hands it whole batches (``batched`` is True for every library): a one-row-per-call
    library is called in a loop here, every row on the same guarded output area (marked again
    before each row, its canaries checked after each), so an unwritten entry or a stray write is
    caught on the row that did it. A crash in the middle of a batch makes the worker retry the
    batch one row at a time, which names the row.

    Attributes:
        path: the shared library file.
        convention: the sequence its functions implement (``--seq``).
        symbols: the symbol of each function found (``{"compose": name or None, ...}``).
        takes_n: the C functions take ``size_t n`` and n rows per call (``--batched``).
        quaternion_layout: the quaternion functions' component order, None without them.
    """

    path: str
    convention: str
    symbols: dict[str, str | None] = field(default_factory=dict)
    takes_n: bool = False
    quaternion_layout: str | None = None
    batched: bool = True
    _functions: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)
    #: guarded areas kept between calls, by (role, doubles): mapping and protecting fresh pages for
    #: every call cost more than the call (measured 2.6 ms per 20,000-row area, page faults included)
    _areas: dict[tuple[str, int], _GuardedArea] = field(default_factory=dict, repr=False, compare=False)

    def _area(self, role: str, count: int) -> _GuardedArea:
        """A guarded area of ``count`` doubles for ``role`` ("input", "output"), marked; taken out
        of the cache while in use (a concurrent call makes its own)."""
        area = self._areas.pop((role, count), None)
        if area is None:
            for key in [k for k in self._areas if k[0] == role]:  # one size per role is kept
                self._areas.pop(key).close()
            return _GuardedArea(count)
        if role == "output":  # an input area is overwritten whole; its canaries are not read
            area.mark()
        return area

    def _keep(self, role: str, area: _GuardedArea) -> None:
        old = self._areas.pop((role, area.count), None)
        if old is not None:
            old.close()
        self._areas[(role, area.count)] = area

    @property
    def target_functions(self) -> tuple[str, ...]:
        """The functions the library exports (the others are methods here, but not offered)."""
        return tuple(w for w in DIRECTIONS if self._functions.get(w) is not None)

    def for_seq(self, seq: str) -> SharedLibrary:
        """The same functions declared for ``seq`` (the library cannot be asked which it implements)."""
        return replace(self, convention=convention(seq).seq)

    def _call(self, which: str, data: np.ndarray, width_in: int, width_out: int) -> np.ndarray:
        """(n, width_out) outputs of ``which`` on the (n, width_in) rows of ``data``.

        Raises:
            RuntimeError: the function wrote outside its outputs, or left an entry unwritten.
        """
        fn = self._functions.get(which)
        if fn is None:
            raise TargetError(f"{self.path} has no {which}")
        rows = np.ascontiguousarray(np.asarray(data, dtype=np.float64).reshape(-1, width_in))
        n = rows.shape[0]
        name = str(self.symbols[which])
        data_bytes = memoryview(rows.data).cast("B")  # no copy: rows is C-contiguous
        # the input is a copy too: `const double *` is a promise C does not enforce, and the input
        # (the caller's, and the next row's) must survive
        source = self._area("input", n * width_in if self.takes_n else width_in)
        out = self._area("output", n * width_out if self.takes_n else width_out)
        kept = False
        try:
            _FAULTS.note(source, name, "input")
            _FAULTS.note(out, name, "output")
            if self.takes_n:
                source.fill(data_bytes)
                fn(source.address, out.address, n)
                _check_canaries(out, name, n * width_out, None)
                answers = out.outputs()
            else:
                collected = bytearray()
                src, dst, step = source.address, out.address, 8 * width_in
                # the per-row work inlined (slices of the maps, no method calls): ~1 us a row
                inp, i0, i1, view = source.map, source.start, source.end, memoryview(data_bytes)
                mm, lo, s0, s1, hi = out.map, out.lo, out.start, out.end, out.hi
                front, back, blank = out.template[: s0 - lo], out.template[: hi - s1], out.template[: s1 - s0]
                for i in range(n):
                    inp[i0:i1] = view[i * step:(i + 1) * step]
                    fn(src, dst)
                    if mm[lo:s0] != front or mm[s1:hi] != back:
                        _check_canaries(out, name, width_out, i if n > 1 else None)
                    collected += mm[s0:s1]
                    mm[s0:s1] = blank
                answers = bytes(collected)
            kept = True
        finally:
            if kept:  # a call that wrote outside its output leaves areas not to be trusted again
                self._keep("input", source)
                self._keep("output", out)
            else:
                source.close()
                out.close()
        values = np.frombuffer(answers, dtype=np.float64).reshape(n, width_out)
        missing = _unwritten(values)
        if missing.any():
            row, col = (int(v) for v in np.argwhere(missing)[0])
            raise RuntimeError(f"{name} left output entry {col} of row {row} unwritten "
                               f"(it must write all {width_out}; NaN refuses a row)")
        return np.array(values)

    def compose(self, angles: Any) -> np.ndarray:
        """(k,) or (n, k) radians -> (3, 3) or (n, 3, 3), computed by the library."""
        a = np.asarray(angles, dtype=np.float64)
        k = len(self.convention)
        return self._call("compose", a, k, 9).reshape(*a.shape[:-1], 3, 3)

    def decompose(self, matrix: Any) -> np.ndarray:
        """(3, 3) or (n, 3, 3) -> (k,) or (n, k) radians, computed by the library."""
        m = np.asarray(matrix, dtype=np.float64)
        return self._call("decompose", m, 9, len(self.convention)).reshape(*m.shape[:-2], len(self.convention))

    def from_quaternion(self, quaternion: Any) -> np.ndarray:
        """(4,) or (n, 4) in ``quaternion_layout`` -> (k,) or (n, k) radians, computed by the library."""
        q = np.asarray(quaternion, dtype=np.float64)
        k = len(self.convention)
        return self._call("from_quaternion", q, 4, k).reshape(*q.shape[:-1], k)

    def to_quaternion(self, angles: Any) -> np.ndarray:
        """(k,) or (n, k) radians -> (4,) or (n, 4) in ``quaternion_layout``, computed by the library."""
        a = np.asarray(angles, dtype=np.float64)
        return self._call("to_quaternion", a, len(self.convention), 4).reshape(*a.shape[:-1], 4)


def _check_canaries(area: _GuardedArea, name: str, entries: int, row: int | None) -> None:
    """RuntimeError naming how far ``name`` wrote outside its ``entries`` outputs (on ``row`` of a
    one-row-per-call batch, where given); nothing when both canaries are intact."""
    before, past = area.stray()
    on = f" (on row {row})" if row is not None else ""
    if past:
        raise RuntimeError(f"{name} wrote past its {entries} output entries: {past} double{'s' * (past > 1)} past the "
                           f"end of its {entries}-double output{on}")
    if before:
        raise RuntimeError(f"{name} wrote before its {entries} output entries: {before} double{'s' * (before > 1)} "
                           f"before the start of its {entries}-double output{on}")


def load_library(path: str, seq: str | None, *, compose: str | None = None, decompose: str | None = None,
                 from_quaternion: str | None = None, to_quaternion: str | None = None,
                 quaternion_layout: str | None = None, batched: bool = False) -> SharedLibrary:
    """Open ``path`` and look up its functions (``compose`` / ``decompose`` unless named; with a
    ``quaternion_layout``, ``from_quaternion`` / ``to_quaternion`` unless named too).

    Raises:
        TargetError: no sequence, no such file, not a loadable library, a named symbol missing, a
            quaternion symbol named without a layout or a layout that is not ``"wxyz"`` / ``"xyzw"``,
            or no function found; each message names what was expected and what was found.
    """
    if seq is None:
        raise TargetError(f"lib:{path}: a shared library cannot declare its convention; pass --seq (e.g. --seq ZYX)")
    try:
        seq = convention(seq).seq
    except ValueError as exc:
        raise TargetError(str(exc)) from None
    file = Path(path)
    if not file.is_file():
        raise TargetError(f"lib:{path}: no such file; expected a shared library (.so) built with a C ABI")
    try:
        lib = ctypes.CDLL(str(file.resolve()))
    except OSError as exc:
        raise TargetError(f"lib:{path}: cannot be loaded as a shared library ({exc})") from None
    named = {"compose": compose, "decompose": decompose, "from_quaternion": from_quaternion,
             "to_quaternion": to_quaternion}
    if quaternion_layout is None and (from_quaternion or to_quaternion):
        raise TargetError(f"lib:{path}: a quaternion function needs the order of its components: pass "
                          f"--quaternion-layout {' or '.join(QUATERNION_LAYOUTS)}")
    if quaternion_layout is not None and quaternion_layout not in QUATERNION_LAYOUTS:
        raise TargetError(f"lib:{path}: --quaternion-layout {quaternion_layout!r}; expected one of "
                          f"{', '.join(QUATERNION_LAYOUTS)}")
    functions: dict[str, Any] = {}
    symbols: dict[str, str | None] = {}
    for which, name in named.items():
        if "quaternion" in which and quaternion_layout is None:
            continue
        symbol = name or DEFAULT_SYMBOLS[which]
        try:
            fn = getattr(lib, symbol)
        except AttributeError:
            if name is not None:
                option = which.replace("_", "-")
                raise TargetError(f"lib:{path} has no symbol {name!r} (--{option}); expected an exported C function "
                                  f"`void {name}(const double *in, double *out{', size_t n' if batched else ''})`"
                                  ) from None
            functions[which], symbols[which] = None, None
            continue
        fn.restype = None  # addresses as plain integers: no ctypes pointer object per row
        fn.argtypes = [ctypes.c_void_p] * 2 + ([ctypes.c_size_t] if batched else [])
        functions[which], symbols[which] = fn, symbol
    if not any(functions.values()):
        quaternions = " (nor from_quaternion, to_quaternion)" if quaternion_layout else ""
        raise TargetError(f"lib:{path} exports neither {DEFAULT_SYMBOLS['compose']!r} nor "
                          f"{DEFAULT_SYMBOLS['decompose']!r}{quaternions}; name its functions with --compose SYMBOL / "
                          "--decompose SYMBOL (--from-quaternion / --to-quaternion SYMBOL with --quaternion-layout)")
    layout = quaternion_layout if any(functions.get(w) for w in ("from_quaternion", "to_quaternion")) else None
    library = SharedLibrary(path=path, convention=seq, symbols=symbols, takes_n=batched, quaternion_layout=layout,
                            _functions=functions)
    _first_answer(library)
    return library


def _first_answer(library: SharedLibrary) -> None:
    """One call of each function on a plain input: an entry left unwritten or a write past the
    outputs here is a signature mismatch (a usage error), not a property failure."""
    k = len(library.convention)
    angles = np.array([0.1, 0.2, 0.3][:k])
    probes = {"compose": angles, "decompose": np.eye(3), "from_quaternion": np.array([0.5, 0.5, 0.5, 0.5]),
              "to_quaternion": angles}
    widths = {"compose": 9, "decompose": k, "from_quaternion": k, "to_quaternion": 4}
    for which, x in probes.items():
        if library.symbols.get(which) is None:
            continue
        try:
            getattr(library, which)(x)
        except RuntimeError as exc:
            width = widths[which]
            raise TargetError(f"lib:{library.path}: the first call of {library.symbols[which]} did not match the "
                              f"signature: expected {width} output entries per row; {exc}") from None
