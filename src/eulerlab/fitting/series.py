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


def _smooth(m: np.ndarray, window: int) -> np.ndarray:
    if window < 1 or window % 2 == 0:
        raise ValueError(f"smooth must be an odd window length >= 1, got {window!r}")
    half = window // 2
    finite = np.isfinite(m).all(axis=(1, 2))
    clean = np.where(finite[:, None, None], m, 0.0)
    csum = np.concatenate([np.zeros((1, 3, 3)), np.cumsum(clean, axis=0)])
    idx = np.arange(len(m))
    lo, hi = np.maximum(idx - half, 0), np.minimum(idx + half + 1, len(m))
    out = so3.project(csum[hi] - csum[lo])
    return np.where(finite[:, None, None], out, np.nan)


def fit_series(
    matrices: Any, seq: str | Convention, *, sigma: float | None = None, smooth: int | None = None,
    timestamps: Any | None = None,
) -> SeriesResult:
    """Fit a time-ordered (N, 3, 3) sequence of measured matrices with continuity.

    Args:
        matrices: (N, 3, 3), in time order.
        seq: the convention.
        sigma: entry noise (None: estimated per sample).
        smooth: odd window length for smoothing (None: none).
        timestamps: optional (N,) times, carried along.
    """
    conv = convention(seq)
    m = np.asarray(matrices, dtype=float)
    if m.ndim != 3 or m.shape[1:] != (3, 3):
        raise ValueError(f"matrices must have shape (N, 3, 3), got {m.shape}")
    if smooth is not None:
        m = _smooth(m, smooth)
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
