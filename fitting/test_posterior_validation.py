"""Study: the emcee posterior against an independent exact reference, at, near and away from the
lock. The reference is self-normalised importance sampling of the exact density
exp(tr(M^T R) / sigma^2) (Haar prior) from a wide Gaussian in the tangent space at the MLE, mapped
to angles the same way. The widths of the identifiable combination and of the middle angle must
agree within 5% (emcee) and 3% (the exact sampler, ``method="exact"``), and emcee's draws must pass a
two-sample test against the exact sampler's. Writes ``posterior_validation.csv`` and
``posterior_exact_sampler.csv``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import eulerlab
from eulerlab import ambiguity, so3
from eulerlab.fitting import posterior

#: the module's study fixture runs once per session: its tests stay on one xdist worker
pytestmark = pytest.mark.xdist_group("posterior-validation")

SIGMA = 0.01
CASES = {"at-lock": math.pi / 2, "near-lock": math.pi / 2 - 0.01, "away": 0.5}


def _reference(m: np.ndarray, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, int]:
    r_hat = so3.project(m)
    mle = eulerlab.decompose(r_hat, "ZYX")
    s = 1.5 * SIGMA / math.sqrt(2)
    w = rng.normal(0, s, (n, 3))
    theta = np.linalg.norm(w, axis=1)
    r = r_hat @ so3.exp(w)
    log_p = np.sum(m * r, axis=(1, 2)) / SIGMA**2 + 2 * np.log(np.sinc(theta / (2 * math.pi)))
    log_q = -np.sum(w * w, axis=1) / (2 * s * s)
    lw = log_p - log_q
    wt = np.exp(lw - lw.max())
    wt /= wt.sum()
    a = ambiguity.nearest(eulerlab.decompose(r, "ZYX"), "ZYX", np.broadcast_to(mle, (n, 3)))
    kappa = ambiguity.identifiable_sign(mle[1], "ZYX")
    return a, wt, int(kappa)


def _weighted_sd(x: np.ndarray, wt: np.ndarray) -> float:
    mean = float(np.angle(np.sum(wt * np.exp(1j * x))))
    d = ambiguity.wrap(x - mean)
    return float(np.sqrt(np.sum(wt * d * d)))


def _write_rows(path: Path, rows: dict[str, dict[str, float]]) -> None:
    """One CSV line per case, one column per quantity."""
    keys = list(next(iter(rows.values())))
    with open(path, "w") as fh:
        fh.write("case," + ",".join(keys) + "\n")
        for name, r in rows.items():
            fh.write(name + "," + ",".join(f"{r[k]:.6g}" for k in keys) + "\n")


@pytest.fixture(scope="module")
def study(study_out: Path) -> dict[str, dict[str, dict[str, float]]]:
    """Per case, one noisy matrix, one importance-sampling reference of 400,000 draws and the three
    samplers against it: emcee (40,000 samples), the exact sampler (``method="exact"``, 200,000) and
    a two-sample Kolmogorov-Smirnov test of the exact sampler's draws against emcee's, thinned to
    about independent draws (2 tau apart). ``{"emcee": rows, "exact": rows}``, each written to its CSV."""
    from scipy.stats import ks_2samp

    emcee_rows, exact_rows = {}, {}
    for i, (name, mid) in enumerate(CASES.items()):
        rng = np.random.default_rng(100 + i)
        m = eulerlab.compose([0.4, mid, -0.8], "ZYX") + SIGMA * rng.standard_normal((3, 3))
        chain = posterior(m, "ZYX", sigma=SIGMA, n_samples=40_000, seed=i)
        exact = posterior(m, "ZYX", sigma=SIGMA, n_samples=200_000, seed=i, method="exact")
        a, wt, kappa = _reference(m, 400_000, rng)
        middle, combination = _weighted_sd(a[:, 1], wt), _weighted_sd(a[:, 0] + kappa * a[:, 2], wt)
        summary = chain.summary()
        emcee_rows[name] = {
            "middle_sampler": summary["angles"][1]["sd"], "middle_exact": middle,
            "combination_sampler": summary["identifiable"]["sd"], "combination_exact": combination,
            "ess_combination": chain.combination_ess, "ess_middle": float(chain.ess[1]),
            "reference_ess": float(1 / np.sum(wt**2)),
        }
        thin = int(np.ceil(2 * max(chain.tau.max(), chain.combination_tau)))
        steps = chain.samples.reshape(-1, chain.n_walkers, 3)[::thin].reshape(-1, 3)
        s = exact.summary()
        exact_rows[name] = {
            "middle_ratio": s["angles"][1]["sd"] / middle,
            "combination_ratio": s["identifiable"]["sd"] / combination,
            "acceptance": exact.acceptance,
            "ks_middle_p": float(ks_2samp(exact.samples[:, 1], steps[:, 1]).pvalue),
            "ks_combination_p": float(ks_2samp(exact.combination, steps[:, 0] + chain.kappa * steps[:, 2]).pvalue),
            "emcee_independent_draws": float(len(steps)),
        }
    _write_rows(study_out / "posterior_validation.csv", emcee_rows)
    _write_rows(study_out / "posterior_exact_sampler.csv", exact_rows)
    return {"emcee": emcee_rows, "exact": exact_rows}


@pytest.fixture(scope="module")
def rows(study: dict[str, dict[str, dict[str, float]]]) -> dict[str, dict[str, float]]:
    """emcee's widths against the reference, per case."""
    return study["emcee"]


@pytest.fixture(scope="module")
def exact_rows(study: dict[str, dict[str, dict[str, float]]]) -> dict[str, dict[str, float]]:
    """The exact sampler against the reference and against emcee, per case."""
    return study["exact"]


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("quantity", ["middle", "combination"])
def test_widths_match_the_exact_reference(rows: dict[str, dict[str, float]], case: str, quantity: str) -> None:
    r = rows[case]
    ratio = r[f"{quantity}_sampler"] / r[f"{quantity}_exact"]
    assert abs(ratio - 1) < 0.05, (f"{quantity} width at {case}: sampler {r[f'{quantity}_sampler']:.5f} vs exact "
                                   f"{r[f'{quantity}_exact']:.5f} (ratio {ratio:.3f}, ESS {r[f'ess_{quantity}']:.0f})")
    assert r["reference_ess"] > 20_000, "the importance sampler's own ESS is too small to be a reference"


@pytest.mark.slow  # 120 posteriors a case, 70 s; `make test` has the widths against the exact reference (above)
@pytest.mark.parametrize("case", ["near-lock", "away"])
def test_interval_coverage_is_nominal(case: str, study_out: Path) -> None:
    """90% intervals of the identifiable combination and of the middle angle, over 120 simulated
    datasets, contain the truth close to 90% of the time (binomial sd 2.7%)."""
    truth = np.array([0.4, CASES[case], -0.8])
    rng = np.random.default_rng(7)
    hits = {"middle": 0, "combination": 0}
    k = 120
    for i in range(k):
        m = eulerlab.compose(truth, "ZYX") + SIGMA * rng.standard_normal((3, 3))
        # 240 short chains (ESS ~100 each, no ESS target): coverage, not precision, is what is tested
        post = posterior(m, "ZYX", sigma=SIGMA, n_samples=3200, seed=1000 + i, target_ess=0)
        s = post.summary(level=0.90)
        t = ambiguity.nearest(truth, "ZYX", post.mle)  # the truth as the class member the samples use
        lo, hi = s["angles"][1]["interval"]
        hits["middle"] += lo <= t[1] <= hi
        ident = s["identifiable"]
        c = ident["mean"] + ambiguity.wrap(t[0] + post.kappa * t[2] - ident["mean"])
        hits["combination"] += ident["interval"][0] <= c <= ident["interval"][1]
    with open(study_out / f"posterior_coverage_{case}.csv", "w") as fh:
        fh.write("quantity,nominal,coverage,datasets\n")
        for q, h in hits.items():
            fh.write(f"{q},0.90,{h / k:.3f},{k}\n")
    for q, h in hits.items():
        assert 0.82 <= h / k <= 0.97, f"{case}: the 90% interval of the {q} covered the truth in {h}/{k} datasets"


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("quantity", ["middle", "combination"])
def test_exact_sampler_widths_match_the_reference(exact_rows: dict[str, dict[str, float]], case: str,
                                                  quantity: str) -> None:
    ratio = exact_rows[case][f"{quantity}_ratio"]
    assert abs(ratio - 1) < 0.03, f"{quantity} width at {case}: exact sampler / importance sampling = {ratio:.4f}"
    assert exact_rows[case]["acceptance"] > 0.3, f"acceptance {exact_rows[case]['acceptance']:.2f} at {case}"


@pytest.mark.parametrize("case", list(CASES))
def test_emcee_and_the_exact_sampler_draw_the_same_distribution(exact_rows: dict[str, dict[str, float]],
                                                                case: str) -> None:
    """Two-sample KS tests, emcee thinned to about independent draws (2 tau apart); six tests at
    level 0.001 each, so a false alarm has probability < 1%."""
    r = exact_rows[case]
    for q in ("middle", "combination"):
        assert r[f"ks_{q}_p"] > 1e-3, (f"{q} at {case}: KS p = {r[f'ks_{q}_p']:.2g} between emcee "
                                       f"({r['emcee_independent_draws']:.0f} thinned draws) and the exact sampler")
