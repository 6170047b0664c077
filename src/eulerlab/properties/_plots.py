"""matplotlib figure of :class:`~eulerlab.properties.LockProfile` data (:func:`lock_profile_plot`):
round-trip error against distance to the lock, one panel per convention."""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..io import save_figure
from ._lock_profile import LockProfile

__all__ = ["lock_profile_plot"]

_FLOOR = 1e-18  # errors of exactly 0 are drawn here (log axes)
_TOP = 10.0  # failures (raised, NaN, inf) are drawn here, as red crosses
_AT_LOCK = 1e-19  # distance 0 (an exact lock) is drawn here, labelled "0"


def lock_profile_plot(profiles: Sequence[LockProfile], path: str | Path, *, title: str = "",
                      tolerance: float = 1e-6, precision: float = 4e-15, ncols: int = 6) -> Path:
    """Write a PNG with one log-log panel per profile: every input's error (dots), the worst per
    distance (line), the round-trip ``tolerance`` (dashed red), the ``precision`` target (dotted)
    and failed calls (crosses at the top)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    n = len(profiles)
    if n == 0:
        raise ValueError("lock_profile_plot needs at least one profile")
    cols = min(ncols, n)
    rows = math.ceil(n / cols)
    width = max(2.6 * cols + 1.2, 7.0)
    fig, axes = plt.subplots(rows, cols, figsize=(width, 2.3 * rows + 1.0), squeeze=False,
                             sharex=True, sharey=True)
    for ax, p in zip(axes.flat, profiles):
        x = np.where(p.distance > 0, p.distance, _AT_LOCK)
        finite = np.isfinite(p.error)
        y = np.clip(np.where(finite, p.error, _TOP), _FLOOR, _TOP)
        ax.scatter(x[finite], y[finite], s=5, color="C0", alpha=0.45, lw=0)
        if (~finite).any():
            ax.scatter(x[~finite], y[~finite], s=18, color="C3", marker="x", lw=1)
        grid = np.unique(x)
        worst = [y[x == g].max() for g in grid]
        ax.plot(grid, worst, color="C0", lw=1)
        ax.axhline(tolerance, color="C3", lw=0.8, ls="--")
        ax.axhline(precision, color="0.4", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(_FLOOR / 3, _TOP * 5)
        ax.set_xlim(_AT_LOCK / 3, 3.0)
        ax.set_xticks([_AT_LOCK, 1e-15, 1e-10, 1e-5, 1.0], ["0", "1e-15", "1e-10", "1e-5", "1"], fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
        status = "fails" if p.worst() > tolerance else "ok"
        ax.set_title(f"{p.seq}: worst {p.worst():.1g} ({status})", fontsize=8,
                     color="C3" if status == "fails" else "black")
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("distance to the lock (rad)", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("max |R' - R|", fontsize=8)
    text = title or (f"{profiles[0].target}: round-trip error against distance to the lock (dashed: round-trip "
                     f"tolerance {tolerance:g}; dotted: precision target {precision:g}; crosses: raised or non-finite)")
    fig.suptitle(textwrap.fill(text, int(width * 14)), fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, dpi=90)

