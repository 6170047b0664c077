"""Time series of noisy matrices or vector observations: fits with continuity through the lock.

Each sample is fitted (:func:`eulerlab.fitting.fit`); then, in time order, each solution is
replaced by the member of its class nearest the previous one (class moves and whole turns), and
where the data cannot tell the sample from a locked rotation (``locked``) the unidentifiable
combination is carried over from the previous sample while the identifiable one is kept from the
data. Optional smoothing fits one rotation to a centred window of samples (the chordal mean, the
MLE of a constant rotation). Samples near the lock are flagged. A sample that :func:`fit` would
not fit (NaN or inf, a reflection, far from a rotation) is reported in ``fit.status`` with NaN
angles, and never enters its neighbours' windows.

:func:`fit_series_vectors` does the same for vector observations (:func:`fit_vectors` per frame);
its smoothing fits one rotation to all the directions of a window (the MLE of a constant attitude,
with Shuster's covariance of all of them and the robust loss, if any, over all of them).

:func:`fit_series_quaternions` does it for measured quaternions (:func:`fit_quaternions` per
sample); its smoothing averages a window's quaternions as the principal eigenvector of the sum of
their outer products q q^T (Markley's average: the MLE of a constant rotation under isotropic
tangent noise, the same for q and -q, so a log whose sign flips between samples needs no
alignment), with the component noise divided by sqrt(quaternions in the window).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _args, _dask, ambiguity, so3
from ..conventions import Convention, convention
from ._fit import fit
from ._measured import row_status
from ._quaternions import (
    LARGEST_SIGMA,
    UNIT_NORM_TOL,
    deviation_squares,
    fit_quaternions,
    lazy_norm_sums,
    norm_deviations,
    quaternion_status,
    unit_quaternions,
)
from ._results import FitResult, SeriesResult
from ._vectors import directions, fit_vectors

__all__ = ["fit_series", "fit_series_quaternions", "fit_series_vectors"]


def _check_window(smooth: Any) -> int:
    window = _args.count("smooth", smooth, what="an odd window length (an integer)")
    if window % 2 == 0:
        raise ValueError(f"smooth must be an odd window length >= 1 (centred windows), got {window!r}; "
                         f"use {window - 1} or {window + 1}")
    return window


def _window_sum(x: np.ndarray, window: int) -> np.ndarray:
    """The sum of each centred window of ``window`` rows of ``x`` (zeros past the ends), over each
    window's own rows (no running sums: a chunk's result does not depend on where it starts)."""
    half = window // 2
    padded = np.pad(x, [(half, half)] + [(0, 0)] * (x.ndim - 1))
    out: np.ndarray = np.lib.stride_tricks.sliding_window_view(padded, window, axis=0).sum(axis=-1)
    return out


def _smooth(m: np.ndarray, window: int, good: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The chordal mean of each window over its ``good`` samples only (NaN for the samples that are
    not good themselves), the number of good samples in each window, and the estimated entry noise
    of that mean: the raw per-sample noise (from each matrix's distance to SO(3), 6 degrees of
    freedom) averaged over the window and divided by sqrt(samples in it). Estimating the noise after
    smoothing would see almost none and call every near-lock sample identifiable.

    Each window's sums are taken over its own rows (zeros past the ends), not as differences of
    running sums, so a sample's result does not depend on where the series starts: a dask chunk
    with its neighbours' rows overlapping gives the same bits as the whole series."""
    if len(m) == 0:  # no windows (sliding_window_view needs at least one)
        return np.empty((0, 3, 3)), np.empty(0, dtype=np.int64), np.empty(0)
    clean = np.where(good[:, None, None], m, np.eye(3))
    rss = np.where(good, np.sum((clean - so3.project(clean)) ** 2, axis=(1, 2)), 0.0)
    count = np.maximum(_window_sum(good.astype(np.int64), window), 1)
    out = so3.project(_window_sum(np.where(good[:, None, None], m, 0.0), window))
    sigma = np.sqrt(_window_sum(rss / 6, window) / count) / np.sqrt(count)
    return np.where(good[:, None, None], out, np.nan), count, sigma


def fit_series(
    matrices: ArrayLike, seq: str | Convention, *, sigma: ArrayLike | None = None, smooth: int | None = None,
    timestamps: ArrayLike | None = None,
) -> SeriesResult:
    """Fit a time-ordered (N, 3, 3) sequence of measured matrices with continuity.

    Args:
        matrices: (N, 3, 3), in time order.
        seq: the convention.
        sigma: entry noise of the measured samples, scalar or (N,) (None: estimated per sample). With ``smooth``
            the smoothed samples are fitted with sigma / sqrt(good samples in the window).
        smooth: odd window length for smoothing, an integer >= 1 (None: none). Only samples that
            fit would fit (finite, det > 0, near a rotation) enter the windows.
        timestamps: optional (N,) finite real times, carried along.

    Returns:
        A :class:`~eulerlab.fitting.SeriesResult`: the continuous angles (N, 3), ``near_lock`` flags,
        the per-sample fit (``fit``) and the timestamps.

    Raises:
        ValueError: naming the bad argument: a shape other than (N, 3, 3), a non-real dtype, a bad
            ``smooth`` (even, < 1, not an integer), timestamps of another length than N or not
            finite, or a bad ``sigma``.

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab.fitting import fit_series
        >>> pitch = np.linspace(1.4, 1.74, 5)                               # through +90 degrees
        >>> m = eulerlab.compose(np.column_stack([np.full(5, 0.3), pitch, np.full(5, 0.1)]), "ZYX")
        >>> s = fit_series(m, "ZYX")
        >>> bool(np.all(np.abs(np.diff(s.angles, axis=0)) < 0.5))          # no 180-degree flips
        True
    """
    conv = convention(seq)
    if _dask.is_dask(matrices):
        return _series_lazy(matrices, conv, sigma, smooth, timestamps)
    m = _args.real_array("matrices", matrices, (3, 3), ndim=(3,)).astype(np.float64, copy=False)
    n = len(m)
    stamps = _timestamps(timestamps, n)
    sig = _args.positive_values("sigma", sigma, n)
    status = None
    if smooth is not None:
        window = _check_window(smooth)
        status = row_status(m)
        good = status == "ok"
        m, count, noise = _smooth(m, window, good)
        sig = np.where(noise > 0, noise, np.finfo(float).tiny) if sig is None else sig / np.sqrt(count)
    res = fit(m, conv, sigma=sig)
    if status is not None:  # the bad samples' own reasons, not the "non-finite" of their NaN placeholder
        res = replace(res, status=np.where(status == "ok", res.status, status))
    return _continuous(res, conv, stamps)


def fit_series_quaternions(
    quats: ArrayLike, seq: str | Convention, *, layout: str = "wxyz", sigma: ArrayLike | None = None,
    smooth: int | None = None, timestamps: ArrayLike | None = None,
) -> SeriesResult:
    """Fit a time-ordered (N, 4) sequence of measured quaternions with continuity through the lock.

    Args:
        quats: (N, 4), in time order, any nonzero norms, either sign from sample to sample; a dask
            array is fitted lazily chunk by chunk (the windows reach into the neighbouring chunks),
            equal to the numpy path's result.
        seq: a three-axis convention.
        layout: the order of the components, ``"wxyz"`` (default) or ``"xyzw"``.
        sigma: the noise of each component, scalar or (N,) (None: from the norms, as
            :func:`~eulerlab.fitting.fit_quaternions`; with ``smooth``, from the scatter of each
            window's quaternions about their average where the norms say nothing).
        smooth: odd window length for smoothing, an integer >= 1 (None: none): each sample is fitted
            to the average of the finite, nonzero quaternions of its centred window (shorter at the
            ends), with sigma / sqrt(their number).
        timestamps: optional (N,) finite real times, carried along.

    Returns:
        A :class:`~eulerlab.fitting.SeriesResult`, as :func:`fit_series` gives it.

    Raises:
        ValueError: as :func:`~eulerlab.fitting.fit_quaternions`, or a shape other than (N, 4), a
            bad ``smooth`` or timestamps.

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab.fitting import fit_series_quaternions
        >>> a = np.column_stack([np.full(9, 0.2), np.linspace(1.4, 1.74, 9), np.zeros(9)])  # through +90 deg
        >>> q = eulerlab.compose_quaternion(a, "ZYX", scalar_first=True)
        >>> flipped = q * np.where(np.arange(9) % 2, -1.0, 1.0)[:, None]      # the sign flips every sample
        >>> s = fit_series_quaternions(flipped, "ZYX", sigma=1e-3, smooth=3)
        >>> bool(np.all(np.abs(np.diff(s.angles, axis=0)) < 0.5)), int(s.near_lock.sum()) >= 1
        (True, True)
    """
    conv = convention(seq)
    if _dask.is_dask(quats):
        return _series_quaternions_lazy(quats, conv, layout, sigma, smooth, timestamps)
    q = _args.real_array("quats", quats, (4,), ndim=(2,)).astype(np.float64, copy=False)
    stamps = _timestamps(timestamps, len(q))
    sig = _args.positive_values("sigma", sigma, len(q))
    status = None
    if smooth is not None:
        window = _check_window(smooth)
        status = quaternion_status(q)
        good = status == "ok"
        averaged, count, scatter = _average_quaternions(q, window, good)
        if sig is None:
            dev = norm_deviations(q, good)[good]
            many = good & (count >= 2)
            squares = float(np.sum(deviation_squares(dev)))
            pooled = _norms_sigma(len(dev), float(np.max(np.abs(dev), initial=0.0)), squares)
            sig = (np.full(len(q), pooled) if pooled is not None else
                   np.where(good & ~many, _series_scatter(int(many.sum()), float(np.sum(scatter[many] ** 2))), scatter))
        # a sample that is not fitted (its NaN placeholder) takes any valid sigma: its window may hold no scatter
        sig = np.where(good, np.maximum(sig / np.sqrt(count), np.finfo(float).tiny), 1.0)
        q = np.where(good[:, None], averaged, np.nan)
    res = fit_quaternions(q, conv, layout=layout, sigma=sig)
    if status is not None:  # the bad samples' own reasons, not the "non-finite" of their NaN placeholder
        res = replace(res, status=np.where(status == "ok", res.status, status))
    return _continuous(res, conv, stamps)


def _norms_sigma(rows: int, largest: float, squares: float) -> float | None:
    """The component noise the norms of ``rows`` good quaternions give (the RMS of |q| - 1, from the
    sum of its clipped ``squares`` (``deviation_squares``) and its ``largest`` size), or
    None where they say nothing: all unit (to :data:`UNIT_NORM_TOL`: normalised), none, or so far off 1
    that no component noise gives them (a pooled sigma above :data:`LARGEST_SIGMA`, which
    :func:`fit_quaternions` refuses)."""
    if not rows or largest <= UNIT_NORM_TOL:
        return None
    pooled = math.sqrt(squares / rows)
    return pooled if pooled <= LARGEST_SIGMA else None


def _series_scatter(windows: int, squares: float) -> float:
    """The component noise of a series from the scatter of its ``windows`` windows of two or more
    good quaternions (``squares``: the sum of their squared scatters), for the samples whose window
    holds only themselves; ValueError where there is none (unit norms then say nothing of the noise)."""
    if windows == 0:
        raise ValueError("sigma=None estimates the noise from the quaternions' norms or, where they are unit, "
                         "from the scatter within the smoothing windows, but no window holds two good quaternions "
                         "(smooth=1, or samples with no good neighbour): pass sigma, the noise of each component "
                         "(e.g. sigma=1e-3)")
    return math.sqrt(squares / windows)


def _series_quaternions_lazy(quats: Any, conv: Convention, layout: str, sigma: Any, smooth: Any,
                             timestamps: Any) -> SeriesResult:
    """:func:`fit_series_quaternions` of a dask array, as :func:`_series_lazy` for matrices: each
    window's average from its chunk and an overlap of half a window into the neighbours, the fit
    chunk by chunk, the continuity pass as a chain of one task per chunk. Without ``sigma`` the norms
    are pooled over the whole array by reductions (sums in another order than numpy's: sigma equal
    to the numpy path's to a few ulps where the norms say it; bit for bit where the windows' scatter
    does)."""
    import dask
    import dask.array as da

    q = _dask.rows_of(quats, "quats", (4,)).astype(np.float64)
    n = q.shape[0]
    stamps = _lazy_timestamps(timestamps, n)
    if smooth is None:
        return _lazy_continuous(fit_quaternions(q, conv, layout=layout, sigma=sigma), conv, stamps)
    window = _check_window(smooth)
    half = window // 2
    q = q.rechunk({0: _dask.at_least(q.chunks[0], half)})  # a window reaches at most one chunk over
    last = len(q.chunks[0]) - 1
    status = _dask.map_rows(quaternion_status, q, "quats", (4,))
    good = status == "ok"

    def averaged(block: np.ndarray, block_info: Any = None) -> np.ndarray:  # (rows, 6): average, count, scatter
        i = block_info[None]["chunk-location"][0] if block_info else 0
        mean, count, scatter = _average_quaternions(block, window, quaternion_status(block) == "ok")
        packed = np.concatenate([mean, count[:, None], scatter[:, None]], axis=1)
        return packed[(half if i > 0 else 0): len(packed) - (half if i < last else 0)]

    ext = da.overlap.overlap(q, depth={0: half, 1: 0}, boundary="none") if half else q
    packed = da.map_blocks(averaged, ext, chunks=(q.chunks[0], (6,)), dtype=np.float64,
                           meta=np.empty((0, 0), dtype=np.float64))
    count, scatter = packed[:, 4], packed[:, 5]
    if sigma is None:  # pooled now, in one pass of reductions, as the numpy path pools (and refuses)
        many = good & (count >= 2)
        rows, squares, smallest, largest, windows, scattered = dask.compute(
            *lazy_norm_sums(q), many.sum(), (da.where(many, scatter, 0.0) ** 2).sum())
        pooled = _norms_sigma(int(rows), max(-float(smallest), float(largest)), float(squares))
        sig = (da.full(n, pooled, chunks=q.chunks[0]) if pooled is not None else
               da.where(good & ~many, _series_scatter(int(windows), float(scattered)), scatter))
    elif _dask.is_dask(sigma):
        sig = sigma
    else:
        _args.positive_values("sigma", sigma, n)  # refused before any work
        sig = np.broadcast_to(np.asarray(sigma, dtype=float), (n,))
    sig = da.where(good, da.maximum(da.asarray(sig) / da.sqrt(count), np.finfo(float).tiny), 1.0)
    res = fit_quaternions(da.where(good[:, None], packed[:, :4], np.nan), conv, layout=layout, sigma=sig)
    return _lazy_continuous(replace(res, status=da.where(good, res.status, status)), conv, stamps)


def _average_quaternions(q: np.ndarray, window: int, good: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each centred window of the (N, 4) quaternions, over its ``good`` rows only: the principal
    eigenvector of sum q q^T / |q|^2 (unit, in the input's layout), the number of good rows, and the
    component noise their scatter about it gives: each unit quaternion's part orthogonal to the
    average has 3 components of variance sigma^2, so sigma^2 = (count - lambda_max) / (3 (count - 1))
    (0 for a window of one). Sums over each window's own rows, as :func:`_smooth`."""
    if len(q) == 0:
        return np.empty((0, 4)), np.empty(0, dtype=np.int64), np.empty(0)
    unit = unit_quaternions(np.where(good[:, None], q, 0.0))
    count = np.maximum(_window_sum(good.astype(np.int64), window), 1)
    lam, vec = np.linalg.eigh(_window_sum(np.einsum("ni,nj->nij", unit, unit), window))
    average = vec[:, :, -1]
    with np.errstate(invalid="ignore", divide="ignore"):
        scatter = np.sqrt(np.maximum(count - lam[:, -1], 0.0) / (3 * np.maximum(count - 1, 1)))
    return average, count, np.where(count > 1, scatter, 0.0)


def fit_series_vectors(
    body: ArrayLike, reference: ArrayLike, seq: str | Convention, *, sigma: ArrayLike | None = None,
    weights: ArrayLike | None = None, loss: str = "l2", scale: float | None = None, smooth: int | None = None,
    timestamps: ArrayLike | None = None,
) -> SeriesResult:
    """Fit a time-ordered series of vector observations with continuity through the lock.

    Args:
        body: (N, k, 3) directions in the sensor frame, in time order (as
            :func:`~eulerlab.fitting.fit_vectors`).
        reference: (N, k, 3) the same directions in the world frame.
        seq: a three-axis convention.
        sigma: direction noise (radians), scalar or (N,) (None: estimated per frame, or per window).
        weights: relative weights of the directions, (k,) or (N, k).
        loss: as :func:`~eulerlab.fitting.fit_vectors` (over each window's directions).
        scale: as :func:`~eulerlab.fitting.fit_vectors`.
        smooth: odd window length (frames) for smoothing, an integer >= 1 (None: none): each frame
            is fitted to the directions of the frames in its centred window that fit_vectors would
            fit (shorter at the ends); a frame it would not fit keeps its status and NaN angles.
        timestamps: optional (N,) finite real times, carried along.

    Returns:
        A :class:`~eulerlab.fitting.SeriesResult`, as :func:`fit_series` gives it.

    Raises:
        ValueError: as :func:`~eulerlab.fitting.fit_vectors`, or a shape other than (N, k, 3), a bad
            ``smooth`` or timestamps.

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab.fitting import fit_series_vectors
        >>> reference = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])           # gravity, north
        >>> R = eulerlab.compose(np.column_stack([np.full(9, 0.2), np.linspace(1.2, 1.9, 9), np.zeros(9)]), "ZYX")
        >>> body = np.einsum("kj,nji->nki", reference, R)                     # each frame: reference ~ R @ body
        >>> s = fit_series_vectors(body, np.broadcast_to(reference, body.shape), "ZYX", smooth=3)
        >>> s.angles.shape, int(s.near_lock.sum()) >= 1
        ((9, 3), True)
    """
    conv = convention(seq)
    if smooth is not None:
        _check_window(smooth)
    if _dask.is_dask(body) or _dask.is_dask(reference):
        return _series_vectors_lazy(body, reference, conv, sigma, weights, loss, scale, smooth, timestamps)
    b, r, single = directions(body, reference)
    if single:
        raise ValueError(f"a series needs (N, k, 3) directions (N frames of k), got shape {b.shape[1:]}; "
                         "use fit_vectors for one set")
    stamps = _timestamps(timestamps, len(b))
    res = _vector_frames(b, r, conv, sigma, weights, loss, scale, smooth)
    return _continuous(res, conv, stamps)


def _vector_frames(b: np.ndarray, r: np.ndarray, conv: Convention, sigma: Any, weights: Any, loss: str,
                   scale: float | None, smooth: int | None) -> FitResult:
    """The per-frame part of :func:`fit_series_vectors`: each frame fitted alone, or (``smooth``)
    to the directions of the frames in its centred window that can be fitted alone."""
    n, k = b.shape[:2]
    frames = fit_vectors(b, r, conv, sigma=sigma, weights=weights, loss=loss, scale=scale)
    if smooth is None:
        return frames
    window = _check_window(smooth)
    w = np.broadcast_to(np.ones(k) if weights is None else np.asarray(weights, dtype=float), (n, k))
    sig = _args.positive_values("sigma", sigma, n)
    if sig is not None:  # per-frame noise as weights: sigma_i = 1 / sqrt(w_i / sigma_t^2) exactly
        w, sig = w / sig[:, None] ** 2, np.ones(1)
    ok = np.isfinite(frames.residual)  # the frames fit_vectors fits
    dummy = np.array([1.0, 0.0, 0.0])  # a valid direction of weight 0 for the frames left out
    half = window // 2
    pad = [(half, half), (0, 0), (0, 0)]
    bp = np.pad(np.where(ok[:, None, None], b, dummy), pad, constant_values=1.0)
    rp = np.pad(np.where(ok[:, None, None], r, dummy), pad, constant_values=1.0)
    wp = np.pad(np.where(ok[:, None], w, 0.0), pad[:2])
    idx = np.arange(n)[:, None] + np.arange(window)[None, :]  # frame t's window: padded rows t .. t + window - 1
    res = fit_vectors(bp[idx].reshape(n, window * k, 3), rp[idx].reshape(n, window * k, 3), conv,
                      sigma=None if sig is None else float(sig[0]), weights=wp[idx].reshape(n, window * k), loss=loss,
                      scale=scale)
    for name in ("angles", "stderr", "cov", "cov_tangent", "rotation", "combination", "combination_stderr",
                 "lock_distance", "residual", "sigma"):
        value = getattr(res, name)
        value[~ok] = np.nan
    return replace(res, status=np.where(ok, res.status, frames.status), locked=res.locked & ok,
                   converged=res.converged & ok, result=np.where(ok, res.result, frames.result),
                   loss_weights=np.where(ok[:, None], res.loss_weights[:, half * k:(half + 1) * k], np.nan))


def _series_vectors_lazy(body: Any, reference: Any, conv: Convention, sigma: Any, weights: Any, loss: str,
                         scale: float | None, smooth: int | None, timestamps: Any) -> SeriesResult:
    """:func:`fit_series_vectors` of dask arrays: :func:`_vector_frames` chunk by chunk, each chunk
    with its neighbours' rows overlapping by half a window, then the continuity chain."""
    import dask.array as da

    if sigma is not None and np.ndim(sigma) or (weights is not None and np.ndim(weights) != 1):
        raise ValueError("with dask arrays, fit_series_vectors takes a scalar sigma and weights (k,), one per "
                         "direction; put per-frame noise into the directions' weights of a (k,) pattern, or "
                         "compute the arrays")
    b, r = da.asarray(body), da.asarray(reference)
    if b.ndim != 3 or b.shape != r.shape:
        raise ValueError(f"a series needs body and reference of one shape (N, k, 3), got {b.shape} and {r.shape}")
    tail = tuple(b.shape[1:])
    half = _check_window(smooth) // 2 if smooth is not None else 0
    res = _dask.lazy_fit(_vector_frames, {"b": (b, tail), "r": (r, tail)}, {},
                         {"conv": conv, "sigma": sigma, "weights": weights, "loss": loss, "scale": scale,
                          "smooth": smooth}, overlap=half)
    return _lazy_continuous(res, conv, _lazy_timestamps(timestamps, b.shape[0]))


def _timestamps(timestamps: Any, n: int) -> np.ndarray | None:
    """(n,) finite float64 times, or None; ValueError naming the first bad one."""
    if timestamps is None:
        return None
    stamps = _args.real_array("timestamps", timestamps).astype(np.float64)
    if stamps.shape != (n,):
        raise ValueError(f"timestamps must have one time per sample: shape ({n},) for {n} samples, "
                         f"got shape {stamps.shape}")
    if not np.isfinite(stamps).all():
        i = int(np.flatnonzero(~np.isfinite(stamps))[0])
        raise ValueError(f"timestamps[{i}] is {float(stamps[i])!r}; expected finite times")
    return stamps


def _continuous(res: FitResult, conv: Convention, stamps: np.ndarray | None) -> SeriesResult:
    """In time order, each fitted sample's angles replaced by the member of its class nearest the
    previous sample's (class moves and whole turns); where ``locked``, the unidentifiable
    combination is carried over from the previous sample and the identifiable one kept."""
    locked = res.locked if conv.n_axes == 3 else np.zeros(len(res.angles), dtype=bool)
    out, _ = _carry(res.angles, locked, conv, None)
    return SeriesResult(seq=conv.seq, angles=out, near_lock=locked.copy(), fit=res, timestamps=stamps)


def _carry(angles: np.ndarray, locked: np.ndarray, conv: Convention,
           prev: np.ndarray | None) -> tuple[np.ndarray, np.ndarray | None]:
    """The continuity pass over ``angles`` (m, k) after the sample ``prev`` (None: the series'
    start): (continuous angles, the last finite sample, to carry into the next chunk). Where
    ``locked``, the unidentifiable combination is carried over (:func:`eulerlab.ambiguity.unwrap`)."""
    out = ambiguity.unwrap(angles, conv, start=prev, locked=locked if conv.n_axes == 3 else None)
    finite = np.flatnonzero(np.isfinite(out).all(axis=1))
    return out, (out[finite[-1]] if finite.size else prev)


def _series_lazy(matrices: Any, conv: Convention, sigma: Any, smooth: Any, timestamps: Any) -> SeriesResult:
    """:func:`fit_series` of a dask array: the per-sample fits lazily chunk by chunk (smoothing
    windows reach into the neighbouring chunks by an overlap of half a window), then the continuity
    pass as a chain of one task per chunk, each starting from the previous chunk's last sample."""
    import dask.array as da

    m = _dask.rows_of(matrices, "matrices", (3, 3)).astype(np.float64)
    n = m.shape[0]
    stamps = _lazy_timestamps(timestamps, n)
    status = None
    sig = sigma
    if smooth is not None:
        window = _check_window(smooth)
        status = _dask.map_rows(row_status, m, "matrices", (3, 3))

        half = window // 2
        m = m.rechunk({0: _dask.at_least(m.chunks[0], half)})  # a window reaches at most one chunk over
        last = len(m.chunks[0]) - 1

        def smoothed(block: np.ndarray, block_info: Any = None) -> np.ndarray:  # (rows, 11): 9 entries, count, noise
            i = block_info[None]["chunk-location"][0] if block_info else 0
            mean, count, noise = _smooth(block, window, row_status(block) == "ok")
            packed = np.concatenate([mean.reshape(-1, 9), count[:, None], noise[:, None]], axis=1)
            return packed[(half if i > 0 else 0): len(packed) - (half if i < last else 0)]

        ext = da.overlap.overlap(m, depth={0: half, 1: 0, 2: 0}, boundary="none") if half else m
        packed = da.map_blocks(smoothed, ext, chunks=(m.chunks[0], (11,)), drop_axis=2, dtype=np.float64,
                               meta=np.empty((0, 0), dtype=np.float64))
        count, noise = packed[:, 9], packed[:, 10]
        m = packed[:, :9].reshape(n, 3, 3)
        if sigma is None:
            sig = da.where(noise > 0, noise, np.finfo(float).tiny)
        else:
            given = sigma if _dask.is_dask(sigma) else np.broadcast_to(np.asarray(sigma, dtype=float), (n,))
            sig = da.asarray(given) / da.sqrt(count)
    res = fit(m, conv, sigma=sig)
    if status is not None:  # the bad samples' own reasons, not the "non-finite" of their NaN placeholder
        res = replace(res, status=da.where(status == "ok", res.status, status))
    return _lazy_continuous(res, conv, stamps)


def _lazy_continuous(res: FitResult, conv: Convention, stamps: Any) -> SeriesResult:
    """:func:`_continuous` of a lazy fit: a chain of one task per chunk, each starting from the
    previous chunk's last fitted sample."""
    import dask
    import dask.array as da

    angles: Any = res.angles  # dask arrays (FitResult's fields are typed as numpy's)
    chunks = angles.chunks[0]
    locked: Any = res.locked if conv.n_axes == 3 else da.zeros(angles.shape[0], dtype=bool, chunks=chunks)
    prev: Any = None
    parts = []
    # delayed, not blockwise: each chunk starts from the previous chunk's carried output, a scan that
    # map_blocks and map_overlap (fixed neighbours' inputs) cannot express. Unoptimized blocks keep
    # the fit's keys, so the chain shares each chunk's one fit task with the fit's fields
    for a, lk, c in zip(angles.to_delayed(optimize_graph=False).ravel(),
                        locked.rechunk({0: chunks}).to_delayed(optimize_graph=False).ravel(), chunks):
        out, prev = dask.delayed(_carry, nout=2, pure=True)(a, lk, conv, prev)
        parts.append(da.from_delayed(out, shape=(c, conv.n_axes), dtype=np.float64))
    return SeriesResult(seq=conv.seq, angles=da.concatenate(parts, axis=0), near_lock=locked, fit=res,
                        timestamps=stamps)


def _lazy_timestamps(timestamps: Any, n: int) -> Any:
    """Timestamps for a lazy series: numpy ones checked now, dask ones checked for their shape."""
    if timestamps is None or not _dask.is_dask(timestamps):
        return _timestamps(timestamps, n)
    if timestamps.shape != (n,):
        raise ValueError(f"timestamps must have one time per sample: shape ({n},) for {n} samples, "
                         f"got shape {timestamps.shape}")
    return timestamps
