"""Checks of the public functions' arguments, one per kind of argument, shared by every module.

Each check returns the value in the form the caller computes with, or raises a ValueError that
names the argument, shows the bad value (its repr, or shape and dtype for an array), says what is
allowed and, where there is one, the way out. All checks cost O(1) Python work per call: arrays
are judged by dtype and shape, never scanned.
"""

from __future__ import annotations

import functools
import math
import operator
import reprlib
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import numpy as np

from . import _backend
from ._typing import NumericArray

__all__ = [
    "nan_in_nan_out",
    "callables",
    "choice",
    "count",
    "flag",
    "noise",
    "positive_values",
    "real_array",
    "real_array_xp",
    "real_scalar",
    "seed",
    "show",
    "tolerance",
]

F = TypeVar("F", bound=Callable[..., Any])


def nan_in_nan_out(fn: F) -> F:
    """Run ``fn`` with numpy's "invalid value" and "overflow" warnings off: for elementwise
    functions whose documented answer to NaN or inf input is NaN (inf - inf, sin(inf)), where
    the warning would only be noise. Costs one context manager per call, nothing per row."""

    @functools.wraps(fn)
    def quiet(*args: Any, **kwargs: Any) -> Any:
        with np.errstate(invalid="ignore", over="ignore"):
            return fn(*args, **kwargs)

    return quiet  # type: ignore[return-value]


_repr = reprlib.Repr()
_repr.maxstring = 60
_repr.maxother = 60
_repr.maxlist = 6
_repr.maxtuple = 6


def show(value: Any) -> str:
    """A short description of ``value`` for an error message: the repr of a scalar (shortened),
    the shape and dtype of an array."""
    if isinstance(value, np.ndarray) and value.ndim > 0 or _backend.is_jax(value):
        return f"an array of shape {tuple(value.shape)} and dtype {value.dtype}"
    return _repr.repr(value)


def _real_dtype_error(name: str, value: object, dtype: Any) -> ValueError:
    is_array = isinstance(value, np.ndarray) and value.ndim > 0 or _backend.is_jax(value)
    kind = np.dtype(dtype).kind if not _backend.is_jax(value) else ("c" if "complex" in str(dtype) else "?")
    hint = {
        "c": " (take .real if the imaginary part is rounding noise)",
        "O": " (convert with np.asarray(x, dtype=float) if it holds numbers)",
        "U": " (parse the text into numbers first)",
        "S": " (parse the text into numbers first)",
    }.get(kind, "")
    return ValueError(
        f"{name} must hold real numbers (float32 or float64; ints and bools are converted), got "
        f"{show(value)}{'' if is_array else f' of dtype {dtype}'}{hint}"
    )


def real_array(
    name: str, value: object, tail: tuple[int, ...] = (), *, ndim: Sequence[int] | None = None
) -> np.ndarray:
    """``value`` as a real floating numpy array of shape (..., *tail) (see
    :func:`eulerlab._backend.as_float_array`: float32/float64 kept, ints and bools -> float64).

    ``ndim``: the allowed numbers of dimensions (e.g. (2, 3) for "(3, 3) or (n, 3, 3)"), None: any.
    Raises ValueError for complex, object, string, float128 and ragged input and for a wrong shape.
    """
    if isinstance(value, np.ndarray):
        arr = value
    else:
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError) as exc:  # ragged lists and the like
            raise ValueError(f"{name} must be an array of real numbers, got {show(value)}: {exc}") from None
    kind = arr.dtype.kind
    if kind not in "iubf" or (kind == "f" and arr.dtype.itemsize > 8):
        raise _real_dtype_error(name, value, arr.dtype)
    if ndim is not None and (arr.ndim not in ndim or tuple(arr.shape[arr.ndim - len(tail):]) != tail):
        shapes = " or ".join(str(tuple(["n"] * (d - len(tail)) + list(tail))).replace("'", "") for d in ndim)
        way_out = ""
        if arr.ndim > max(ndim) > len(tail) and tuple(arr.shape[arr.ndim - len(tail):]) == tail:
            way_out = f"; reshape it to (-1, {', '.join(str(t) for t in tail)}) to treat it as one batch"
        raise ValueError(f"{name} must have shape {shapes}, got shape {arr.shape}{way_out}")
    out = _backend.as_float_array(arr, name, tail)
    return out


def real_array_xp(name: str, value: object, tail: tuple[int, ...] = ()) -> tuple[Any, NumericArray]:
    """(array module, array): numpy input through :func:`real_array`; jax input (also under
    jit/vmap/grad: only its static dtype and shape are looked at) with ints and bools cast to
    jax's default float, complex rejected."""
    if not _backend.is_jax(value):
        return np, real_array(name, value, tail)
    import jax.numpy as jnp

    x: Any = value
    if jnp.issubdtype(x.dtype, jnp.complexfloating):
        raise _real_dtype_error(name, value, x.dtype)
    if not jnp.issubdtype(x.dtype, jnp.floating):
        x = x.astype(jnp.result_type(float))
    _backend.check_tail(x.shape, name, tail)
    return jnp, x


def _is_real_number(value: object) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool | np.bool_)


def real_scalar(name: str, value: object, *, finite: bool = True) -> float:
    """``value`` (int, float, numpy real scalar, 0-d real array; not bool) as a float; with
    ``finite``, NaN and inf are rejected."""
    v: Any = value
    if isinstance(v, np.ndarray) and v.ndim == 0 and v.dtype.kind in "iuf":
        v = v[()]
    elif _backend.is_jax(v) and not _backend.is_tracer(v) and v.ndim == 0 and "complex" not in str(v.dtype) \
            and "bool" not in str(v.dtype):
        v = float(v)
    if not _is_real_number(v):
        raise ValueError(f"{name} must be a real number, got {show(value)}")
    out = float(v)
    if finite and not math.isfinite(out):
        raise ValueError(f"{name} must be a finite real number, got {show(value)}")
    return out


def tolerance(name: str, value: object, *, zero: bool = True, inf: bool = False) -> float:
    """A tolerance: a real number >= 0 (> 0 unless ``zero``), finite unless ``inf``; as a float."""
    bound = ">= 0" if zero else "> 0"
    kind = "" if inf else "finite "
    try:
        v = real_scalar(name, value, finite=False)
    except ValueError:
        raise ValueError(f"{name} must be a {kind}real number {bound}, got {show(value)}") from None
    if math.isnan(v) or v < 0 or (v == 0 and not zero) or (math.isinf(v) and not inf):
        raise ValueError(f"{name} must be a {kind}real number {bound}, got {show(value)}")
    return v


def count(name: str, value: object, *, minimum: int = 1, what: str = "") -> int:
    """An integer >= ``minimum`` (Python or numpy int; not bool, not float) as an int.
    ``what`` may describe the count further for the message ("an odd window length")."""
    desc = what or "an integer"
    if isinstance(value, bool | np.bool_):
        raise ValueError(f"{name} must be {desc} >= {minimum}, got {value!r}")
    try:
        v = operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise ValueError(f"{name} must be {desc} >= {minimum}, got {show(value)}") from None
    if v < minimum:
        raise ValueError(f"{name} must be {desc} >= {minimum}, got {v!r}")
    return v


def flag(name: str, value: object) -> bool:
    """True or False (numpy bools too); anything else (1, "yes", None) is refused."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise ValueError(f"{name} must be True or False, got {show(value)}")


def choice(name: str, value: object, allowed: tuple[str, ...]) -> str:
    """One of the strings ``allowed``."""
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, got {show(value)}")
    return value


def seed(name: str, value: object, *, generator: bool = False) -> Any:
    """A random seed: None or an integer >= 0 (or, with ``generator``, a numpy Generator)."""
    if value is None or (generator and isinstance(value, np.random.Generator)):
        return value
    allowed = "None, an integer >= 0" + (" or a numpy Generator" if generator else "")
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer) or value < 0:
        raise ValueError(f"{name} must be {allowed}, got {show(value)}")
    return int(value)


#: noise levels and loss scales (sigma, scale) that a fit squares and inverts: sigma^2 and 1 / sigma^2
#: stay normal float64 numbers in this range (at 1e308 the covariance was inf, at 1e-308 it was 0)
NOISE_RANGE = (1e-150, 1e150)


def noise(name: str, value: object) -> float:
    """A noise level or loss scale: a real number in :data:`NOISE_RANGE`, as a float."""
    lo, hi = NOISE_RANGE
    v = tolerance(name, value, zero=False)
    if not lo <= v <= hi:
        raise ValueError(f"{name} must be a number in [{lo:g}, {hi:g}] (it is squared and inverted), got {v!r}")
    return v


def positive_values(name: str, value: object, n: int) -> np.ndarray | None:
    """None, or a noise level (a number in :data:`NOISE_RANGE`), or n of them: as a float64 (n,) array."""
    if value is None:
        return None
    lo, hi = NOISE_RANGE
    expected = f"a number in [{lo:g}, {hi:g}] or one per matrix ({n})"
    if isinstance(value, bool | np.bool_):
        raise ValueError(f"{name} must be {expected}, got {value!r}")
    arr = real_array(name, value)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape[0] != n):
        raise ValueError(f"{name} must be {expected}, got shape {arr.shape}")
    v = np.broadcast_to(arr.astype(np.float64, copy=False), (n,))
    bad = ~((v >= lo) & (v <= hi))  # NaN fails both
    if bad.any():
        i = int(np.argmax(bad))
        where = "" if arr.ndim == 0 else f"[{i}]"
        why = "a positive finite number" if not (np.isfinite(v[i]) and v[i] > 0) else \
            f"a number in [{lo:g}, {hi:g}] (it is squared and inverted)"
        raise ValueError(f"{name}{where} must be {why}, got {float(v[i])!r}")
    return v


def callables(name: str, value: object) -> tuple[Callable[..., Any], ...]:
    """A sequence of callables (e.g. constraints g(a) <= 0) as a tuple."""
    if callable(value):
        return (value,)
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | tuple | list):
        raise ValueError(f"{name} must be a sequence of functions, got {show(value)}")
    for i, g in enumerate(value):
        if not callable(g):
            raise ValueError(f"{name}[{i}] must be a function, got {show(g)}")
    return tuple(value)
