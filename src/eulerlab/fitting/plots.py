"""matplotlib figures: the posterior's corner plot (the ridge along the free combination is visible
near the lock) with the identifiable combination's posterior, and the swing of the outer angles
along a short path past the lock."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import ambiguity
from .posterior import PosteriorResult

__all__ = ["corner_plot", "swing_plot"]


def corner_plot(post: PosteriorResult, path: str | Path, *, degrees: bool = True) -> Path:
    """Corner plot of the three angles plus a panel with the identifiable combination; writes PNG."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    scale = 180 / np.pi if degrees else 1.0
    unit = "deg" if degrees else "rad"
    x = post.samples * scale
    names = [f"a{k + 1} ({unit})" for k in range(3)]
    fig, axes = plt.subplots(3, 4, figsize=(11, 8))
    for i in range(3):
        for j in range(3):
            ax = axes[i, j]
            if j > i:
                ax.axis("off")
            elif i == j:
                ax.hist(x[:, i], bins=60, color="C0", histtype="stepfilled", alpha=0.7)
                ax.axvline(post.mle[i] * scale, color="k", lw=0.8)
            else:
                ax.hist2d(x[:, j], x[:, i], bins=60, cmap="Blues")
            if i == 2:
                ax.set_xlabel(names[j])
            if j == 0 and i > 0:
                ax.set_ylabel(names[i])
    s = post.summary()
    ident = s["identifiable"]
    comb = ambiguity.wrap(post.combination - ident["mean"]) + ident["mean"]
    axes[0, 3].hist(comb * scale, bins=60, color="C1", histtype="stepfilled", alpha=0.8)
    axes[0, 3].set_title(f"{ident['combination']} (identifiable)\nsd {ident['sd'] * scale:.3g} {unit}, "
                         f"ESS {ident['ess']:.0f}", fontsize=9)
    for ax in axes[1:, 3]:
        ax.axis("off")
    axes[1, 3].text(0, 0.5, f"{post.seq}: ridge direction (a1, a3) = "
                            f"({s['ridge']['direction (a1, a3)'][0]:.2f}, {s['ridge']['direction (a1, a3)'][1]:.2f})\n"
                            f"elongation {s['ridge']['elongation']:.3g}\nacceptance {post.acceptance:.2f}",
                    fontsize=9, va="center")
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def swing_plot(t: np.ndarray, angles: np.ndarray, seq: str, path: str | Path, title: str = "") -> Path:
    """The three angles along a path (radians in, degrees plotted); writes PNG."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.8))
    for k in range(3):
        ax.plot(t, np.degrees(angles[:, k]), label=f"a{k + 1}")
    ax.set_xlabel("path parameter (rad along the geodesic)")
    ax.set_ylabel("deg")
    ax.set_title(title or f"{seq}: angles along a path past the lock", fontsize=10)
    ax.legend()
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
