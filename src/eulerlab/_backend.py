"""Array plumbing shared by the public functions: numpy vs jax dispatch, dtypes, chunked loops."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache
from typing import Any

import numpy as np

from ._cache import cache_root

#: set to "1" to keep eulerlab from turning on jax's persistent compilation cache
NO_JAX_CACHE_ENV = "EULERLAB_NO_JAX_CACHE"

#: Rows per chunk on the numpy path: big enough to amortise numpy's per-call overhead and the
#: GIL hand-offs between worker threads, small enough that a chunk's temporaries stay in cache
#: (measured on the 2-core CI machine: 4096 .. 65536 rows, best at 32768 for both directions).
CHUNK = 32768


def is_jax(x: object) -> bool:
    """True for jax arrays and tracers (without importing jax when the caller has not)."""
    jax = sys.modules.get("jax")
    return jax is not None and isinstance(x, jax.Array)


def is_tracer(x: object) -> bool:
    """True for abstract jax values (inside jit/vmap/grad), whose contents cannot be inspected."""
    jax = sys.modules.get("jax")
    return jax is not None and isinstance(x, jax.core.Tracer)


def as_float_array(x: object, name: str, tail: tuple[int, ...]) -> np.ndarray:
    """``x`` as a floating numpy array of shape (..., *tail), never copying needlessly.

    Integers and booleans become float64, float16 becomes float32, float32/float64 stay as they
    are. Raises ValueError naming ``name``, the bad shape or dtype, and what was expected.
    """
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as exc:  # ragged lists and the like
        raise ValueError(f"{name} must be an array of shape (..., {_fmt(tail)}), got {x!r}: {exc}") from None
    if arr.dtype.kind in "iub":
        arr = arr.astype(np.float64)
    elif arr.dtype == np.float16:
        arr = arr.astype(np.float32)
    elif arr.dtype.kind != "f" or arr.dtype.itemsize > 8:
        raise ValueError(
            f"{name} must hold real floating-point numbers (float32 or float64), got dtype {arr.dtype}"
        )
    check_tail(arr.shape, name, tail)
    return arr


def check_tail(shape: Sequence[int], name: str, tail: tuple[int, ...]) -> None:
    """Raise ValueError unless ``shape`` ends with ``tail``."""
    if tuple(shape[len(shape) - len(tail) :]) != tail or len(shape) < len(tail):
        raise ValueError(f"{name} must have shape (..., {_fmt(tail)}), got shape {tuple(shape)}")


def _fmt(tail: tuple[int, ...]) -> str:
    return ", ".join(str(t) for t in tail)


def entry_major(m: np.ndarray) -> np.ndarray:
    """A copy of (n, 3, 3) ``m`` stored entry-major, viewed as (n, 3, 3): ``m[:, i, j]`` is then
    contiguous, which makes the elementwise kernels ~1.5x faster than on strided views."""
    n = m.shape[0]
    return np.moveaxis(np.ascontiguousarray(m.reshape(n, 9).T).reshape(3, 3, n), -1, 0)


@lru_cache(maxsize=1)
def _pool() -> ThreadPoolExecutor | None:
    n = num_threads()
    return ThreadPoolExecutor(n, thread_name_prefix="eulerlab") if n > 1 else None


def num_threads() -> int:
    """Worker threads for large numpy batches: ``EULERLAB_NUM_THREADS``, else the core count (<= 8)."""
    env = os.environ.get("EULERLAB_NUM_THREADS")
    if env:
        try:
            n = int(env)
        except ValueError:
            raise ValueError(f"EULERLAB_NUM_THREADS must be a positive integer, got {env!r}") from None
        if n < 1:
            raise ValueError(f"EULERLAB_NUM_THREADS must be a positive integer, got {env!r}")
        return n
    return max(1, min(8, os.cpu_count() or 1))


def chunked(fn: Callable[[slice], None], n_rows: int, threads: bool = True) -> None:
    """Call ``fn(rows)`` for consecutive slices of ``CHUNK`` rows, on the thread pool if useful.

    numpy releases the GIL inside its loops, so two chunks really run at once. ``fn`` must only
    write to its own slice of the output.
    """
    slices = [slice(s, min(s + CHUNK, n_rows)) for s in range(0, n_rows, CHUNK)]
    pool = _pool() if threads and len(slices) > 1 else None
    if pool is None:
        for sl in slices:
            fn(sl)
    else:
        for _ in pool.map(fn, slices):
            pass


@lru_cache(maxsize=1)
def jax_compilation_cache() -> str | None:
    """Point jax's persistent compilation cache at ``<eulerlab cache>/jax`` (once per process,
    before eulerlab's first jit), so that a fresh process loads eulerlab's compiled solvers from
    disk instead of compiling them again. Returns the folder in use, or None.

    Leaves jax alone when the user has configured the cache themselves (``jax_compilation_cache_dir``
    set, e.g. by ``JAX_COMPILATION_CACHE_DIR``, or ``jax_enable_compilation_cache`` off), or when
    ``EULERLAB_NO_JAX_CACHE=1``. When it does set the folder it also lowers jax's minimum compile
    time for an entry to 0 s (eulerlab's solvers compile in well under jax's default 1 s); both
    settings are global to jax, so the user's own programs are then cached there too. jax's x64
    mode is not touched (eulerlab scopes it per call). Programs compiled before the first call are
    not cached (checked with jax 0.10: the cache is still taken up after earlier compilations).
    """
    if os.environ.get(NO_JAX_CACHE_ENV, "") == "1":
        return None
    import jax

    settings: Any = jax.config  # its options are dynamic attributes (not in jax's type stubs)
    if not settings.jax_enable_compilation_cache or settings.jax_compilation_cache_dir:
        return None
    folder = cache_root() / "jax"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:  # a read-only home: compile every time, as without the cache
        return None
    jax.config.update("jax_compilation_cache_dir", str(folder))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    return str(folder)
