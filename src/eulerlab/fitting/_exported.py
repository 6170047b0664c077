"""The iterative fit's jitted programs, kept on disk with ``jax.export`` so that a fresh process
runs them without tracing them again (nor importing optimistix, whose solver they hold).

jax's persistent compilation cache (``_backend.jax_compilation_cache``) spares XLA's compile but
not the Python tracing before it, which for an optimistix solve is most of a fresh process's first
call (with jax imported: 1.4 .. 1.6 s here before this module, 0.34 .. 0.49 s with it). Here the
traced program itself is serialised the first time, under ``<eulerlab cache>/jax-export/``, keyed
by the program's name and arguments, the input shapes, the versions of jax, jaxlib, optimistix and
eulerlab's own fitting sources; later processes deserialise it (~0.06 s) and jit the result, which
the persistent cache then compiles from disk.

The serialised programs are only ever read back by the same versions that wrote them, so custom
calls without jax's cross-version guarantee (the LAPACK ones lineax's QR uses on CPU) are allowed.
Anything that goes wrong (no ``flatbuffers``, an unreadable or stale file, a read-only cache) falls
back to the ordinary traced program. ``EULERLAB_NO_JAX_CACHE=1`` turns this off with the
compilation cache.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Callable, Sequence
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any

from .._backend import NO_JAX_CACHE_ENV, jax_compilation_cache
from .._cache import cache_root

__all__ = ["exported"]

#: the sources whose code ends up in the exported programs: a change to any of them is a new key
_SOURCES = ("fitting/_iterative.py", "fitting/_losses.py", "so3.py", "_kernels.py", "conventions.py")
_MEMORY: dict[str, Callable[..., Any]] = {}


@lru_cache(maxsize=1)
def _versions() -> str:
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for name in _SOURCES:
        digest.update((root / name).read_bytes())
    found = []
    for dist in ("jax", "jaxlib", "optimistix", "lineax", "equinox"):
        try:
            found.append(f"{dist}={metadata.version(dist)}")
        except metadata.PackageNotFoundError:
            found.append(f"{dist}=none")
    return ";".join(found) + ";" + digest.hexdigest()[:16]


def _path(name: str, shapes: Sequence[Any]) -> Path:
    key = f"{name}|{[(tuple(s.shape), str(s.dtype)) for s in shapes]}|{_versions()}"
    return cache_root() / "jax-export" / f"{hashlib.sha256(key.encode()).hexdigest()[:32]}.bin"


def exported(name: str, build: Callable[[], Any], shapes: Sequence[Any]) -> Callable[..., Any]:
    """The jitted program that ``build()`` returns (``name`` must say everything it depends on),
    for arguments of ``shapes`` (``jax.ShapeDtypeStruct``): read from the cache folder if it was
    exported there before, else traced, exported there and returned."""
    if os.environ.get(NO_JAX_CACHE_ENV, "") == "1":
        traced: Callable[..., Any] = build()
        return traced
    jax_compilation_cache()  # before the first jit: the deserialised program compiles from disk too
    path = _path(name, shapes)
    key = str(path)
    if key in _MEMORY:
        return _MEMORY[key]
    fn = _read(path)
    if fn is None:
        fn = build()
        _write(path, fn, shapes)
    _MEMORY[key] = fn
    return fn


def _read(path: Path) -> Callable[..., Any] | None:
    if not path.exists():
        return None
    try:
        import jax
        from jax import export

        program = export.deserialize(bytearray(path.read_bytes()))
    except Exception:  # no flatbuffers, a truncated file, another jax...: trace instead
        return None
    return jax.jit(program.call)


def _write(path: Path, fn: Any, shapes: Sequence[Any]) -> None:
    try:
        from jax import export

        targets = set(re.findall(r"custom_call @([A-Za-z0-9_.]+)", fn.lower(*shapes).as_text()))
        checks = [export.DisabledSafetyCheck.custom_call(t) for t in sorted(targets)]
        data = export.export(fn, disabled_checks=checks)(*shapes).serialize()
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except Exception:  # a read-only cache, no flatbuffers...: this process is served anyway
        return
