"""Study: the estimator's spread against the Cramér–Rao bound across the middle angle.

With i.i.d. Gaussian entry noise sigma the tangent-space Fisher information is (2 / sigma^2) I, so
for a Tait–Bryan sequence sd(a2) = sigma / sqrt(2) and sd(a1) = sd(a3) = sigma / (sqrt(2) cos a2).
Where the linearisation holds (cos a2 >> sigma) the empirical spread of the fitted angles must be
within 7% of the bound, and the reported standard errors must match the spread. Writes
``crb_efficiency.csv`` and ``crb_efficiency.png``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import eulerlab
from eulerlab import ambiguity
from eulerlab.fitting import fit

#: the module's study fixture runs once per session: its tests stay on one xdist worker
pytestmark = pytest.mark.xdist_group("crb-efficiency")

SIGMA = 0.01
N = 3000
MIDDLES = [0.0, 0.3, 0.6, 0.9, 1.2, 1.4, 1.5]
SEQ = "ZYX"


def _study(middle: float, seed: int) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    truth = np.array([0.7, middle, -1.1])
    m = eulerlab.compose(truth, SEQ) + SIGMA * rng.standard_normal((N, 3, 3))
    res = fit(m, SEQ, sigma=SIGMA)
    err = ambiguity.wrap(res.angles - truth)
    crb = np.array([1 / math.cos(middle), 1.0, 1 / math.cos(middle)]) * SIGMA / math.sqrt(2)
    spread = err.std(axis=0)
    return {"middle": middle, **{f"ratio_a{i + 1}": float(spread[i] / crb[i]) for i in range(3)},
            **{f"reported_over_spread_a{i + 1}": float(res.stderr[:, i].mean() / spread[i]) for i in range(3)},
            "converged": float(res.converged.mean())}


@pytest.fixture(scope="module")
def table(study_out: Path) -> list[dict[str, float]]:
    rows = [_study(mid, seed) for seed, mid in enumerate(MIDDLES)]
    keys = list(rows[0])
    with open(study_out / "crb_efficiency.csv", "w") as fh:
        fh.write(",".join(keys) + "\n")
        for r in rows:
            fh.write(",".join(f"{r[k]:.5f}" for k in keys) + "\n")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    for i, style in ((1, "o-"), (2, "s-"), (3, "^--")):
        ax.plot(MIDDLES, [r[f"ratio_a{i}"] for r in rows], style, label=f"a{i}: spread / CRB")
    ax.axhspan(0.93, 1.07, color="0.9", label="within 7%")
    ax.set_xlabel("middle angle a2 (rad); lock at pi/2 = 1.571")
    ax.set_ylabel("empirical sd / Cramér–Rao bound")
    ax.set_title(f"{SEQ}, sigma = {SIGMA}, {N} fits per point")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(study_out / "crb_efficiency.png", dpi=120)
    plt.close(fig)
    return rows


LINEAR = [m for m in MIDDLES if math.cos(m) > 10 * SIGMA]  # where the linearisation holds


@pytest.mark.parametrize("quantity, label", [("ratio", "spread / CRB"), ("reported_over_spread", "reported / spread")],
                         ids=["spread-vs-crb", "reported-vs-spread"])
@pytest.mark.parametrize("middle", LINEAR, ids=lambda m: f"a2={m}")
def test_within_7_percent(table: list[dict[str, float]], middle: float, quantity: str, label: str) -> None:
    row = next(r for r in table if r["middle"] == middle)
    assert row["converged"] == 1.0, f"a2 = {middle}: {1 - row['converged']:.1%} of the fits did not converge"
    for i in (1, 2, 3):
        ratio = row[f"{quantity}_a{i}"]
        assert abs(ratio - 1) < 0.07, f"a{i} at a2 = {middle}: {label} = {ratio:.3f}, expected 1 +- 0.07"
