"""matplotlib figure of :class:`~eulerlab.properties.LockProfile` data (:func:`lock_profile_plot`):
round-trip error against distance to the lock, every convention overlaid on one set of axes."""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .._extras import pyplot
from ..io import save_figure
from ._lock_profile import LockProfile

__all__ = ["lock_profile_plot"]

_FLOOR = 1e-18  # errors of exactly 0 are drawn here (log axes)
_TOP = 10.0  # failures (raised, NaN, inf) are drawn here, as red crosses
_AT_LOCK = 1e-19  # distance 0 (an exact lock) is drawn here, labelled "0"


def lock_profile_plot(profiles: Sequence[LockProfile], path: str | Path, *, title: str = "",
                      tolerance: float = 1e-6, precision: float = 4e-15, ncols: int | None = None,
                      failing: Mapping[str, str] | None = None) -> Path:
    """Write a PNG of every profile on one log-log set of axes: per convention the worst error at
    each distance from the lock (a line), the round-trip ``tolerance`` (dashed red), the
    ``precision`` target (dotted) and failed calls (crosses at the top).

    A convention whose worst error is above ``tolerance`` is drawn in red, one above ``precision``
    in orange, each named in the legend with its worst error (``ncols`` legend columns; default
    one, two past 12 entries); those
    within ``precision`` are thin grey lines under one legend entry, so the conventions that need
    a look stand out however many are drawn.

    Args:
        profiles: one or more :class:`~eulerlab.properties.LockProfile` s.
        path: the PNG to write.
        title: the figure's title.
        tolerance: the round-trip tolerance drawn (dashed).
        precision: the precision target drawn (dotted).
        ncols: legend columns (None: one, two past 12 entries).
        failing: convention -> what the check's table says fails there (``"precision: 1e-12"``):
            such a convention is drawn in colour and named with it even where its profile stays
            within the precision target (the profile's rotations are not the table's samples), so
            the figure never calls fine what the table calls failing.

    Returns:
        The path written.

    Raises:
        ValueError: no profile.
        MissingLibrary: matplotlib is not installed (the ``plots`` extra).

    Examples:
        >>> import tempfile, pathlib
        >>> from eulerlab.properties import load_target, lock_profile, lock_profile_plot
        >>> profile = lock_profile(load_target("eulerlab", isolate=False), "ZYX")
        >>> lock_profile_plot([profile], pathlib.Path(tempfile.mkdtemp()) / "lock.png").name
        'lock.png'
    """
    plt = pyplot()

    if len(profiles) == 0:
        raise ValueError("lock_profile_plot needs at least one profile")
    fig, ax = plt.subplots(figsize=(8.0, 4.6))
    failing = dict(failing or {})
    fails = [p for p in profiles if p.worst() > tolerance]
    imprecise = [p for p in profiles if precision < p.worst() <= tolerance or
                 (p.worst() <= precision and p.seq in failing)]
    fine = [p for p in profiles if p.worst() <= precision and p.seq not in failing]
    shades = {id(p): plt.get_cmap("autumn")(k / max(len(fails), 1) * 0.6) for k, p in enumerate(fails)}
    shades |= {id(p): plt.get_cmap("Wistia")(0.4 + k / max(len(imprecise), 1) * 0.6)
               for k, p in enumerate(imprecise)}
    failed_calls = False
    for p in sorted(profiles, key=LockProfile.worst):  # the worst drawn last, on top
        x = np.where(p.distance > 0, p.distance, _AT_LOCK)
        finite = np.isfinite(p.error)
        y = np.clip(np.where(finite, p.error, _TOP), _FLOOR, _TOP)
        grid = np.unique(x)
        worst = np.array([y[x == g].max() for g in grid])
        if id(p) in shades:
            table = f" here; the table: {failing[p.seq]}" if p.seq in failing else ""
            ax.plot(grid, worst, color=shades[id(p)], lw=1.6, marker="o", ms=2.5,
                    label=f"{p.seq}: worst {p.worst():.2g}{table}", zorder=3)
        else:
            ax.plot(grid, worst, color="0.65", lw=0.8, zorder=2,
                    label=f"{len(fine)} within the precision target" + (", here and in the table" if failing else "")
                    if p is fine[0] else None)
        if (~finite).any():
            ax.scatter(x[~finite], y[~finite], s=28, color="C3", marker="x", lw=1.2, zorder=4,
                       label=None if failed_calls else "raised or non-finite")
            failed_calls = True
    ax.axhline(tolerance, color="C3", lw=0.9, ls="--", label=f"round-trip tolerance {tolerance:g}")
    ax.axhline(precision, color="0.3", lw=0.9, ls=":", label=f"precision target {precision:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(_FLOOR / 3, _TOP * 5)
    ax.set_xlim(_AT_LOCK / 3, 3.0)
    ax.set_xticks([_AT_LOCK, 1e-15, 1e-10, 1e-5, 1.0], ["0", "1e-15", "1e-10", "1e-5", "1"])
    ax.set_xlabel("distance to the lock (rad)")
    ax.set_ylabel("worst max |R' - R|")
    entries = len(ax.get_legend_handles_labels()[1])
    ax.legend(fontsize=7, ncols=ncols or (2 if entries > 12 else 1), loc="center left", bbox_to_anchor=(1.01, 0.5),
              frameon=False)
    text = title or (f"{profiles[0].target}: round-trip error against distance to the lock, "
                     f"{len(profiles)} convention(s): {len(fails)} above the tolerance, {len(imprecise)} above "
                     "the precision target only" + (", here or in the table" if failing else ""))
    ax.set_title(textwrap.fill(text, 90), fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, dpi=90)
