"""Time series of noisy matrices: fits with continuity through the lock.

Each sample is fitted (:func:`eulerlab.fitting.fit`); then, in time order, each solution is
replaced by the member of its class nearest the previous one (class moves and whole turns), and
where the data cannot tell the sample from a locked rotation (``locked``) the unidentifiable
combination is carried over from the previous sample while the identifiable one is kept from the
data. Optional smoothing fits one rotation to a centred window of samples (the chordal mean, the
MLE of a constant rotation). Samples near the lock are flagged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import ambiguity, so3
from ..conventions import Convention, convention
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
    if window < 1 or window % 2 == 0:
        raise ValueError(f"smooth must be an odd window length >= 1, got {window!r}")
    half = window // 2
    idx = np.arange(n)
    return np.maximum(idx - half, 0), np.minimum(idx + half + 1, n)


def _smooth(m: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray]:
    """The chordal mean of each window, and the estimated entry noise of that mean: the raw
    per-sample noise (from each matrix's distance to SO(3), 6 degrees of freedom) averaged over
    the window and divided by sqrt(samples in it). Estimating the noise after smoothing would
    see almost none and call every near-lock sample identifiable."""
    lo, hi = _window(len(m), window)
    finite = np.isfinite(m).all(axis=(1, 2))
    clean = np.where(finite[:, None, None], m, np.eye(3))
    rss = np.where(finite, np.sum((clean - so3.project(clean)) ** 2, axis=(1, 2)), 0.0)
    csum = np.concatenate([np.zeros((1, 3, 3)), np.cumsum(np.where(finite[:, None, None], m, 0.0), axis=0)])
    cvar = np.concatenate([[0.0], np.cumsum(rss / 6)])
    cnt = np.concatenate([[0], np.cumsum(finite)])
    count = np.maximum(cnt[hi] - cnt[lo], 1)
    out = so3.project(csum[hi] - csum[lo])
    sigma = np.sqrt((cvar[hi] - cvar[lo]) / count) / np.sqrt(count)
    return np.where(finite[:, None, None], out, np.nan), sigma


def fit_series(
    matrices: Any, seq: str | Convention, *, sigma: float | Any | None = None, smooth: int | None = None,
    timestamps: Any | None = None,
) -> SeriesResult:
    """Fit a time-ordered (N, 3, 3) sequence of measured matrices with continuity.

    Args:
        matrices: (N, 3, 3), in time order.
        seq: the convention.
        sigma: entry noise of the measured samples, scalar or (N,) (None: estimated per sample). With ``smooth``
            the smoothed samples are fitted with sigma / sqrt(samples in the window).
        smooth: odd window length for smoothing (None: none).
        timestamps: optional (N,) times, carried along.
    """
    conv = convention(seq)
    m = np.asarray(matrices, dtype=float)
    if m.ndim != 3 or m.shape[1:] != (3, 3):
        raise ValueError(f"matrices must have shape (N, 3, 3), got {m.shape}")
    if smooth is not None:
        m, noise = _smooth(m, smooth)
        if sigma is None:
            sigma = np.where(noise > 0, noise, np.finfo(float).tiny)
        else:
            lo, hi = _window(len(m), smooth)
            sigma = np.asarray(sigma, dtype=float) / np.sqrt(hi - lo)
    res = fit(m, conv, sigma=sigma)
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
    stamps = None if timestamps is None else np.asarray(timestamps, dtype=float)
    return SeriesResult(conv.seq, out, locked.copy(), res, stamps)
