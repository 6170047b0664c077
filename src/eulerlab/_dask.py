"""Dask arrays in, dask arrays out (``pip install 'eulerlab[dask]'``).

The public functions that work row by row (``compose``, ``decompose``, ``so3.project``, ``fit``,
``fit_vectors``, ``fit_series``) hand a dask array chunked along its first (batch) axis to the
helpers here, which run the numpy function on each chunk with dask's ``map_blocks`` and
``blockwise`` (one task per chunk; a fit's fields are then taken out of each chunk's result, one
small task per field and chunk) and return lazy dask results: nothing is loaded until
``.compute()``, and memory is bounded by a few chunks. Every row is computed by the same numpy code
as in memory, independently of its neighbours, so the results are bit for bit those of the numpy
path wherever the chunk edges fall (the smoothing windows of a series overlap their neighbours'
rows with ``dask.array.overlap`` and are trimmed back with its ``trim_internal``; the continuity
pass is a chain of one small task per chunk). Bad rows stay per-row statuses (and
``invalid="raise"`` raises at compute time, from the chunk that holds the row). The other axes are
made one chunk each.

Dask is imported only by code that was given a dask array (:func:`is_dask` looks at
``sys.modules``), so eulerlab without the extra never imports it.
"""

from __future__ import annotations

import itertools
import re
import sys
from collections.abc import Callable, Iterator
from dataclasses import fields, replace
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from ._extras import needs

if TYPE_CHECKING:
    from distributed import Client

    from ._typing import DaskArray

__all__ = ["at_least", "compute_fields", "is_dask", "iter_chunks", "lazy_fit", "map_rows", "rows_of",
           "scheduler_client"]


def is_dask(x: object) -> bool:
    """True for a dask array (without importing dask when the caller has not)."""
    da = sys.modules.get("dask.array")
    return da is not None and isinstance(x, da.Array)


def scheduler_client(address: str, *, default: bool = False) -> Client:
    """A dask.distributed client of the scheduler at ``address`` (``--scheduler``), made the
    process's default client if ``default`` (the matrix's ``as_completed`` looks it up; a fit is
    handed its client); ValueError naming the address where no scheduler answers within 10 s
    (distributed retries a refused connection until then, for a scheduler still starting);
    :class:`~eulerlab.errors.MissingLibrary` without the dask extra."""
    with needs("dask", "--scheduler"):
        import distributed

    try:
        return distributed.Client(address, timeout="10s", set_as_default=default)
    except OSError as exc:
        raise ValueError(f"--scheduler {address}: no dask scheduler answers there ({exc})") from None


def rows_of(x: Any, name: str, tail: tuple[int, ...]) -> Any:
    """``x`` as a dask array (n, *tail) chunked along axis 0 only (the other axes one chunk each);
    ValueError naming ``name`` for another shape or a non-real dtype."""
    if x.ndim != 1 + len(tail) or tuple(x.shape[1:]) != tail:
        want = ", ".join(["n", *map(str, tail)])
        raise ValueError(f"{name}: a dask array must have shape ({want}) (a batch along axis 0), got {x.shape}; "
                         f"reshape it to (-1, {', '.join(map(str, tail))})" if tail else "")
    if x.dtype.kind not in "fiu" or x.dtype == np.bool_:
        raise ValueError(f"{name} must hold real numbers, got a dask array of dtype {x.dtype}")
    return x.rechunk({i: -1 for i in range(1, x.ndim)})


def _sample(tail: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
    """One harmless row for probing a function's output: an identity matrix or zeros."""
    if tail == (3, 3):
        return np.eye(3, dtype=dtype)[None]
    return np.zeros((1, *tail), dtype=dtype)


def map_rows(fn: Callable[..., np.ndarray], x: DaskArray, name: str, tail: tuple[int, ...],
             *others: tuple[Any, str, tuple[int, ...]]) -> DaskArray:
    """``fn`` (numpy rows (m, *tail) [, aligned rows of ``others``] -> (m, *out)) over each chunk of
    the dask array ``x``: a lazy dask array (n, *out) with ``x``'s chunks along axis 0, one
    ``map_blocks`` task per chunk; out and the dtype from ``fn`` on one row. ``others``: (array,
    name, tail) of per-row arrays (numpy or dask), chunked like ``x``."""
    import dask.array as da

    x = rows_of(x, name, tail)
    ins = [x, *(rows_of(da.asarray(a), n, t).rechunk({0: x.chunks[0]}) for a, n, t in others)]
    probe = fn(*(_sample(a.shape[1:], a.dtype) for a in ins))
    # map_blocks pairs its arrays' axes from the last one, and copies each block along an axis it
    # drops: the arrays get trailing axes of length 1 up to the most axes of any, and so does the
    # result where it has fewer (taken off after it, a view)
    width = max(a.ndim for a in ins)
    pad = max(0, width - probe.ndim)
    run = partial(_located, fn, tuple(a.ndim for a in ins))
    lazy: DaskArray = da.map_blocks(run, *(_widened(a, width) for a in ins),
                                    chunks=(x.chunks[0], *((s,) for s in probe.shape[1:]), *((1,),) * pad),
                                    new_axis=list(range(width, probe.ndim)) or None, dtype=probe.dtype,
                                    meta=np.empty((0,) * (probe.ndim + pad), dtype=probe.dtype))
    if pad:
        lazy = lazy[(..., *(0,) * pad)]
    return lazy


def _widened(a: DaskArray, ndim: int) -> DaskArray:
    """The dask array ``a`` with trailing axes of length 1 up to ``ndim`` axes (one blockwise view)."""
    import dask.array as da

    if a.ndim < ndim:
        a = da.map_blocks(_with_axes, a, ndim, new_axis=list(range(a.ndim, ndim)), dtype=a.dtype,
                          meta=np.empty((0,) * ndim, dtype=a.dtype))
    return a


def _with_axes(block: np.ndarray, ndim: int) -> np.ndarray:
    """``block`` viewed with trailing axes of length 1 up to ``ndim`` axes (at most its own)."""
    return block.reshape(block.shape + (1,) * (ndim - block.ndim))


def _located(fn: Callable[..., np.ndarray], ndims: tuple[int, ...], *blocks: np.ndarray,
             block_info: dict[Any, Any] | None = None) -> np.ndarray:
    """``fn`` of the blocks (each cut back to its own ``ndims`` axes) of one chunk, its result
    widened to the blocks' axes; a ValueError it raises says which chunk and counts its rows in the
    whole array (the function only saw the chunk)."""
    start, stop = block_info[None]["array-location"][0] if block_info else (0, len(blocks[0]))
    try:
        out = fn(*(b.reshape(b.shape[:k]) for b, k in zip(blocks, ndims)))
    except ValueError as exc:
        text = re.sub(r"\brow (\d+)", lambda g: f"row {int(g.group(1)) + start}", str(exc))
        text = re.sub(r"\b(\w+)\[(\d+)\]", lambda g: f"{g.group(1)}[{int(g.group(2)) + start}]", text, count=1)
        raise ValueError(f"in the dask chunk of rows {start}..{stop - 1}: {text}") from None
    return _with_axes(out, blocks[0].ndim)


def lazy_fit(fn: Callable[..., Any], arrays: dict[str, tuple[Any, tuple[int, ...]]],
             per_row: dict[str, tuple[Any, int]], kwargs: dict[str, Any], *, overlap: int = 0) -> Any:
    """``fn(**arrays, **per_row, **kwargs)`` chunk by chunk: a result object (FitResult) whose
    per-row array fields are lazy dask arrays, each chunk fitted once (one blockwise task per chunk
    returns the chunk's result object; one ``map_blocks`` per field takes that field out of it).

    Args:
        fn: a batched fitting function returning a dataclass of per-row numpy fields.
        arrays: name -> (dask array, row tail shape): the row data, rechunked to the first one's chunks.
        per_row: name -> (argument, its per-row ndim) for arguments that may hold one value per row
            (sigma (n,), weights (n,) or (n, k)): chunked like the rows; other values passed whole.
        kwargs: the other arguments, the same for every chunk.
        overlap: rows of each neighbouring chunk that ``fn`` also gets (a smoothing window's half;
            chunks are merged first until each holds that many); ``fn``'s fields are trimmed back
            to the chunk's own rows. ``per_row`` must then be empty.
    """
    import dask.array as da

    first = next(iter(arrays))
    lead = rows_of(arrays[first][0], first, arrays[first][1])
    if overlap:
        lead = lead.rechunk({0: at_least(lead.chunks[0], overlap)})
    chunks = lead.chunks[0]
    rows = {name: (lead if name == first else rows_of(a, name, tail).rechunk({0: chunks})) for name, (a, tail)
            in arrays.items()}
    probe = fn(**{name: _sample(a.shape[1:], a.dtype) for name, a in rows.items()}, **dict.fromkeys(per_row),
               **kwargs)  # the fields' shapes and dtypes, from one row
    if overlap:
        rows = {name: da.overlap.overlap(a, depth={0: overlap}, boundary="none") for name, a in rows.items()}
    whole = dict(kwargs)
    for name, (value, ndim) in per_row.items():
        lazy = _per_row(value, ndim, chunks)
        if lazy is None:
            whole[name] = value.compute() if is_dask(value) else value  # a small broadcast argument
        else:
            rows[name] = lazy
    # one task per chunk; each block of `results` is the chunk's result object (not an array of
    # its rows), read only by the fields' map_blocks. Each array has its own indices after the batch
    # axis's, so blockwise joins the arrays on that one only (it copies their blocks to contract the
    # others, one chunk each: a fit takes far longer than that copy)
    index = itertools.count(1)
    pairs: list[Any] = []
    for a in rows.values():
        pairs += [a, (0, *(next(index) for _ in range(1, a.ndim)))]
    results = da.blockwise(partial(_fit_chunk, fn, tuple(rows), whole), (0,), *pairs, concatenate=True,
                           dtype=object, meta=np.empty((0,), dtype=object), token=getattr(fn, "__name__", None))
    values: dict[str, DaskArray] = {}
    for f in fields(probe):
        meta = getattr(probe, f.name)
        if isinstance(meta, np.ndarray) and meta.ndim and meta.shape[0] == 1:
            tail = tuple((s,) for s in meta.shape[1:])
            field = da.map_blocks(getattr, results, f.name, chunks=(results.chunks[0], *tail),
                                  new_axis=list(range(1, meta.ndim)) or None, token=f.name, dtype=meta.dtype,
                                  meta=np.empty((0,) * meta.ndim, dtype=meta.dtype))
            values[f.name] = da.overlap.trim_internal(field, {0: overlap}, boundary="none") if overlap else field
    return replace(probe, **values)


def _per_row(value: Any, ndim: int, chunks: tuple[int, ...]) -> DaskArray | None:
    """An argument that holds one value per row (``ndim`` dimensions, the first the batch) as a dask
    array chunked like the rows (``chunks``); None for anything else (a scalar, a (k,) weight vector)."""
    import dask.array as da

    rows: DaskArray | None = None
    if getattr(value, "ndim", None) == ndim and getattr(value, "shape", (None,))[0] == sum(chunks):
        if is_dask(value):
            rows = value.rechunk({0: chunks, **{i: -1 for i in range(1, ndim)}})
        elif isinstance(value, np.ndarray):
            rows = da.from_array(value, chunks=(chunks, *((s,) for s in value.shape[1:])))
    return rows


def _fit_chunk(fn: Callable[..., Any], names: tuple[str, ...], kwargs: dict[str, Any], *blocks: np.ndarray) -> Any:
    """``fn`` of one chunk: the blocks of the arrays ``names`` and the arguments ``kwargs``."""
    return fn(**dict(zip(names, blocks)), **kwargs)


def at_least(chunks: tuple[int, ...], size: int) -> tuple[int, ...]:
    """``chunks`` with neighbours merged until every chunk (the last merged back if short) holds at
    least ``size`` rows, so that an overlap of ``size`` rows reaches only the next chunk."""
    out: list[int] = []
    for c in chunks:
        if out and out[-1] < size:
            out[-1] += c
        else:
            out.append(c)
    if len(out) > 1 and out[-1] < size:
        out[-2] += out.pop()
    return tuple(out)


def compute_fields(obj: Any, **kwargs: Any) -> Any:
    """A copy of the dataclass ``obj`` with every dask field computed (one ``dask.compute`` for all,
    so shared chunks are computed once); ``obj`` itself when it holds none."""
    lazy = {f.name: getattr(obj, f.name) for f in fields(obj) if is_dask(getattr(obj, f.name))}
    if not lazy:
        return obj
    import dask

    done = dask.compute(*lazy.values(), **kwargs)
    return replace(obj, **dict(zip(lazy, done)))


def iter_chunks(obj: Any, stamps: Any = None, *, client: Any = None, ahead: int = 4,
                only: tuple[str, ...] | None = None) -> Iterator[tuple[int, Any, np.ndarray | None]]:
    """(first row, the chunk's result as numpy, its timestamps or None) for each chunk of the lazy
    result ``obj`` in row order, computing ``ahead`` chunks at a time (with a dask.distributed
    ``client``: that many in flight on the cluster, the next submitted as each arrives), so memory
    holds a few chunks, never the whole result. ``only``: the fields to compute (the others come
    back empty: nothing is sent back from the workers that the caller does not read)."""
    import collections

    import dask

    lazy = [f.name for f in fields(obj) if is_dask(getattr(obj, f.name)) and (only is None or f.name in only)]
    skipped = {f.name: np.empty(0) for f in fields(obj) if is_dask(getattr(obj, f.name)) and f.name not in lazy}
    obj = replace(obj, **skipped)
    chunks = getattr(obj, lazy[0]).chunks[0]
    edges = np.cumsum((0, *chunks)).tolist()
    times = None if stamps is None else (stamps if is_dask(stamps) else _as_dask(stamps)).rechunk({0: chunks})

    def graph(i: int) -> list[Any]:
        return [getattr(obj, name).blocks[i] for name in lazy] + ([] if times is None else [times.blocks[i]])

    def done(i: int, values: Any) -> tuple[int, Any, np.ndarray | None]:
        values = list(values)
        t = values.pop() if times is not None else None
        return edges[i], replace(obj, **dict(zip(lazy, values))), t

    if client is not None:
        pending: collections.deque[Any] = collections.deque()
        for i in range(len(chunks)):
            pending.append((i, client.compute(graph(i))))
            if len(pending) >= ahead:
                j, fut = pending.popleft()
                yield done(j, [f.result() for f in fut])
        while pending:
            j, fut = pending.popleft()
            yield done(j, [f.result() for f in fut])
        return
    for start in range(0, len(chunks), ahead):
        group = list(range(start, min(len(chunks), start + ahead)))
        for i, values in zip(group, dask.compute(*[graph(i) for i in group])):
            yield done(i, values)


def _as_dask(x: Any) -> Any:
    import dask.array as da

    return da.asarray(x)
