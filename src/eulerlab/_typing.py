"""The array types of eulerlab's signatures: one home, on :mod:`numpy.typing`.

Public functions take :data:`ArrayLike` (anything numpy can turn into an array: lists, numpy arrays,
and jax or dask arrays) and return :data:`FloatArray` for numpy input. The core conversions keep the
caller's kind: jax in, jax out; dask in, dask out (their overloads say so with :data:`JaxArray` and
:data:`DaskArray`, names that exist for the type checker only, so importing eulerlab never imports jax or dask).
"""

from __future__ import annotations

from types import ModuleType
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

if TYPE_CHECKING:
    import dask.array
    import jax

    #: a jax array (``jax.Array``): what the core returns for jax input
    JaxArray: TypeAlias = jax.Array
    #: a dask array: what the core returns for dask input (computed lazily, chunk by chunk)
    DaskArray: TypeAlias = dask.array.Array

__all__ = [
    "ArrayLike",
    "BoolArray",
    "DTypeLike",
    "Float64Array",
    "FloatArray",
    "IntArray",
    "Namespace",
    "NumericArray",
]

#: float32 or float64 results (a float64 input gives float64, a float32 input float32)
FloatArray: TypeAlias = NDArray[np.floating]
#: results that are float64 whatever the input (fits, statistics)
Float64Array: TypeAlias = NDArray[np.float64]
BoolArray: TypeAlias = NDArray[np.bool_]
IntArray: TypeAlias = NDArray[np.integer]
#: what the private namespace-generic kernels compute on: a numpy or a jax array (jax traced through them).
#: Duck-typed on purpose: numpy's stubs cannot say "an array of the namespace ``xp`` that was passed", so
#: the kernels' bodies are checked per call site; no public signature uses it.
NumericArray: TypeAlias = Any
#: the array namespace the kernels are given: ``numpy`` or ``jax.numpy``
Namespace: TypeAlias = ModuleType
