"""Study: robust losses for vector observations with gross outliers.

2,000 attitudes, each observed through 10 directions with noise sigma = 0.01 rad per component; in
the contaminated data one direction of every row (10%) is replaced by a random one (a magnetic
disturbance, a misidentified star). The attitude error (the angle of R_true^T R_hat) of plain least
squares, Huber and Cauchy fits (sigma estimated, not given) is compared with least squares on the
clean data. The robust fits must stay within 1.5x of the clean error while least squares degrades,
and the outliers' final loss weights must be small. Writes ``robust_study.csv`` and
``robust_study.png``.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from eulerlab import so3
from eulerlab.fitting import fit_vectors

#: the module's study fixture runs once per session: its tests stay on one xdist worker
pytestmark = pytest.mark.xdist_group("robust-study")

N, K, SIGMA = 2000, 10, 0.01


def _attitude_error_deg(truth: np.ndarray, est: np.ndarray) -> np.ndarray:
    return np.degrees(so3.geodesic_distance(truth, est))


@pytest.fixture(scope="module")
def study(study_out: Path) -> dict[str, dict[str, float]]:
    rng = np.random.default_rng(42)
    rot = Rotation.random(N, random_state=42).as_matrix()
    true = rng.normal(size=(N, K, 3))
    true /= np.linalg.norm(true, axis=2, keepdims=True)
    reference = np.einsum("nij,nkj->nki", rot, true)
    clean = true + SIGMA * rng.normal(size=true.shape)
    dirty = clean.copy()
    outlier = np.zeros((N, K), dtype=bool)
    outlier[np.arange(N), rng.integers(0, K, N)] = True
    dirty[outlier] = rng.normal(size=(N, 3))
    runs = {"least squares, clean": (clean, "l2"), "least squares, 10% outliers": (dirty, "l2"),
            "huber, 10% outliers": (dirty, "huber"), "cauchy, 10% outliers": (dirty, "cauchy")}
    rows, errors = {}, {}
    for name, (data, loss) in runs.items():
        res = fit_vectors(data, reference, "ZYX", loss=loss)
        err = _attitude_error_deg(rot, res.rotation)
        errors[name] = err
        rows[name] = {"rms_deg": float(np.sqrt(np.mean(err**2))), "median_deg": float(np.median(err)),
                      "max_deg": float(err.max()), "sigma_median": float(np.median(res.sigma)),
                      "outlier_weight_median": float(np.median(res.loss_weights[outlier])),
                      "inlier_weight_median": float(np.median(res.loss_weights[~outlier]))}
    with open(study_out / "robust_study.csv", "w") as fh:
        keys = list(next(iter(rows.values())))
        fh.write("fit," + ",".join(keys) + "\n")
        for name, r in rows.items():
            fh.write(f"{name}," + ",".join(f"{r[k]:.6g}" for k in keys) + "\n")
    fig, ax = plt.subplots(figsize=(7, 4))
    bins = np.geomspace(0.01, 90, 60)
    for name, err in errors.items():
        ax.hist(err, bins=bins, histtype="step", label=f"{name} (RMS {rows[name]['rms_deg']:.2f} deg)")
    ax.set(xscale="log", xlabel="attitude error (deg)", ylabel="rows",
           title=f"{N} attitudes, {K} directions each, sigma = {SIGMA} rad")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(study_out / "robust_study.png", dpi=110)
    plt.close(fig)
    return rows


@pytest.mark.parametrize("loss", ["huber", "cauchy"])
def test_robust_fits_stay_close_to_the_clean_error(study: dict[str, dict[str, float]], loss: str) -> None:
    clean = study["least squares, clean"]["rms_deg"]
    robust = study[f"{loss}, 10% outliers"]["rms_deg"]
    assert robust <= 1.5 * clean, f"{loss}: RMS error {robust:.3f} deg with outliers vs {clean:.3f} clean (> 1.5x)"
    r = study[f"{loss}, 10% outliers"]
    inlier_floor = {"huber": 0.9, "cauchy": 0.7}[loss]  # Cauchy discounts every residual a little
    assert r["outlier_weight_median"] < 0.2 and r["inlier_weight_median"] > inlier_floor, r
    assert math.isclose(r["sigma_median"], SIGMA, rel_tol=0.15), f"robust sigma {r['sigma_median']:.4f} vs {SIGMA}"


def test_least_squares_degrades(study: dict[str, dict[str, float]]) -> None:
    clean = study["least squares, clean"]["rms_deg"]
    dirty = study["least squares, 10% outliers"]["rms_deg"]
    assert dirty > 5 * clean, f"least squares with outliers {dirty:.3f} deg vs clean {clean:.3f}: expected far worse"
