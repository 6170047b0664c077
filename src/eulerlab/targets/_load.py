"""The implementation under test: loading it, and calling it safely on batches.

An implementation is any module or object with ``compose(angles)``, ``decompose(matrix)``,
``from_quaternion(q)`` and/or ``to_quaternion(angles)`` (at least one), a ``convention`` (sequence
string), ``quaternion_layout`` (``"wxyz"`` or ``"xyzw"``: required with a quaternion function) and
optional ``degrees`` (bool, default False), ``batched`` (bool, default False) and ``ranges``
(per-angle ``(lo, hi)`` in radians, overriding the canonical box). Scalar implementations get (k,)
angles / (3, 3) matrices / (4,) quaternions one at a time; batched ones get (n, k) / (n, 3, 3) /
(n, 4) arrays. A failure on one row never loses the rest of the batch. The engine speaks
quaternions as (x, y, z, w), as eulerlab's core does: :meth:`Target.from_quaternion` and
:meth:`Target.to_quaternion` reorder them for the target's layout (exactly: a permutation).
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import sys
import time
import warnings
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..conventions import Convention, convention
from ..errors import MissingLibrary, RowErrors, TargetError
from ._contract import DIRECTIONS, QUATERNION_LAYOUTS, Composer, Decomposer
from ._exec import ProcessAdapter, check_timeout, executable
from ._library import load_library
from ._names import adapter_names, is_adapter, load_adapter, out_of_process
from ._rows import describe, numeric, run_rows
from ._supervisor import Terminated
from ._worker import Worker

__all__ = ["EXEC_PREFIX", "LIBRARY_PREFIX", "CallResult", "RowErrors", "Target", "TargetError", "describe_target",
           "load_target"]

#: spec prefixes of a C-ABI shared library and of a program speaking the line protocol
LIBRARY_PREFIX, EXEC_PREFIX = "lib:", "exec:"


@dataclass
class CallResult:
    """Outputs of one batch call: ``values`` (NaN rows where the call failed) and, per row, the
    exception text or None."""

    values: np.ndarray
    errors: list[str | None]
    seconds: float

    @property
    def all_ran(self) -> bool:
        """True where no row raised (the common case: the scan is in C, not a Python loop per row)."""
        return self.errors.count(None) == len(self.errors)

    @property
    def failed(self) -> np.ndarray:
        """(n,) True where the call raised."""
        if self.all_ran:
            return np.zeros(len(self.errors), dtype=bool)
        return np.array([e is not None for e in self.errors], dtype=bool)


#: (x, y, z, w) -> the layout's order, and back
_TO_LAYOUT = {"xyzw": [0, 1, 2, 3], "wxyz": [3, 0, 1, 2]}
_FROM_LAYOUT = {"xyzw": [0, 1, 2, 3], "wxyz": [1, 2, 3, 0]}


class _RemoteFunction:
    """One of the functions of an isolated target, callable as the original (raw)."""

    def __init__(self, worker: Worker, which: str, seq: str):
        self.worker, self.which, self.seq = worker, which, seq

    def __call__(self, arg: Any) -> np.ndarray:
        return self.worker.raw(self.which, self.seq, arg)

    def __repr__(self) -> str:
        return f"<{self.which} of {self.worker.spec!r} in its worker process>"


@dataclass(kw_only=True)
class Target:
    """A loaded implementation under test.

    Attributes:
        name: how the user named it (the spec), used in reports and reproduction snippets.
        conv: the convention it declares (or that ``--seq`` imposed).
        compose_fn / decompose_fn / from_quaternion_fn / to_quaternion_fn: the callables, or None
            when missing (those properties skip). For an isolated target they forward to its worker
            process.
        quaternion_layout: ``"wxyz"`` or ``"xyzw"`` with a quaternion function, else None.
        degrees: angles in degrees.
        batched: takes whole arrays.
        ranges: declared output ranges (radians) or None for the canonical box.
        seq_fixed: the sequence was imposed (``--seq``).
        offered: the conventions a multi-convention adapter offers (None: just ``conv``).
        worker: the worker process an isolated target runs in (None: in this process).
        obj: the implementation object itself (in-process targets only).
        load_options: the keyword arguments of :func:`load_target` beyond the spec and the
            sequence that loading it again takes (a ``lib:`` target's symbols), for reproductions.
    """

    name: str
    conv: Convention
    compose_fn: Callable[..., object] | None  # called with what each property sends (arrays, or bad input)
    decompose_fn: Callable[..., object] | None
    from_quaternion_fn: Callable[..., object] | None = None
    to_quaternion_fn: Callable[..., object] | None = None
    quaternion_layout: str | None = None
    degrees: bool = False
    batched: bool = False
    ranges: tuple[tuple[float, float], ...] | None = None
    seq_fixed: bool = False
    offered: tuple[str, ...] | None = None
    notes: list[str] = field(default_factory=list)
    worker: Worker | None = None
    obj: object = None
    load_options: dict[str, object] = field(default_factory=dict)

    @property
    def seq(self) -> str:
        """The convention's sequence string."""
        return self.conv.seq

    def function(self, which: str) -> Callable[..., object] | None:
        """The callable of ``which`` (one of :data:`~eulerlab.targets.DIRECTIONS`), None when missing."""
        if which not in DIRECTIONS:
            raise ValueError(f"unknown function {which!r}; expected one of {', '.join(DIRECTIONS)}")
        fn: Callable[..., object] | None = getattr(self, f"{which}_fn")
        return fn

    @property
    def offers_matrices(self) -> bool:
        """True when it has compose or decompose (the matrix properties apply)."""
        return self.compose_fn is not None or self.decompose_fn is not None

    @property
    def offers_quaternions(self) -> bool:
        """True when it has from_quaternion or to_quaternion (the quaternion properties apply)."""
        return self.from_quaternion_fn is not None or self.to_quaternion_fn is not None

    @property
    def deaths(self) -> int:
        """How often the process the implementation runs in died (crashed, hung, wrote garbage)
        and was started again: its worker's or its adapter program's; 0 in this process."""
        if self.worker is not None:
            return self.worker.deaths
        return self.obj.deaths() if isinstance(self.obj, ProcessAdapter) else 0

    @property
    def isolated(self) -> bool:
        """True when the implementation runs in a worker process."""
        return self.worker is not None

    def load_expression(self) -> str:
        """The Python call that loads this target again: ``load_target('spec', seq='ZYX', ...)``."""
        options = "".join(f", {k}={v!r}" for k, v in self.load_options.items())
        return f"load_target({self.name!r}, seq={self.seq!r}{options})"

    def close(self) -> None:
        """Stop the process the implementation runs in (its worker, or its program), with every
        process it started; the targets made from this one (:meth:`for_seq`) share it. A target in
        this process has none. A target that is not closed is stopped when it can no longer be
        reached, and at exit.

        Examples:
            >>> from eulerlab.properties import load_target
            >>> with load_target("scipy", "ZYX") as target:   # its worker stops at the end of the block
            ...     target.isolated
            True
        """
        if self.worker is not None:
            self.worker.close()
        elif isinstance(self.obj, ProcessAdapter):
            self.obj.close()

    def __enter__(self) -> Target:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def for_seq(self, seq: str) -> Target:
        """The same implementation declared for another sequence (for multi-convention adapters)."""
        if self.worker is not None and self.offered is not None:
            return _from_info(self.worker.describe(seq), self.name, self.worker)
        for_seq = getattr(self.obj, "for_seq", None)
        if self.worker is None and for_seq is not None:
            return _from_object(for_seq(seq), self.name, seq)
        conv = convention(seq)

        def fn(which: str) -> Callable[..., Any] | None:
            return self._function(which, conv.seq)

        return Target(name=self.name, conv=conv, compose_fn=fn("compose"), decompose_fn=fn("decompose"),
                      from_quaternion_fn=fn("from_quaternion"), to_quaternion_fn=fn("to_quaternion"),
                      quaternion_layout=self.quaternion_layout, degrees=self.degrees, batched=self.batched,
                      ranges=self.ranges, seq_fixed=True, offered=self.offered, notes=list(self.notes),
                      worker=self.worker, obj=self.obj, load_options=dict(self.load_options))

    def _function(self, which: str, seq: str) -> Callable[..., Any] | None:
        fn = self.function(which)
        if fn is None or self.worker is None:
            return fn
        return _RemoteFunction(self.worker, which, seq)

    # -- calls -----------------------------------------------------------------------------

    def call(self, which: str, inputs: np.ndarray) -> CallResult:
        """``which`` (one of :data:`~eulerlab.targets.DIRECTIONS`) on a batch, as the methods below."""
        if which not in DIRECTIONS:
            raise ValueError(f"unknown function {which!r}; expected one of {', '.join(DIRECTIONS)}")
        method: Callable[[np.ndarray], CallResult] = getattr(self, which)
        return method(inputs)

    def compose(self, angles: np.ndarray) -> CallResult:
        """(n, k) radians -> (n, 3, 3) via the implementation (degrees converted for it)."""
        return self._call("compose", angles, (3, 3), _same)

    def decompose(self, matrices: np.ndarray) -> CallResult:
        """(n, 3, 3) -> (n, k) radians via the implementation."""
        return self._call("decompose", matrices, (self.conv.n_axes,), np.radians if self.degrees else _same)

    def from_quaternion(self, quaternions: np.ndarray) -> CallResult:
        """(n, 4) quaternions as (x, y, z, w) -> (n, k) radians via the implementation (given them in
        its layout)."""
        return self._call("from_quaternion", quaternions, (self.conv.n_axes,), np.radians if self.degrees else _same)

    def to_quaternion(self, angles: np.ndarray) -> CallResult:
        """(n, k) radians -> (n, 4) quaternions as (x, y, z, w) via the implementation (its answers
        reordered from its layout)."""
        order = _FROM_LAYOUT[self._layout("to_quaternion")]
        return self._call("to_quaternion", angles, (4,), lambda out: np.take(out, order, axis=-1))

    def as_given(self, which: str, inputs: ArrayLike) -> np.ndarray:
        """The engine's inputs of ``which`` (radians, quaternions as (x, y, z, w)) as the function
        takes them: in degrees for a ``degrees`` target, in its ``quaternion_layout``."""
        x: np.ndarray = np.asarray(inputs, dtype=float)
        if which in ("compose", "to_quaternion") and self.degrees:
            x = np.degrees(x)
        elif which == "from_quaternion":
            x = self.in_layout(x)
        return x

    def from_given(self, which: str, inputs: ArrayLike) -> np.ndarray:
        """The inverse of :meth:`as_given`: inputs as the function takes them, in the engine's form."""
        x: np.ndarray = np.asarray(inputs, dtype=float)
        if which in ("compose", "to_quaternion") and self.degrees:
            x = np.radians(x)
        elif which == "from_quaternion":
            x = np.take(x, _FROM_LAYOUT[self._layout(which)], axis=-1)
        return x

    def in_layout(self, quaternions: ArrayLike) -> np.ndarray:
        """(..., 4) quaternions as (x, y, z, w) in the target's ``quaternion_layout`` (for reports:
        what its functions read and write)."""
        out: np.ndarray = np.take(np.asarray(quaternions, dtype=float), _TO_LAYOUT[self._layout("in_layout")], axis=-1)
        return out

    def _layout(self, which: str) -> str:
        if self.quaternion_layout is None:  # _from_object refuses such a target: one built by hand
            raise TargetError(f"{self.name} has {which} but no quaternion_layout; expected one of "
                              f"{', '.join(QUATERNION_LAYOUTS)}")
        return self.quaternion_layout

    def _call(self, which: str, inputs: np.ndarray, tail: tuple[int, ...],
              post: Callable[[np.ndarray], np.ndarray]) -> CallResult:
        fn = self.function(which)
        if fn is None:
            raise TargetError(f"{self.name} has no {which}")
        t0 = time.perf_counter()
        inputs = self.as_given(which, inputs)
        if self.worker is not None:
            values, errors = self.worker.call(which, self.seq, inputs, tail)
        else:
            values = np.full((inputs.shape[0], *tail), np.nan)
            errors = [None] * inputs.shape[0]

            def on_error(i: int, text: str, exc: BaseException) -> None:
                errors[i] = text

            scope = self.obj.calls() if isinstance(self.obj, ProcessAdapter) else contextlib.nullcontext()
            with _quiet(), scope:
                run_rows(fn, inputs, tail, batched=self.batched, values=values, on_error=on_error,
                         catch=(Exception, SystemExit))
        with np.errstate(all="ignore"):
            values = post(values)
        return CallResult(values, errors, time.perf_counter() - t0)

    def call_raw(self, which: str, arg: object) -> np.ndarray:
        """Call ``which`` on ``arg`` exactly as given (for robustness properties): the
        answer as a numeric array in its own dtype. The implementation's exceptions propagate
        (isolated: its ValueError as ValueError, others as TargetFailure, a crash or hang as
        ProtocolError); an answer that is not numbers raises ValueError saying what came back."""
        fn = self.function(which)
        if fn is None:
            raise TargetError(f"{self.name} has no {which}")
        if self.worker is not None:
            return self.worker.raw(which, self.seq, arg)
        with _quiet():
            try:
                out = fn(arg)
            except Terminated:  # eulerlab's SIGTERM
                raise
            except SystemExit as exc:  # the target's, not ours: a finding
                raise RuntimeError(f"the implementation called sys.exit({exc.code!r})") from None
        return numeric(out, cast=False)


def _same(out: np.ndarray) -> np.ndarray:
    return out


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """The implementation's own warnings and floating-point warnings are not the report's."""
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        yield


def describe_target(target: Target) -> dict[str, Any]:
    """What a worker reports about the target it loaded (plain data)."""
    return {"seq": target.seq, **{which: target.function(which) is not None for which in DIRECTIONS},
            "quaternion_layout": target.quaternion_layout, "degrees": target.degrees, "batched": target.batched,
            "ranges": target.ranges, "seq_fixed": target.seq_fixed, "offered": target.offered}


def _from_info(info: dict[str, Any], name: str, worker: Worker) -> Target:
    seq = info["seq"]

    def remote(which: str) -> _RemoteFunction | None:
        return _RemoteFunction(worker, which, seq) if info[which] else None

    return Target(name=name, conv=convention(seq), compose_fn=remote("compose"), decompose_fn=remote("decompose"),
                  from_quaternion_fn=remote("from_quaternion"), to_quaternion_fn=remote("to_quaternion"),
                  quaternion_layout=info["quaternion_layout"], degrees=info["degrees"], batched=info["batched"],
                  ranges=info["ranges"], seq_fixed=info["seq_fixed"], offered=info["offered"], worker=worker)


def _from_object(obj: Any, name: str, seq: str | None) -> Target:
    if seq is not None and callable(getattr(obj, "for_seq", None)):
        try:
            obj = obj.for_seq(seq)  # a multi-convention adapter: its object for that sequence
        except ValueError as exc:
            raise TargetError(str(exc)) from None
    offered_fns = getattr(obj, "target_functions", DIRECTIONS)  # an object whose methods outnumber its functions
    found = {which: fn for which in DIRECTIONS if which in offered_fns and callable(fn := getattr(obj, which, None))}
    if not found:
        raise TargetError(f"{name!r} has none of compose(angles), decompose(matrix), from_quaternion(q) and "
                          "to_quaternion(angles); expected an Euler implementation exposing at least one of "
                          "them and `convention`")
    layout = getattr(obj, "quaternion_layout", None)
    if ("from_quaternion" in found or "to_quaternion" in found) and layout not in QUATERNION_LAYOUTS:
        raise TargetError(f"{name!r} has {' and '.join(w for w in found if 'quaternion' in w)} but "
                          f"quaternion_layout = {layout!r}; expected one of {', '.join(map(repr, QUATERNION_LAYOUTS))} "
                          "(the order of the components it reads and writes)")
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
    offered = getattr(obj, "conventions", None)
    if getattr(obj, "decompose_only", False):
        found.pop("compose", None)
    if getattr(obj, "compose_only", False):
        found.pop("decompose", None)
    return Target(
        name=name, conv=conv, compose_fn=found.get("compose"), decompose_fn=found.get("decompose"),
        from_quaternion_fn=found.get("from_quaternion"), to_quaternion_fn=found.get("to_quaternion"),
        quaternion_layout=layout if "from_quaternion" in found or "to_quaternion" in found else None,
        degrees=bool(getattr(obj, "degrees", False)), batched=bool(getattr(obj, "batched", False)),
        ranges=ranges, seq_fixed=seq is not None, obj=obj,
        offered=tuple(str(c) for c in offered) if offered and callable(getattr(obj, "for_seq", None)) else None,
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
        raise TargetError(f"importing {str(path)!r} failed: {describe(exc)}") from None


def load_target(spec: str | Composer | Decomposer, seq: str | None = None, *, isolate: bool = True,
                timeout: float = 5.0, compose: str | None = None, decompose: str | None = None,
                from_quaternion: str | None = None, to_quaternion: str | None = None,
                quaternion_layout: str | None = None, batched: bool = False) -> Target:
    """Load an implementation from a file path (``impl.py``), ``module:attr``, a module name, a
    built-in adapter name (``eulerlab``, ``scipy``; see :mod:`eulerlab.adapters`), a C-ABI shared
    library (``lib:PATH.so``, see :mod:`eulerlab.targets._library`), any program that speaks
    the line protocol (``exec:COMMAND ARGS``, see ``docs/PROTOCOL.md``), or an object.

    A target named by a string is imported and run in a worker process of its own (see
    :mod:`eulerlab.targets._worker`) unless ``isolate`` is False; ``timeout`` is then the
    seconds one call may take before it counts as a hang (plus 1 ms per row of a batch), and
    ``math.inf`` means no limit. An object is called in this process. The adapters for other
    languages and ``exec:`` programs are isolated already (each runs in its own process).

    Args:
        compose: for ``lib:``, the symbol of the compose function (default ``compose``).
        decompose: for ``lib:``, the symbol of the decompose function (default ``decompose``).
        from_quaternion: for ``lib:``, the symbol of the quaternion -> angles function (default
            ``from_quaternion``, looked up where ``quaternion_layout`` is given).
        to_quaternion: for ``lib:``, the symbol of the angles -> quaternion function (default
            ``to_quaternion``, likewise).
        quaternion_layout: for ``lib:``, the quaternion functions' component order, ``"wxyz"``
            or ``"xyzw"`` (a Python target declares its own).
        batched: for ``lib:``, the functions take ``size_t n`` rows per call.

    Returns:
        A :class:`~eulerlab.properties.Target` (``compose`` / ``decompose`` over whole batches,
        ``seq``, ``batched``, ``degrees``, ``ranges``).

    Raises:
        ValueError: ``timeout`` is zero, negative, NaN or not a number.
        TargetError: naming the spec and what was expected.

    Examples:
        >>> from eulerlab.properties import load_target
        >>> target = load_target("scipy", "ZYX")     # an adapter; a file, module:attr, lib:, exec: likewise
        >>> target.seq, target.batched
        ('ZYX', True)
    """
    timeout = check_timeout("timeout", timeout)
    if not isinstance(spec, str):
        return _from_object(spec, getattr(spec, "__name__", repr(spec)), seq)
    library: dict[str, Any] = {"compose": compose, "decompose": decompose, "from_quaternion": from_quaternion,
                               "to_quaternion": to_quaternion, "quaternion_layout": quaternion_layout,
                               "batched": batched}
    if not spec.startswith(LIBRARY_PREFIX) and any(library.values()):
        raise TargetError(f"--compose, --decompose, --from-quaternion, --to-quaternion, --quaternion-layout and "
                          f"--batched name a shared library's functions; {spec!r} is not a {LIBRARY_PREFIX}PATH target")
    if spec.startswith(EXEC_PREFIX):
        return _from_object(executable(spec[len(EXEC_PREFIX):], seq, timeout=max(timeout, 1.0)), spec, None)
    if isolate and not out_of_process(spec):
        worker = Worker(spec, seq, timeout=timeout, library=library)
        target = _from_info(worker.info, spec, worker)
        target.load_options = {k: v for k, v in library.items() if v}
        return target
    if spec.startswith(LIBRARY_PREFIX):
        target = _from_object(load_library(spec[len(LIBRARY_PREFIX):], seq, **library), spec, None)
        target.load_options = {k: v for k, v in library.items() if v}
        return target

    if is_adapter(spec):
        try:
            adapter = load_adapter(spec)
        except MissingLibrary as exc:
            raise TargetError(str(exc)) from None
        return _from_object(adapter, spec, seq)
    module_part, _, attr = spec.partition(":")
    path = Path(module_part)
    if module_part.endswith(".py") or path.exists():
        if not path.is_file():
            raise TargetError(f"no such file: {module_part!r}; expected a Python file, module:attr, "
                              f"or an adapter name ({', '.join(adapter_names())})")
        module = _import_file(path)
    else:
        try:
            module = importlib.import_module(module_part)
        except ImportError as exc:
            raise TargetError(
                f"unknown target {spec!r}: not a file, not an importable module ({exc}), and not an "
                f"adapter name ({', '.join(adapter_names())})"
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
