"""matplotlib figures: the posterior's corner plot (the ridge along the free combination is visible
near the lock) with the identifiable combination's posterior, and the swing of the outer angles
along a short path past the lock."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import ambiguity
from .._extras import pyplot
from ..io import save_figure
from ._results import PosteriorResult, SeriesResult

__all__ = ["corner_plot", "series_plot", "swing_plot"]


def corner_plot(post: PosteriorResult, path: str | Path, *, degrees: bool = True,
                truth: ArrayLike | None = None) -> Path:
    """Corner plot of the three angles plus a panel with the identifiable combination; writes PNG.

    Each histogram marks the maximum-likelihood value (black) and the 95% interval (dashed), and,
    given ``truth``, the true value (red; a red cross on the pair panels); a key in the figure says
    which line is which.

    Args:
        post: a posterior (:func:`~eulerlab.fitting.posterior`).
        path: the PNG to write.
        degrees: plot degrees (default) or radians.
        truth: (3,) the true angles in radians (a simulation's), or None.

    Returns:
        The path written.

    Raises:
        MissingLibrary: matplotlib is not installed (the ``plots`` extra).
        OSError: the path cannot be written.

    Examples:
        >>> import tempfile, pathlib, eulerlab
        >>> from eulerlab.fitting import corner_plot, posterior
        >>> post = posterior(eulerlab.compose([0.4, 1.5, -0.7], "ZYX"), "ZYX", sigma=0.01, method="exact", seed=0)
        >>> corner_plot(post, pathlib.Path(tempfile.mkdtemp()) / "corner.png").name
        'corner.png'
    """
    plt = pyplot()

    scale = 180 / np.pi if degrees else 1.0
    unit = "deg" if degrees else "rad"
    x = post.samples * scale
    s = post.summary()
    ident = s["identifiable"]
    mean = ident["mean"]

    def near_mean(comb: ArrayLike) -> np.ndarray:  # a1 + kappa a3 on the branch of the samples' mean
        out: np.ndarray = (ambiguity.wrap(np.asarray(comb) - mean) + mean) * scale
        return out

    true = true_comb = None
    if truth is not None:
        t3 = np.asarray(truth, dtype=float).reshape(3)
        true = t3 * scale
        true_comb = float(near_mean(t3[0] + post.kappa * t3[2]))
    names = [f"a{k + 1} ({unit})" for k in range(3)]
    fig, axes = plt.subplots(3, 4, figsize=(11, 8))
    for i in range(3):
        for j in range(3):
            ax = axes[i, j]
            if j > i:
                ax.axis("off")
            elif i == j:
                ax.hist(x[:, i], bins=60, color="C0", histtype="stepfilled", alpha=0.7)
                _marks(ax, post.mle[i] * scale, np.asarray(s["angles"][i]["interval"]) * scale,
                       None if true is None else true[i])
            else:
                ax.hist2d(x[:, j], x[:, i], bins=60, cmap="Blues")
                if true is not None:
                    ax.plot(true[j], true[i], "+", color="C3", ms=10, mew=1.5)
            if i == 2:
                ax.set_xlabel(names[j])
            if j == 0 and i > 0:
                ax.set_ylabel(names[i])
    axes[0, 3].hist(near_mean(post.combination), bins=60, color="C1", histtype="stepfilled", alpha=0.8)
    _marks(axes[0, 3], float(near_mean(post.mle[0] + post.kappa * post.mle[2])), np.asarray(ident["interval"]) * scale,
           true_comb)
    axes[0, 3].set_title(f"{ident['combination']} (identifiable)\nsd {ident['sd'] * scale:.3g} {unit}, "
                         f"ESS {ident['ess']:.0f}", fontsize=9)
    for ax in axes[1:, 3]:
        ax.axis("off")
    axes[1, 3].text(0, 0.5, f"{post.seq}: ridge direction (a1, a3) = "
                            f"({s['ridge']['direction (a1, a3)'][0]:.2f}, {s['ridge']['direction (a1, a3)'][1]:.2f})\n"
                            f"elongation {s['ridge']['elongation']:.3g}\nacceptance {post.acceptance:.2f}",
                    fontsize=9, va="center")
    key = [plt.Line2D([], [], color="k", lw=0.9, label="maximum likelihood"),
           plt.Line2D([], [], color="k", lw=0.9, ls="--", label="95% interval (posterior)")]
    if true is not None:
        key.append(plt.Line2D([], [], color="C3", lw=1.4, marker="+", ms=8, label="truth"))
    axes[2, 3].legend(handles=key, loc="center left", frameon=False, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, dpi=100)


def _marks(ax: Any, mle: float, interval: np.ndarray, truth: float | None) -> None:
    """A histogram's marks: the maximum likelihood (black), the 95% interval (dashed), the truth (red)."""
    ax.axvline(mle, color="k", lw=0.9)
    for edge in interval:
        ax.axvline(float(edge), color="k", lw=0.9, ls="--")
    if truth is not None:
        ax.axvline(truth, color="C3", lw=1.4)


def swing_plot(t: np.ndarray, angles: np.ndarray, seq: str, path: str | Path, title: str = "") -> Path:
    """The three angles along a path (radians in, degrees plotted); writes PNG.

    Args:
        t: (N,) the path parameter (radians of rotation along it).
        angles: (N, 3) the angles along the path, radians.
        seq: the convention, for the labels.
        path: the PNG to write.
        title: the figure's title.

    Returns:
        The path written.

    Raises:
        MissingLibrary: matplotlib is not installed (the ``plots`` extra).
        OSError: the path cannot be written.

    Examples:
        >>> import tempfile, pathlib, numpy as np
        >>> from eulerlab.fitting import swing_plot
        >>> t = np.linspace(-0.1, 0.1, 50)
        >>> angles = np.column_stack([np.sign(t), np.pi / 2 - np.abs(t), -np.sign(t)])
        >>> swing_plot(t, angles, "ZYX", pathlib.Path(tempfile.mkdtemp()) / "swing.png").suffix
        '.png'
    """
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7, 3.8))
    for k in range(3):
        ax.plot(t, np.degrees(angles[:, k]), label=f"a{k + 1}")
    ax.set_xlabel("path parameter (rad along the geodesic)")
    ax.set_ylabel("deg")
    ax.set_title(title or f"{seq}: angles along a path past the lock", fontsize=10)
    ax.legend()
    fig.tight_layout()
    return save_figure(fig, path, dpi=100)


def series_plot(series: SeriesResult, path: str | Path, *, truth: np.ndarray | None = None, title: str = "") -> Path:
    """The fitted angles of a series against time (near-lock samples shaded, ``truth`` (N, 3)
    radians dotted) and, below, the identifiable combination at the lock the series passes
    (fit minus truth when ``truth`` is given); writes PNG.

    Args:
        series: a fitted series (:func:`~eulerlab.fitting.fit_series`).
        path: the PNG to write.
        truth: (N, 3) true angles, radians, to draw beside the fit (None: none).
        title: the figure's title.

    Returns:
        The path written.

    Raises:
        MissingLibrary: matplotlib is not installed (the ``plots`` extra).
        OSError: the path cannot be written.

    Examples:
        >>> import tempfile, pathlib, numpy as np, eulerlab
        >>> from eulerlab.fitting import fit_series, series_plot
        >>> truth = np.column_stack([np.zeros(20), np.linspace(1.3, 1.8, 20), np.zeros(20)])
        >>> series = fit_series(eulerlab.compose(truth, "ZYX"), "ZYX")
        >>> series_plot(series, pathlib.Path(tempfile.mkdtemp()) / "series.png", truth=truth).suffix
        '.png'
    """
    plt = pyplot()

    a = series.angles
    t = series.timestamps if series.timestamps is not None else np.arange(len(a))
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 5), sharex=True, height_ratios=(2, 1))
    for k in range(a.shape[1]):
        axes[0].plot(t, np.degrees(a[:, k]), label=f"a{k + 1} (fit)")
        if truth is not None:
            axes[0].plot(t, np.degrees(truth[:, k]), "k:", lw=0.8)
    lo, hi = axes[0].get_ylim()
    axes[0].fill_between(t, lo, hi, where=series.near_lock, color="0.88", label="near lock", zorder=0)
    axes[0].set_ylim(lo, hi)
    axes[0].set_ylabel("deg")
    axes[0].legend(fontsize=7, ncol=4)
    if a.shape[1] == 3:
        i = int(np.argmin(series.fit.lock_distance)) if series.fit.lock_distance.size else 0
        kappa = float(ambiguity.identifiable_sign(series.fit.angles[i, 1], series.seq))
        name = "a1 + a3" if kappa > 0 else "a1 - a3"
        comb = a[:, 0] + kappa * a[:, 2]
        if truth is not None:
            comb = ambiguity.wrap(comb - (truth[:, 0] + kappa * truth[:, 2]))
            name += ": fit - truth"
        axes[1].plot(t, np.degrees(comb), color="C4", label=name)
        axes[1].legend(fontsize=7)
    axes[1].set_ylabel("deg")
    axes[1].set_xlabel("t (s)" if series.timestamps is not None else "sample")
    fig.suptitle(title or f"{series.seq}: fitted series", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path, dpi=100)

