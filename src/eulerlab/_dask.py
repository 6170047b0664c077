"""Dask arrays in, dask arrays out (``pip install 'eulerlab[dask]'``).

The public functions that work row by row (``compose``, ``decompose``, ``so3.project``, ``fit``,
``fit_vectors``, ``fit_series``) hand a dask array chunked along its first (batch) axis to the
helpers here, which run the numpy function on each chunk (``map_blocks`` or one delayed call per
chunk) and return lazy dask results: nothing is loaded until ``.compute()``, and memory is bounded
by a few chunks. Every row is computed by the same numpy code as in memory, independently of its
neighbours, so the results are bit for bit those of the numpy path wherever the chunk edges fall
(the smoothing windows of a series overlap their neighbours' rows; its continuity pass is a chain
of one small task per chunk). Bad rows stay per-row statuses (and ``invalid="raise"`` raises at
compute time, from the chunk that holds the row). The other axes are made one chunk each.

Dask is imported only by code that was given a dask array (:func:`is_dask` looks at
``sys.modules``), so eulerlab without the extra never imports it.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Callable, Iterator
from dataclasses import fields, replace
from typing import Any

import numpy as np

__all__ = ["at_least", "compute_fields", "is_dask", "iter_chunks", "lazy_fit", "map_rows", "rows_of"]


def is_dask(x: object) -> bool:
    """True for a dask array (without importing dask when the caller has not)."""
    da = sys.modules.get("dask.array")
    return da is not None and isinstance(x, da.Array)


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


def map_rows(fn: Callable[..., np.ndarray], x: Any, name: str, tail: tuple[int, ...],
             *others: tuple[Any, str, tuple[int, ...]]) -> Any:
    """``fn`` (numpy rows (m, *tail) [, aligned rows of ``others``] -> (m, *out)) over each chunk of
    the dask array ``x``: a lazy dask array (n, *out) with ``x``'s chunks along axis 0; out and the
    dtype from ``fn`` on one row. ``others``: (array, name, tail) of per-row arrays (numpy or dask),
    chunked like ``x``."""
    import dask.array as da

    x = rows_of(x, name, tail)
    more = [rows_of(da.asarray(a), n, t).rechunk({0: x.chunks[0]}) for a, n, t in others]
    probe = fn(_sample(tail, x.dtype), *(_sample(t, m.dtype) for (_, _, t), m in zip(others, more)))
    out_tail = probe.shape[1:]
    edges = np.cumsum((0, *x.chunks[0])).tolist()
    parts = [da.from_delayed(_delayed(_located)(fn, edges[i], edges[i + 1], *blocks), shape=(c, *out_tail),
                             dtype=probe.dtype, meta=np.empty((0,) * (1 + len(out_tail)), dtype=probe.dtype))
             for i, (c, *blocks) in enumerate(zip(x.chunks[0], *(list(a.to_delayed().ravel()) for a in (x, *more))))]
    return da.concatenate(parts, axis=0)


def _located(fn: Callable[..., Any], start: int, stop: int, *blocks: np.ndarray) -> Any:
    """``fn(*blocks)`` for the chunk of rows [start, stop); a ValueError it raises says which chunk
    and counts its rows in the whole array (the function only saw the chunk)."""
    try:
        return fn(*blocks)
    except ValueError as exc:
        text = re.sub(r"\brow (\d+)", lambda g: f"row {int(g.group(1)) + start}", str(exc))
        text = re.sub(r"\b(\w+)\[(\d+)\]", lambda g: f"{g.group(1)}[{int(g.group(2)) + start}]", text, count=1)
        raise ValueError(f"in the dask chunk of rows {start}..{stop - 1}: {text}") from None


def _delayed(fn: Callable[..., Any]) -> Any:
    """``dask.delayed(fn)`` (pure: the same inputs are the same task)."""
    import dask

    return dask.delayed(fn, pure=True)


def _blocks(value: Any, ndim: int, chunks: tuple[int, ...]) -> list[Any]:
    """Per-chunk pieces of an argument that may hold one value per row (``ndim`` dimensions, the
    first the batch): such a dask array rechunked to ``chunks`` (delayed blocks) or numpy array
    sliced; anything else (a scalar, a (k,) weight vector) as it is for every chunk."""
    n = sum(chunks)
    per_row = getattr(value, "ndim", None) == ndim and getattr(value, "shape", (None,))[0] == n
    if is_dask(value):
        if not per_row:
            value = value.compute()  # a small broadcast argument
            return [value] * len(chunks)
        v = value.rechunk({0: chunks, **{i: -1 for i in range(1, value.ndim)}})
        return list(v.to_delayed().ravel())
    if isinstance(value, np.ndarray) and per_row:
        edges = np.cumsum((0, *chunks))
        return [value[a:b] for a, b in zip(edges[:-1], edges[1:])]
    return [value] * len(chunks)


def lazy_fit(fn: Callable[..., Any], arrays: dict[str, tuple[Any, tuple[int, ...]]],
             per_row: dict[str, tuple[Any, int]], kwargs: dict[str, Any], *, overlap: int = 0) -> Any:
    """``fn(**arrays, **per_row, **kwargs)`` chunk by chunk: a result object (FitResult) whose
    per-row array fields are lazy dask arrays, each chunk fitted once.

    Args:
        fn: a batched fitting function returning a dataclass of per-row numpy fields.
        arrays: name -> (dask array, row tail shape): the row data, rechunked to the first one's chunks.
        per_row: name -> (argument, its per-row ndim) for arguments that may hold one value per row
            (sigma (n,), weights (n,) or (n, k)): sliced per chunk; other values passed whole.
        kwargs: the other arguments, the same for every chunk.
        overlap: rows of each neighbouring chunk that ``fn`` also gets (a smoothing window's half;
            chunks are merged first until each holds that many); ``fn``'s fields are trimmed back
            to the chunk's own rows. ``per_row`` must then be empty.
    """
    import dask
    import dask.array as da

    first = next(iter(arrays))
    lead = rows_of(arrays[first][0], first, arrays[first][1])
    if overlap:
        lead = lead.rechunk({0: at_least(lead.chunks[0], overlap)})
    chunks = lead.chunks[0]
    data = {name: (lead if name == first else rows_of(a, name, tail).rechunk({0: chunks})) for name, (a, tail)
            in arrays.items()}
    ext = data if not overlap else {
        name: da.overlap.overlap(a, depth={i: overlap if i == 0 else 0 for i in range(a.ndim)}, boundary="none")
        for name, a in data.items()}
    blocks = {name: list(a.to_delayed().ravel()) for name, a in ext.items()}
    extra = {name: _blocks(v, ndim, chunks) for name, (v, ndim) in per_row.items()}
    samples = {name: _sample(tail, data[name].dtype) for name, (_, tail) in arrays.items()}
    probe = fn(**samples, **dict.fromkeys(per_row), **kwargs)  # the fields' shapes and dtypes, from one row
    last = len(chunks) - 1
    parts = [dask.delayed(_trimmed, pure=True)(fn, overlap if i > 0 else 0, overlap if i < last else 0,
                                               **{k: b[i] for k, b in blocks.items()},
                                               **{k: e[i] for k, e in extra.items()}, **kwargs)
             for i in range(len(chunks))]
    values: dict[str, Any] = {}
    for f in fields(probe):
        meta = getattr(probe, f.name)
        if isinstance(meta, np.ndarray) and meta.ndim and meta.shape[0] == 1:
            pieces = [da.from_delayed(dask.delayed(getattr, pure=True)(p, f.name), shape=(c, *meta.shape[1:]),
                                      dtype=meta.dtype, meta=np.empty((0,) * meta.ndim, dtype=meta.dtype))
                      for p, c in zip(parts, chunks)]
            values[f.name] = da.concatenate(pieces, axis=0)
    return replace(probe, **values)


def _trimmed(fn: Callable[..., Any], lo: int, hi: int, **kwargs: Any) -> Any:
    """``fn(**kwargs)`` with its per-row fields cut to the rows [lo, len - hi) (the overlap that
    neighbouring chunks lent removed)."""
    res = fn(**kwargs)
    if not lo and not hi:
        return res
    n = len(res.angles)
    cut = {f.name: getattr(res, f.name)[lo: n - hi] for f in fields(res)
           if isinstance(getattr(res, f.name), np.ndarray) and getattr(res, f.name).ndim
           and getattr(res, f.name).shape[0] == n}
    return replace(res, **cut)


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
