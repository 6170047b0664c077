"""Implementations in a shared library with a C ABI: ``eulerlab check lib:PATH.so``.

The library exports plain C functions; by default, one row per call, radians, row-major::

    void compose(const double *in, double *out);    /* k angles, in argument order -> 9 entries */
    void decompose(const double *in, double *out);  /* 9 entries -> k angles */

or, with ``batched=True`` (``--batched``), ``void SYMBOL(const double *in, double *out, size_t n)``
for ``n`` rows at once. A function refuses a row (bad input) by writing NaN into that row's outputs.

It is loaded with :mod:`ctypes` inside eulerlab's isolated worker process (``load_target``
does that for every ``lib:`` spec), so a segfault, an ``abort()`` or an endless loop is a
failure of the input that caused it, never of the run. Each call gets a fresh output buffer
filled with a marker value, with a guard zone behind it: a function that leaves an output entry
unwritten, or writes past its outputs, is caught on that row (a C bug the language does not).
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import convention
from ..errors import TargetError

__all__ = ["DEFAULT_SYMBOLS", "SharedLibrary", "load_library"]

#: the symbols looked up when none is named
DEFAULT_SYMBOLS = {"compose": "compose", "decompose": "decompose"}
#: a NaN with a payload no arithmetic produces ("eulrlab!" in the low bytes): an untouched entry
_MARKER = np.uint64(0x7FF4_7572_6C61_6221)
_GUARD = 16  # entries behind the outputs that must stay untouched


def _marked(count: int) -> np.ndarray:
    return np.full(count + _GUARD, _MARKER, dtype=np.uint64).view(np.float64)


def _unwritten(buf: np.ndarray) -> np.ndarray:
    return buf.view(np.uint64) == _MARKER


@dataclass(frozen=True, kw_only=True)
class SharedLibrary:
    """One convention of a C-ABI library (see the module docstring for the signatures).

    The engine hands it whole batches (``batched`` is True for every library): a one-row-per-call
    library is called in a loop here, each row writing into its own marked slot with a guard zone
    behind it, so an unwritten entry or an overrun is caught on the row that did it. A crash in the
    middle of a batch makes the worker retry the batch one row at a time, which names the row.

    Attributes:
        path: the shared library file.
        convention: the sequence its functions implement (``--seq``).
        symbols: ``{"compose": name or None, "decompose": name or None}``, the functions found.
        takes_n: the C functions take ``size_t n`` and n rows per call (``--batched``).
    """

    path: str
    convention: str
    symbols: dict[str, str | None] = field(default_factory=dict)
    takes_n: bool = False
    batched: bool = True
    _functions: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def compose_only(self) -> bool:
        """True when the library has no decompose."""
        return self._functions.get("decompose") is None

    @property
    def decompose_only(self) -> bool:
        """True when the library has no compose."""
        return self._functions.get("compose") is None

    def for_seq(self, seq: str) -> SharedLibrary:
        """The same functions declared for ``seq`` (the library cannot be asked which it implements)."""
        return replace(self, convention=convention(seq).seq)

    def _call(self, which: str, data: np.ndarray, width_in: int, width_out: int) -> np.ndarray:
        fn = self._functions.get(which)
        if fn is None:
            raise TargetError(f"{self.path} has no {which}")
        # a copy: `const double *` is a promise C does not enforce, and the input must survive
        rows = np.array(np.asarray(data, dtype=np.float64).reshape(-1, width_in), order="C")
        n = rows.shape[0]
        name = self.symbols[which]
        if self.takes_n:
            out = _marked(n * width_out)
            fn(rows.ctypes.data, out.ctypes.data, n)
            if _unwritten(out[n * width_out:]).sum() != _GUARD:
                raise RuntimeError(f"{name} wrote past its {n * width_out} output entries")
            values = out[: n * width_out].reshape(n, width_out)
        else:  # one slot of width_out entries plus a guard zone per row
            slot = width_out + _GUARD
            out = _marked(n * slot - _GUARD)
            src, dst = rows.ctypes.data, out.ctypes.data
            step_in, step_out = 8 * width_in, 8 * slot
            for i in range(n):
                fn(src + i * step_in, dst + i * step_out)
            slots = out.reshape(n, slot)
            overrun = _unwritten(slots[:, width_out:]).sum(axis=1) != _GUARD
            if overrun.any():
                row = int(np.argmax(overrun))
                raise RuntimeError(f"{name} wrote past its {width_out} output entries (on row {row})")
            values = slots[:, :width_out]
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


def load_library(path: str, seq: str | None, *, compose: str | None = None, decompose: str | None = None,
                 batched: bool = False) -> SharedLibrary:
    """Open ``path`` and look up its functions (``compose`` / ``decompose`` unless named).

    Raises:
        TargetError: no sequence, no such file, not a loadable library, a named symbol missing, or
            neither function found; each message names what was expected and what was found.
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
    named = {"compose": compose, "decompose": decompose}
    functions: dict[str, Any] = {}
    symbols: dict[str, str | None] = {}
    for which, name in named.items():
        symbol = name or DEFAULT_SYMBOLS[which]
        try:
            fn = getattr(lib, symbol)
        except AttributeError:
            if name is not None:
                raise TargetError(f"lib:{path} has no symbol {name!r} (--{which}); expected an exported C function "
                                  f"`void {name}(const double *in, double *out{', size_t n' if batched else ''})`"
                                  ) from None
            functions[which], symbols[which] = None, None
            continue
        fn.restype = None  # addresses as plain integers: no ctypes pointer object per row
        fn.argtypes = [ctypes.c_void_p] * 2 + ([ctypes.c_size_t] if batched else [])
        functions[which], symbols[which] = fn, symbol
    if not any(functions.values()):
        raise TargetError(f"lib:{path} exports neither {DEFAULT_SYMBOLS['compose']!r} nor "
                          f"{DEFAULT_SYMBOLS['decompose']!r}; name its functions with --compose SYMBOL / "
                          "--decompose SYMBOL")
    library = SharedLibrary(path=path, convention=seq, symbols=symbols, takes_n=batched, _functions=functions)
    _first_answer(library)
    return library


def _first_answer(library: SharedLibrary) -> None:
    """One call of each function on a plain input: an entry left unwritten or a write past the
    outputs here is a signature mismatch (a usage error), not a property failure."""
    k = len(library.convention)
    probes = {"compose": np.array([0.1, 0.2, 0.3][:k]), "decompose": np.eye(3)}
    for which, x in probes.items():
        if library.symbols.get(which) is None:
            continue
        try:
            getattr(library, which)(x)
        except RuntimeError as exc:
            width = 9 if which == "compose" else k
            raise TargetError(f"lib:{library.path}: the first call of {library.symbols[which]} did not match the "
                              f"signature: expected {width} output entries per row; {exc}") from None
