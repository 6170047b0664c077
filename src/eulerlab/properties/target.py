"""The implementation under test: loading it, and calling it safely on batches.

An implementation is any module or object with ``compose(angles)`` and/or ``decompose(matrix)``,
a ``convention`` (sequence string) and optional ``degrees`` (bool, default False), ``batched``
(bool, default False) and ``ranges`` (per-angle ``(lo, hi)`` in radians, overriding the canonical
box). Scalar implementations get (k,) angles / (3, 3) matrices one at a time; batched ones get
(n, k) / (n, 3, 3) arrays. A failure on one row never loses the rest of the batch.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import sys
import time
import traceback
import warnings
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import Convention, convention

__all__ = ["CallResult", "RowErrors", "Target", "TargetError", "load_target"]


class RowErrors(Exception):
    """Raised by a batched implementation that failed on some rows only: carries the values of
    the others (NaN where failed) and one message or None per row, so nothing is re-run."""

    def __init__(self, values: Any, errors: list[str | None]):
        super().__init__(f"{sum(e is not None for e in errors)} of {len(errors)} rows failed")
        self.values = values
        self.errors = errors


class TargetError(ValueError):
    """The target cannot be loaded or does not look like an Euler implementation (exit status 2)."""


@dataclass
class CallResult:
    """Outputs of one batch call: ``values`` (NaN rows where the call failed) and, per row, the
    exception text or None."""

    values: np.ndarray
    errors: list[str | None]
    seconds: float

    @property
    def failed(self) -> np.ndarray:
        """(n,) True where the call raised."""
        return np.array([e is not None for e in self.errors], dtype=bool)


@dataclass
class Target:
    """A loaded implementation under test.

    Attributes:
        name: how the user named it (the spec), used in reports and reproduction snippets.
        conv: the convention it declares (or that ``--seq`` imposed).
        compose_fn / decompose_fn: the callables, or None when missing (those properties skip).
        degrees: angles in degrees.
        batched: takes whole arrays.
        ranges: declared output ranges (radians) or None for the canonical box.
    """

    name: str
    conv: Convention
    compose_fn: Callable[..., Any] | None
    decompose_fn: Callable[..., Any] | None
    degrees: bool = False
    batched: bool = False
    ranges: tuple[tuple[float, float], ...] | None = None
    seq_fixed: bool = False
    notes: list[str] = field(default_factory=list)
    obj: Any = None

    @property
    def seq(self) -> str:
        """The convention's sequence string."""
        return self.conv.seq

    def for_seq(self, seq: str) -> Target:
        """The same implementation declared for another sequence (for multi-convention adapters)."""
        if getattr(self.obj, "for_seq", None) is not None:
            return _from_object(self.obj.for_seq(seq), self.name, seq)
        return Target(self.name, convention(seq), self.compose_fn, self.decompose_fn, self.degrees,
                      self.batched, self.ranges, True, list(self.notes), self.obj)

    # -- calls -----------------------------------------------------------------------------

    def compose(self, angles: np.ndarray) -> CallResult:
        """(n, k) radians -> (n, 3, 3) via the implementation (degrees converted for it)."""
        if self.compose_fn is None:
            raise TargetError(f"{self.name} has no compose")
        arg = np.degrees(angles) if self.degrees else angles
        return self._call(self.compose_fn, arg, (3, 3), lambda out: out)

    def decompose(self, matrices: np.ndarray) -> CallResult:
        """(n, 3, 3) -> (n, k) radians via the implementation."""
        if self.decompose_fn is None:
            raise TargetError(f"{self.name} has no decompose")
        conv = np.radians if self.degrees else (lambda out: out)
        return self._call(self.decompose_fn, matrices, (self.conv.n_axes,), conv)

    def _call(self, fn: Callable[..., Any], inputs: np.ndarray, tail: tuple[int, ...],
              post: Callable[[np.ndarray], np.ndarray]) -> CallResult:
        with _quiet():
            return self._call_rows(fn, inputs, tail, post)

    def _call_rows(self, fn: Callable[..., Any], inputs: np.ndarray, tail: tuple[int, ...],
                   post: Callable[[np.ndarray], np.ndarray]) -> CallResult:
        n = inputs.shape[0]
        values = np.full((n, *tail), np.nan)
        errors: list[str | None] = [None] * n
        t0 = time.perf_counter()
        if self.batched and n:
            try:
                out = np.asarray(fn(inputs.copy()), dtype=float)
                if out.shape != (n, *tail):
                    raise ValueError(f"returned shape {out.shape}, expected {(n, *tail)}")
                return CallResult(post(out), errors, time.perf_counter() - t0)
            except RowErrors as partial:
                out = np.asarray(partial.values, dtype=float).reshape(n, *tail)
                return CallResult(post(out), list(partial.errors), time.perf_counter() - t0)
            except Exception:  # noqa: BLE001 - isolate the bad rows one by one below
                pass
        for i in range(n):
            try:
                arg = inputs[i : i + 1].copy() if self.batched else inputs[i].copy()
                out = np.asarray(fn(arg), dtype=float).reshape(tail)
                values[i] = post(out)
            except Exception as exc:  # noqa: BLE001 - any exception is a finding
                errors[i] = _describe(exc)
        return CallResult(values, errors, time.perf_counter() - t0)

    def call_raw(self, which: str, arg: Any) -> Any:
        """Call compose/decompose on ``arg`` exactly as given (for robustness properties)."""
        fn = self.compose_fn if which == "compose" else self.decompose_fn
        if fn is None:
            raise TargetError(f"{self.name} has no {which}")
        with _quiet():
            return fn(arg)


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """The implementation's own warnings and floating-point warnings are not the report's."""
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        yield


def _describe(exc: BaseException) -> str:
    frame = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    where = f" ({Path(frame.filename).name}:{frame.lineno})" if frame else ""
    return f"{type(exc).__name__}: {exc}{where}"


def _from_object(obj: Any, name: str, seq: str | None) -> Target:
    if seq is not None and callable(getattr(obj, "for_seq", None)):
        try:
            obj = obj.for_seq(seq)  # a multi-convention adapter: its object for that sequence
        except ValueError as exc:
            raise TargetError(str(exc)) from None
    compose_fn = getattr(obj, "compose", None)
    decompose_fn = getattr(obj, "decompose", None)
    if not callable(compose_fn) and not callable(decompose_fn):
        raise TargetError(f"{name!r} has neither compose(angles) nor decompose(matrix); expected an "
                          "Euler implementation exposing at least one of them and `convention`")
    declared = getattr(obj, "convention", None)
    if seq is None and declared is None:
        raise TargetError(f"{name!r} declares no `convention` (a sequence string such as 'ZYX'); pass --seq")
    try:
        conv = convention(seq if seq is not None else str(declared))
    except ValueError as exc:
        raise TargetError(str(exc)) from None
    ranges = getattr(obj, "ranges", None)
    if ranges is not None:
        ranges = tuple((float(lo), float(hi)) for lo, hi in ranges)
        if len(ranges) != conv.n_axes:
            raise TargetError(f"{name!r} declares {len(ranges)} ranges for {conv.n_axes} angles")
    return Target(
        name=name, conv=conv,
        compose_fn=compose_fn if callable(compose_fn) else None,
        decompose_fn=decompose_fn if callable(decompose_fn) and not getattr(obj, "compose_only", False) else None,
        degrees=bool(getattr(obj, "degrees", False)), batched=bool(getattr(obj, "batched", False)),
        ranges=ranges, seq_fixed=seq is not None, obj=obj,
    )


def _import_file(path: Path) -> Any:
    """Import a Python file; a file inside a package (``__init__.py`` beside it) is imported as
    that package's module, so its relative imports work."""
    path = path.resolve()
    parts = [path.stem]
    root = path.parent
    while (root / "__init__.py").exists():
        parts.insert(0, root.name)
        root = root.parent
    try:
        if len(parts) > 1:
            if str(root) not in sys.path:
                sys.path.insert(0, str(root))
            return importlib.import_module(".".join(parts))
        module_name = f"eulerlab_target_{zlib.crc32(str(path).encode()):08x}"
        loader_spec = importlib.util.spec_from_file_location(module_name, path)
        if loader_spec is None or loader_spec.loader is None:
            raise TargetError(f"cannot import {str(path)!r}")
        module = importlib.util.module_from_spec(loader_spec)
        sys.modules[module_name] = module
        loader_spec.loader.exec_module(module)
        return module
    except TargetError:
        raise
    except Exception as exc:  # noqa: BLE001 - report the user's import error as a usage error
        raise TargetError(f"importing {str(path)!r} failed: {_describe(exc)}") from None


def load_target(spec: str | Any, seq: str | None = None) -> Target:
    """Load an implementation from a file path (``impl.py``), ``module:attr``, a module name, a
    built-in adapter name (``eulerlab``, ``scipy``; see :mod:`eulerlab.adapters`), or an object.

    Raises:
        TargetError: naming the spec and what was expected.
    """
    if not isinstance(spec, str):
        return _from_object(spec, getattr(spec, "__name__", repr(spec)), seq)
    from .. import adapters

    if spec in adapters.names():
        try:
            adapter = adapters.load(spec)
        except adapters.MissingLibrary as exc:
            raise TargetError(str(exc)) from None
        return _from_object(adapter, spec, seq)
    module_part, _, attr = spec.partition(":")
    path = Path(module_part)
    if module_part.endswith(".py") or path.exists():
        if not path.is_file():
            raise TargetError(f"no such file: {module_part!r}; expected a Python file, module:attr, "
                              f"or an adapter name ({', '.join(adapters.names())})")
        module = _import_file(path)
    else:
        try:
            module = importlib.import_module(module_part)
        except ImportError as exc:
            raise TargetError(
                f"unknown target {spec!r}: not a file, not an importable module ({exc}), and not an "
                f"adapter name ({', '.join(adapters.names())})"
            ) from None
    obj = module
    if attr:
        try:
            for part in attr.split("."):
                obj = getattr(obj, part)
        except AttributeError:
            raise TargetError(f"{module_part!r} has no attribute {attr!r}") from None
    return _from_object(obj, spec, seq)


def declared_ranges(target: Target) -> tuple[tuple[float, float], ...]:
    """The ranges the target's outputs must lie in (declared, else canonical)."""
    return target.ranges if target.ranges is not None else target.conv.ranges
