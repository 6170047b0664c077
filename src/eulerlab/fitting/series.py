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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _args, ambiguity, so3
from ..conventions import Convention, convention
from ._measured import row_status
from .least_squares import FitResult, fit
from .vectors import _directions, fit_vectors

__all__ = ["SeriesResult", "fit_series", "fit_series_vectors"]


@dataclass
class SeriesResult:
    """A continuous trajectory: ``angles`` (N, k) radians, unwrapped (may leave (-pi, pi]);
    ``near_lock`` (N,) flags; ``fit`` the per-sample :class:`FitResult` (canonical angles)."""

    seq: str
    angles: np.ndarray
    near_lock: np.ndarray
    fit: FitResult
    timestamps: np.ndarray | None = None


def _window(n: int, window: int) -> tuple[np.ndarray, np.ndarray]:
    """[lo, hi) of the centred window of each sample (shorter at the ends)."""
    half = window // 2
    idx = np.arange(n)
    return np.maximum(idx - half, 0), np.minimum(idx + half + 1, n)


def _check_window(smooth: Any) -> int:
    window = _args.count("smooth", smooth, what="an odd window length (an integer)")
    if window % 2 == 0:
        raise ValueError(f"smooth must be an odd window length >= 1 (centred windows), got {window!r}; "
                         f"use {window - 1} or {window + 1}")
    return window


def _smooth(m: np.ndarray, window: int, good: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The chordal mean of each window over its ``good`` samples only (NaN for the samples that are
    not good themselves), the number of good samples in each window, and the estimated entry noise
    of that mean: the raw per-sample noise (from each matrix's distance to SO(3), 6 degrees of
    freedom) averaged over the window and divided by sqrt(samples in it). Estimating the noise after
    smoothing would see almost none and call every near-lock sample identifiable."""
    lo, hi = _window(len(m), window)
    clean = np.where(good[:, None, None], m, np.eye(3))
    rss = np.where(good, np.sum((clean - so3.project(clean)) ** 2, axis=(1, 2)), 0.0)
    csum = np.concatenate([np.zeros((1, 3, 3)), np.cumsum(np.where(good[:, None, None], m, 0.0), axis=0)])
    cvar = np.concatenate([[0.0], np.cumsum(rss / 6)])
    cnt = np.concatenate([[0], np.cumsum(good)])
    count = np.maximum(cnt[hi] - cnt[lo], 1)
    out = so3.project(csum[hi] - csum[lo])
    sigma = np.sqrt((cvar[hi] - cvar[lo]) / count) / np.sqrt(count)
    return np.where(good[:, None, None], out, np.nan), count, sigma


def fit_series(
    matrices: Any, seq: str | Convention, *, sigma: float | Any | None = None, smooth: int | None = None,
    timestamps: Any | None = None,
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

    Raises:
        ValueError: naming the bad argument: a shape other than (N, 3, 3), a non-real dtype, a bad
            ``smooth`` (even, < 1, not an integer), timestamps of another length than N or not
            finite, or a bad ``sigma``.
    """
    conv = convention(seq)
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
        res.status = np.where(status == "ok", res.status, status)
    return _continuous(res, conv, stamps)


def fit_series_vectors(
    body: Any, reference: Any, seq: str | Convention, *, sigma: float | Any | None = None,
    weights: Any | None = None, loss: str = "l2", scale: float | None = None, smooth: int | None = None,
    timestamps: Any | None = None,
) -> SeriesResult:
    """Fit a time-ordered series of vector observations with continuity through the lock.

    Args:
        body, reference: (N, k, 3) directions in the sensor and world frames, in time order (as
            :func:`~eulerlab.fitting.fit_vectors`).
        seq: a three-axis convention.
        sigma: direction noise (radians), scalar or (N,) (None: estimated per frame, or per window).
        weights: relative weights of the directions, (k,) or (N, k).
        loss, scale: as :func:`~eulerlab.fitting.fit_vectors` (over each window's directions).
        smooth: odd window length (frames) for smoothing, an integer >= 1 (None: none): each frame
            is fitted to the directions of the frames in its centred window that fit_vectors would
            fit (shorter at the ends); a frame it would not fit keeps its status and NaN angles.
        timestamps: optional (N,) finite real times, carried along.

    Raises:
        ValueError: as :func:`~eulerlab.fitting.fit_vectors`, or a shape other than (N, k, 3), a bad
            ``smooth`` or timestamps.
    """
    conv = convention(seq)
    b, r, single = _directions(body, reference)
    if single:
        raise ValueError(f"a series needs (N, k, 3) directions (N frames of k), got shape {b.shape[1:]}; "
                         "use fit_vectors for one set")
    n, k = b.shape[:2]
    stamps = _timestamps(timestamps, n)
    frames = fit_vectors(b, r, conv, sigma=sigma, weights=weights, loss=loss, scale=scale)
    if smooth is None:
        return _continuous(frames, conv, stamps)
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
    res.status = np.where(ok, res.status, frames.status)
    res.locked &= ok
    res.converged &= ok
    res.result = np.where(ok, res.result, frames.result)
    res.loss_weights = np.where(ok[:, None], res.loss_weights[:, half * k:(half + 1) * k], np.nan)  # the frame's own
    return _continuous(res, conv, stamps)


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
    out = res.angles.copy()
    locked = res.locked if conv.n_axes == 3 else np.zeros(len(out), dtype=bool)
    prev = None
    for t in range(len(out)):
        if not np.isfinite(out[t]).all():
            continue
        if prev is not None:
            tol = np.inf if locked[t] else 0.0  # locked: keep the fixed combination, carry the free one
            out[t] = ambiguity.nearest(out[t], conv, prev, lock_tol=tol) if conv.n_axes == 3 else \
                prev + ambiguity.wrap(out[t] - prev)
        prev = out[t]
    return SeriesResult(conv.seq, out, locked.copy(), res, stamps)
