"""Time series of noisy matrices: fits with continuity through the lock.

Each sample is fitted (:func:`eulerlab.fitting.fit`); then, in time order, each solution is
replaced by the member of its class nearest the previous one (class moves and whole turns), and
where the data cannot tell the sample from a locked rotation (``locked``) the unidentifiable
combination is carried over from the previous sample while the identifiable one is kept from the
data. Optional smoothing fits one rotation to a centred window of samples (the chordal mean, the
MLE of a constant rotation). Samples near the lock are flagged. A sample that :func:`fit` would
not fit (NaN or inf, a reflection, far from a rotation) is reported in ``fit.status`` with NaN
angles, and never enters its neighbours' windows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _args, ambiguity, so3
from ..conventions import Convention, convention
from ._measured import row_status
from .least_squares import FitResult, fit

__all__ = ["SeriesResult", "fit_series"]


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
    stamps = None
    if timestamps is not None:
        stamps = _args.real_array("timestamps", timestamps).astype(np.float64)
        if stamps.shape != (n,):
            raise ValueError(f"timestamps must have one time per matrix: shape ({n},) for {n} matrices, "
                             f"got shape {stamps.shape}")
        if not np.isfinite(stamps).all():
            i = int(np.flatnonzero(~np.isfinite(stamps))[0])
            raise ValueError(f"timestamps[{i}] is {float(stamps[i])!r}; expected finite times")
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
    out = res.angles.copy()
    locked = res.locked if conv.n_axes == 3 else np.zeros(len(m), dtype=bool)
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
