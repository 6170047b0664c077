"""Study: robust losses for measured matrices with one glitched entry in each.

2,000 random rotations measured with entry noise sigma = 0.002; in the contaminated data one entry
of every matrix (1 of 9: 11% of the numbers) is off by 10 to 60 sigma (0.02 .. 0.12; much more and
the matrix is no longer near a rotation, and ``fit`` reports the row "far from a rotation" instead
of fitting it). Compared: least squares on the clean and on the contaminated data, Huber and Cauchy
(sigma estimated, not given), and the best any estimator can do when it knows which entry is bad:
the Cramér–Rao bound of the other 8 entries (sigma^2 tr(F^-1), F their Fisher information).
Reported per outlier size (10-20, 20-60 sigma): the gross ones (>= 20 sigma) are where the 1.5x
target is asserted. Cauchy redescends and stays within 1.5x of the clean error; Huber's influence
is bounded but not zero, and with only 9 numbers per matrix one outlier still costs it ~1.8x.

Where a rotation is close to a signed permutation (an axis-aligned attitude), a small turn moves
only two entries, so "entry A is off by d" and "entry B is off by -d, the attitude turned by d"
explain the data equally well: no estimator can tell which; those rows show up as the study's
largest errors (a few degrees).

Writes ``robust_matrix_study.csv`` and ``robust_matrix_study.png``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from eulerlab import so3
from eulerlab.fitting import fit

#: the module's study fixture runs once per session: its tests stay on one xdist worker
pytestmark = pytest.mark.xdist_group("robust-matrix-study")

N, SIGMA = 2000, 0.002
BANDS = {"10-20 sigma": (10, 20), "20-60 sigma": (20, 60)}


@pytest.fixture(scope="module")
def study(study_out: Path) -> dict[str, dict[str, float]]:
    rng = np.random.default_rng(7)
    rot = Rotation.random(N, random_state=7).as_matrix()
    clean = rot + SIGMA * rng.normal(size=rot.shape)
    dirty = clean.copy()
    i, j = rng.integers(0, 3, N), rng.integers(0, 3, N)
    size = rng.uniform(10, 60, N)
    dirty[np.arange(N), i, j] += rng.choice([-1.0, 1.0], N) * size * SIGMA
    # the bound: the Fisher information of the 8 good entries, J_k = R hat(e_k)
    jk = np.einsum("nij,kjl->knil", rot, so3.hat(np.eye(3)))
    good = np.ones((N, 3, 3))
    good[np.arange(N), i, j] = 0
    info = np.einsum("nij,knij,lnij->nkl", good, jk, jk)
    bound = np.degrees(SIGMA * np.sqrt(np.trace(np.linalg.inv(info), axis1=1, axis2=2)))
    rows: dict[str, dict[str, float]] = {}
    errors = {}
    for name, data, loss in (("least squares, clean", clean, "l2"), ("least squares, outliers", dirty, "l2"),
                             ("huber, outliers", dirty, "huber"), ("cauchy, outliers", dirty, "cauchy")):
        res = fit(data, "ZYX", loss=loss)
        assert (res.status == "ok").all(), f"{name}: rows not fitted: {sorted(set(res.status))}"
        err = np.degrees(so3.geodesic_distance(rot, res.rotation))
        errors[name] = err
        row = {"rms_deg": float(np.sqrt(np.mean(err**2))), "median_deg": float(np.median(err)),
               "max_deg": float(err.max()), "sigma_median": float(np.median(res.sigma)),
               "converged": float(res.converged.mean())}
        for band, (lo, hi) in BANDS.items():
            sel = (size >= lo) & (size < hi)
            row[f"rms_deg {band}"] = float(np.sqrt(np.mean(err[sel] ** 2)))
        if loss != "l2":
            row["outlier_weight_median"] = float(np.median(res.loss_weights[np.arange(N), i, j]))
            row["inlier_weight_median"] = float(np.median(res.loss_weights[good > 0].reshape(-1)))
        rows[name] = row
    rows["bound: 8 good entries known"] = {"rms_deg": float(np.sqrt(np.mean(bound**2))), **{
        f"rms_deg {band}": float(np.sqrt(np.mean(bound[(size >= lo) & (size < hi)] ** 2)))
        for band, (lo, hi) in BANDS.items()}}
    with open(study_out / "robust_matrix_study.csv", "w") as fh:
        fh.write("fit,quantity,value\n")
        for name, r in rows.items():
            for key, value in r.items():
                fh.write(f"{name},{key},{value:.6g}\n")
    fig, ax = plt.subplots(figsize=(7, 4))
    bins = np.geomspace(0.005, 10, 60)
    for name, err in errors.items():
        ax.hist(err, bins=bins, histtype="step", label=f"{name} (RMS {rows[name]['rms_deg']:.3f} deg)")
    ax.axvline(rows["bound: 8 good entries known"]["rms_deg"], color="k", ls=":", lw=1,
               label="RMS bound, bad entry known")
    ax.set(xscale="log", xlabel="attitude error (deg)", ylabel="matrices",
           title=f"{N} matrices, sigma = {SIGMA}, one entry off by 10-60 sigma")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(study_out / "robust_matrix_study.png", dpi=110)
    plt.close(fig)
    return rows


def test_cauchy_stays_within_1_5x_of_the_clean_error(study: dict[str, dict[str, float]]) -> None:
    clean = study["least squares, clean"]["rms_deg"]
    gross = study["cauchy, outliers"]["rms_deg 20-60 sigma"]
    assert gross <= 1.5 * clean, f"cauchy: RMS {gross:.4f} deg with outliers >= 20 sigma vs {clean:.4f} clean"


@pytest.mark.parametrize("loss", ["huber", "cauchy"])
def test_robust_fits_beat_least_squares_and_find_the_outliers(study: dict[str, dict[str, float]],
                                                                loss: str) -> None:
    r, ls = study[f"{loss}, outliers"], study["least squares, outliers"]
    assert r["rms_deg"] < ls["rms_deg"] / 4, f"{loss} {r['rms_deg']:.4f} deg vs least squares {ls['rms_deg']:.4f}"
    assert r["converged"] == 1.0, f"{loss}: {r['converged']:.4f} of the rows converged, expected all"
    assert r["outlier_weight_median"] < 0.1 and r["inlier_weight_median"] > 0.9, r
    # sigma from the median |entry| of 9, one of them bad: the median of the 8 good ones' 9 is their 56th
    # percentile, so the estimate runs high (more so for Huber, whose fit the outlier still pulls)
    ratio = r["sigma_median"] / SIGMA
    assert 0.95 < ratio < 1.3, f"{loss}: sigma estimate {r['sigma_median']:.5f} vs the true {SIGMA} ({ratio:.3f}x)"
    bound = study["bound: 8 good entries known"]["rms_deg"]
    assert r["rms_deg"] >= bound, f"{loss}: {r['rms_deg']:.4f} deg beats the Cramér–Rao bound {bound:.4f}?"


def test_least_squares_degrades(study: dict[str, dict[str, float]]) -> None:
    clean = study["least squares, clean"]["rms_deg"]
    dirty = study["least squares, outliers"]["rms_deg"]
    assert dirty > 5 * clean, f"least squares with outliers {dirty:.4f} deg vs clean {clean:.4f}: expected far worse"
