"""The compiled compose / decompose kernels (``kernels.c``), loaded with ctypes.

The library is built when eulerlab is installed (the project's ``CMakeLists.txt``, run by
scikit-build-core); it serves float64 batches of three-axis sequences (decompose) and of every sequence (compose). The
numpy kernels in :mod:`eulerlab._kernels` remain the reference and the fallback: they run when the
library is absent (no compiler at install time), stale (built from another ``kernels.c``; a
warning says so) or turned off. The two differ only in their elementary functions (arctangent,
sine, cosine: all within one ulp of the correctly rounded value), so compose agrees to 2 ulps of 1
and decompose to 2 ulps of pi.

``EULERLAB_KERNELS`` picks: ``auto`` (default: compiled when available), ``numpy`` (never the
compiled kernels), ``compiled`` (raise if they cannot be loaded).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import sys
import warnings
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .._kernels import canonical
from ..conventions import Convention

__all__ = ["KERNELS_ENV", "LIBRARY", "REBUILD", "SOURCE", "available", "compose", "decompose", "describe", "library",
           "open_library", "source_hash"]

KERNELS_ENV = "EULERLAB_KERNELS"
_CHOICES = ("auto", "numpy", "compiled")
_ABI = 1
_HERE = Path(__file__).resolve().parent
#: the C source (in a source tree and an sdist, absent from a wheel) and the library built from it
SOURCE = _HERE / "kernels.c"
LIBRARY = _HERE / ("libeulerlab_kernels.dll" if sys.platform == "win32" else "libeulerlab_kernels.so")
#: how to rebuild the library in a source tree (the wheel's build runs the same CMakeLists.txt)
REBUILD = "cmake -S . -B build/kernels && cmake --build build/kernels"
_LOCKS = {"third": 0, "first": 1, "split": 2}
_P = ctypes.c_void_p
_I32 = ctypes.c_int32
_I64 = ctypes.c_int64


def _choice() -> str:
    value = os.environ.get(KERNELS_ENV, "auto") or "auto"
    if value not in _CHOICES:
        raise ValueError(f"{KERNELS_ENV} must be one of {', '.join(_CHOICES)}, got {value!r}")
    return value


def source_hash(source: Path = SOURCE) -> str:
    """The first 16 hex digits of the source's sha256: CMakeLists.txt builds it into the library, and
    :func:`open_library` checks it on load."""
    return hashlib.sha256(source.read_bytes()).hexdigest()[:16]


def open_library(library: Path, source: Path) -> tuple[ctypes.CDLL | None, str]:
    """(the library with its signatures declared, or None; why), after checking that it has this
    module's ABI and, when ``source`` exists, was built from it."""
    if not library.exists():
        return None, f"no compiled kernels at {library} (built at install time when a C compiler is found)"
    try:
        lib = ctypes.CDLL(str(library))
    except OSError as exc:
        return None, f"could not load {library}: {exc}"
    lib.eulerlab_kernels_abi.restype = ctypes.c_int
    lib.eulerlab_kernels_source.restype = ctypes.c_char_p
    abi, built_from = lib.eulerlab_kernels_abi(), lib.eulerlab_kernels_source().decode()
    if abi != _ABI:
        return None, f"{library} has ABI {abi}, this eulerlab expects {_ABI}: reinstall eulerlab"
    if source.exists() and built_from != source_hash(source):
        return None, (f"{library} was built from another kernels.c (hash {built_from}, the source is "
                      f"{source_hash(source)}): rebuild with `{REBUILD}` in the source tree, or reinstall eulerlab")
    lib.eulerlab_decompose.argtypes = [_P, _I64, _P, _P, _I32, _I32, ctypes.c_double, _P, _P]
    lib.eulerlab_compose.argtypes = [_P, _I64, _I32, _P, _P, _I32, _P]
    lib.eulerlab_atan2.argtypes = [_P, _P, _P, _I64]
    lib.eulerlab_sincos.argtypes = [_P, _P, _P, _I64, _I32]
    for name in ("eulerlab_decompose", "eulerlab_compose", "eulerlab_atan2", "eulerlab_sincos"):
        getattr(lib, name).restype = None
    return lib, f"compiled kernels from {library}"


@lru_cache(maxsize=1)
def _load() -> tuple[ctypes.CDLL | None, str]:
    return open_library(LIBRARY, SOURCE)


def _library() -> ctypes.CDLL | None:
    choice = _choice()
    if choice == "numpy":
        return None
    lib, why = _load()
    if lib is None and choice == "compiled":
        raise RuntimeError(f"{KERNELS_ENV}=compiled, but {why}")
    if lib is None and "another kernels.c" in why:
        _warn_stale(why)
    return lib


@lru_cache(maxsize=1)
def _warn_stale(why: str) -> None:
    warnings.warn(f"eulerlab uses its numpy kernels: {why}", RuntimeWarning, stacklevel=5)


def available() -> bool:
    """True when compose / decompose of float64 batches will use the compiled kernels."""
    return _library() is not None


def describe() -> str:
    """Which kernels run, and why, in one line (for benchmarks and bug reports)."""
    if _choice() == "numpy":
        return f"numpy kernels ({KERNELS_ENV}=numpy)"
    lib, why = _load()
    return why if lib is not None else f"numpy kernels: {why}"


class _Tables(NamedTuple):
    """Addresses of the index tables of one convention, and the arrays that keep them alive."""

    arrays: tuple[np.ndarray, ...]
    entry: int
    sign: int
    source: int
    source_sign: int
    flags: int


@lru_cache(maxsize=64)
def _tables(conv: Convention) -> _Tables:
    """The signed permutation of :func:`eulerlab._kernels.canonical` as index tables: for decompose
    the input entry (and sign) of each canonical entry, for compose the canonical entry (and sign)
    of each output entry; and the flags word of kernels.c."""
    perm, signs, eps = canonical(conv)
    inv = [perm.index(r) for r in range(3)]
    pairs = [(p, q) for p in range(3) for q in range(3)]
    arrays = tuple(np.array(v, dtype=np.int32) for v in (
        [perm[p] * 3 + perm[q] for p, q in pairs], [signs[p] * signs[q] for p, q in pairs],
        [inv[r] * 3 + inv[c] for r, c in pairs], [signs[inv[r]] * signs[inv[c]] for r, c in pairs]))
    flags = int(conv.is_proper) | int(not conv.is_proper and eps < 0) << 1 | int(conv.intrinsic) << 2
    entry, sign, source, source_sign = (a.ctypes.data for a in arrays)
    return _Tables(arrays, entry, sign, source, source_sign, flags)


def library() -> ctypes.CDLL | None:
    """The library to call for this batch (None: use the numpy kernels), resolved once per call of
    compose / decompose and handed to every chunk."""
    return _library()


def decompose(lib: ctypes.CDLL, m: np.ndarray, conv: Convention, lock: str, screen_tol: float,
              out: np.ndarray, screened: np.ndarray) -> None:
    """C-contiguous float64 (n, 3, 3) ``m`` of a three-axis ``conv`` -> ``out`` (n, 3) angles and
    ``screened`` (n,) bool (rows certainly rotations within ``screen_tol``), both C-contiguous."""
    t = _tables(conv)
    lib.eulerlab_decompose(m.ctypes.data, m.shape[0], t.entry, t.sign, t.flags, _LOCKS[lock], float(screen_tol),
                           out.ctypes.data, screened.ctypes.data)


def compose(lib: ctypes.CDLL, angles: np.ndarray, conv: Convention, degrees: bool, out: np.ndarray) -> None:
    """C-contiguous float64 (n, conv.n_axes) ``angles`` -> ``out`` (n, 3, 3), C-contiguous."""
    t = _tables(conv)
    lib.eulerlab_compose(angles.ctypes.data, angles.shape[0], conv.n_axes, t.source, t.source_sign,
                         t.flags | int(degrees) << 3, out.ctypes.data)


def _required() -> ctypes.CDLL:
    lib = _library()
    if lib is None:
        raise RuntimeError("eulerlab's compiled kernels are not in use: check available() first")
    return lib


def atan2(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The compiled kernels' arctangent of float64 arrays (a test hook)."""
    y, x = (np.ascontiguousarray(v, dtype=np.float64) for v in np.broadcast_arrays(y, x))
    out = np.empty_like(y)
    _required().eulerlab_atan2(y.ctypes.data, x.ctypes.data, out.ctypes.data, y.size)
    return out


def sincos(x: np.ndarray, degrees: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The sin and cos that the compiled compose uses (radians: |x| <= 2^19 pi/2; beyond, compose
    itself calls libm; a test hook)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    s, c = np.empty_like(x), np.empty_like(x)
    _required().eulerlab_sincos(x.ctypes.data, s.ctypes.data, c.ctypes.data, x.size, int(degrees))
    return s, c
