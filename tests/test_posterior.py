"""The emcee posterior: its result, priors, the summary, plots and the commands."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import eulerlab
from eulerlab import so3
from eulerlab.cli import main
from eulerlab.fitting import PosteriorResult, corner_plot, posterior
from eulerlab.fitting._posterior import _agreement

SIGMA = 0.01
#: the tests that share a module fixture's chain run on one xdist worker, so that it is sampled once
SAME_CHAIN = pytest.mark.xdist_group("posterior-chains")
SEEDED_SAMPLES = 8000


def _seeded_chain(m: np.ndarray) -> PosteriorResult:
    """The chain that test_result_and_summary reads and test_reproducible_with_a_seed samples again:
    seeded, and sampled in rounds until its ESS target is met."""
    return posterior(m, "ZYX", sigma=SIGMA, n_samples=SEEDED_SAMPLES, seed=1)


@pytest.fixture(scope="module")
def near_lock() -> np.ndarray:
    rng = np.random.default_rng(0)
    return eulerlab.compose([0.4, math.pi / 2 - 0.003, -0.8], "ZYX") + SIGMA * rng.standard_normal((3, 3))


@pytest.fixture(scope="module")
def seeded(near_lock: np.ndarray) -> PosteriorResult:
    return _seeded_chain(near_lock)


@pytest.fixture(scope="module")
def fixed_length(near_lock: np.ndarray) -> PosteriorResult:
    """A chain of exactly 3200 samples (target_ess=0): 100 draws per walker."""
    return posterior(near_lock, "ZYX", sigma=SIGMA, n_samples=3200, seed=1, target_ess=0)


@SAME_CHAIN
def test_result_and_summary(seeded: PosteriorResult) -> None:
    p = seeded
    assert p.samples.shape[0] >= 8000 and p.samples.shape[0] % p.n_walkers == 0 and p.tau.shape == p.ess.shape == (3,)
    assert p.converged and min(p.ess.min(), p.combination_ess) >= 2000, (p.ess, p.combination_ess)
    assert p.samples.shape[0] / p.n_walkers > 50 * max(p.tau.max(), p.combination_tau), "chain shorter than 50 tau"
    assert 0.2 < p.acceptance < 0.9
    s = p.summary()
    assert s["identifiable"]["combination"] == "a1 - a3"
    assert abs(s["identifiable"]["sd"] / (SIGMA / math.sqrt(2)) - 1) < 0.1
    assert s["angles"][0]["sd"] > 10 * s["identifiable"]["sd"], "near the lock the outer angles are not identified"
    ridge = np.array(s["ridge"]["direction (a1, a3)"])
    assert abs(abs(ridge @ np.array([1, 1]) / math.sqrt(2)) - 1) < 1e-3, f"the ridge runs along a1 + a3: {ridge}"
    lo, hi = s["angles"][1]["interval"]
    assert lo < math.pi / 2 - 0.003 < hi


@SAME_CHAIN
def test_reproducible_with_a_seed(near_lock: np.ndarray, seeded: PosteriorResult) -> None:
    again = _seeded_chain(near_lock)
    assert len(seeded.samples) > SEEDED_SAMPLES, \
        f"the compared chain should have gone past its first round, got {len(seeded.samples)} samples"
    np.testing.assert_array_equal(again.samples, seeded.samples, err_msg="the same seed gave other samples")


def test_a_user_prior_moves_the_posterior() -> None:
    m = eulerlab.compose([0.4, 0.3, -0.8], "ZYX")
    # a prior pulling a1 toward 0.5 with sd 0.002 (much tighter than the data's 0.0074)
    def log_prior(a: np.ndarray) -> np.ndarray:
        return -0.5 * ((a[:, 0] - 0.5) / 0.002) ** 2 + np.log(np.cos(a[:, 1]))

    p = posterior(m, "ZYX", sigma=SIGMA, log_prior=log_prior, n_samples=16000, seed=2)
    # conjugate Gaussian: the data say 0.4 +- sigma / (sqrt(2) cos 0.3), the prior 0.5 +- 0.002
    sd_data = SIGMA / math.sqrt(2) / math.cos(0.3)
    prec = 1 / sd_data**2 + 1 / 0.002**2
    mean = (0.4 / sd_data**2 + 0.5 / 0.002**2) / prec
    assert abs(float(np.mean(p.samples[:, 0])) - mean) < 0.0005, (np.mean(p.samples[:, 0]), mean)
    assert abs(float(np.std(p.samples[:, 0])) * math.sqrt(prec) - 1) < 0.1


def test_a_prior_that_excludes_the_data_is_an_error() -> None:
    m = eulerlab.compose([0.4, 0.3, -0.8], "ZYX")
    with pytest.raises(ValueError, match="prior excludes"):
        posterior(m, "ZYX", sigma=SIGMA, prior=lambda a: np.where(a[:, 0] > 2.0, 1.0, 0.0))


@pytest.mark.parametrize("kwargs, fragment", [({"sigma": -1.0}, "sigma must be"), ({"sigma": 0.01, "prior": "flat"},
                                              "prior must be")], ids=["sigma", "prior"])
def test_bad_arguments(kwargs: dict, fragment: str) -> None:  # type: ignore[type-arg]
    with pytest.raises(ValueError, match=fragment):
        posterior(np.eye(3), "ZYX", **kwargs)
    with pytest.raises(ValueError, match="three-axis"):
        posterior(np.eye(3), "XZ", sigma=0.01)


@SAME_CHAIN
def test_corner_plot_and_commands(tmp_path: Path, near_lock: np.ndarray, fixed_length: PosteriorResult,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    png = corner_plot(fixed_length, tmp_path / "corner.png")
    assert png.stat().st_size > 10_000
    np.save(tmp_path / "m.npy", near_lock)
    assert main(["posterior", str(tmp_path / "m.npy"), "--seq", "ZYX", "--sigma", "0.01", "--samples", "2000",
                 "--plot", str(tmp_path / "c.png"), "--json", str(tmp_path / "s.json")]) == 0
    assert (tmp_path / "c.png").exists() and "identifiable a1 - a3" in capsys.readouterr().out
    written = json.loads((tmp_path / "s.json").read_text())
    assert written["unit"] == "rad", f"the summary must say its unit, got {written.get('unit')!r}"
    assert main(["explore", "--seq", "ZYX", "--middle", "89.9", "--degrees", "--plot", str(tmp_path / "e.png")]) == 0
    out = capsys.readouterr().out
    assert "other member" in out and "a1 - a3" in out and (tmp_path / "e.png").exists()
    assert main(["posterior", str(tmp_path / "m.npy"), "--seq", "ZYX", "--sigma", "0.01", "--row", "5"]) == 2


@SAME_CHAIN
def test_to_arviz_names_the_package(fixed_length: PosteriorResult) -> None:
    p = fixed_length
    try:
        import arviz  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pip install arviz"):
            p.to_arviz()
    else:
        assert p.to_arviz() is not None


def test_the_time_limit_returns_what_it_has_and_says_so(near_lock: np.ndarray) -> None:
    with pytest.warns(RuntimeWarning, match=r"max_seconds=0.05 ran out .*the ESS (is \d+|cannot be estimated yet) "
                                            r"\(target 2000\)"):
        p = posterior(near_lock, "ZYX", sigma=SIGMA, n_samples=2000, seed=1, max_seconds=0.05)
    assert not p.converged and len(p.samples) >= p.n_walkers and p.seconds >= 0.05, (p.converged, p.seconds)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"target_ess": -1.0}, "target_ess must be a finite real number >= 0, got -1.0"),
    ({"target_ess": float("nan")}, "target_ess must be"),
    ({"max_seconds": 0.0}, r"max_seconds must be a real number > 0, got 0.0"),
    ({"max_seconds": -1.0}, r"max_seconds must be a real number > 0, got -1.0"),
    ({"max_seconds": float("nan")}, r"max_seconds must be a real number > 0, got nan"),
    # what must fit in memory is refused before anything is allocated (a 1e12 target once asked numpy for 738 TiB)
    ({"target_ess": 1e12}, r"target_ess must be a number in \[0, 8388608\].*got 1000000000000.0"),
    ({"n_samples": 10**11}, r"n_samples must be <= 8388608.*got 100000000000"),
    ({"burn": 10**9}, r"n_walkers x burn must be <= 8388608.*got 32 x 1000000000"),
    ({"n_walkers": 10**9, "burn": 1}, r"n_walkers x burn must be <= 8388608"),
    # 1 / sigma**2 overflowed a float at sigma = 1e300 (OverflowError) and was inf at 1e-300
    ({"sigma": 1e300}, r"sigma must be a number in \[1e-07, 1e\+12\] for method='emcee'.*got 1e\+300"),
    ({"sigma": 1e-300}, r"method='exact' samples down to 1e-12, got 1e-300"),
    ({"sigma": 1e-13, "method": "exact"}, r"sigma must be a number in \[1e-12, 1e\+12\] for method='exact'"),
], ids=["negative-ess", "nan-ess", "zero-seconds", "negative-seconds", "nan-seconds", "huge-ess", "huge-samples",
        "huge-burn", "huge-walkers", "huge-sigma", "tiny-sigma", "tiny-sigma-exact"])
def test_bad_convergence_settings_are_named(kwargs: dict, message: str) -> None:
    options = {"sigma": 0.01, **kwargs}
    with pytest.raises(ValueError, match=message):
        posterior(np.eye(3), "ZYX", **options)


@pytest.mark.parametrize(("sigma", "method"), [(1e-7, "emcee"), (1e-12, "exact"), (1e12, "emcee"), (1e12, "exact")],
                         ids=["emcee-1e-7", "exact-1e-12", "emcee-1e12", "exact-1e12"])
def test_the_ends_of_the_sigma_range_sample(sigma: float, method: str, near_lock: np.ndarray) -> None:
    """At the small end the posterior's widths still match the Cramér–Rao width sigma / sqrt 2 per
    tangent axis (within 20%; measured 0.70..0.80 sigma in the angles); at the large end it is the
    prior: the middle angle spreads over a radian, not sigma."""
    p = posterior(near_lock, "ZYX", sigma=sigma, n_samples=3200, target_ess=0 if method == "emcee" else 2000.0,
                  seed=3, method=method, max_seconds=float("inf"))
    spread = p.samples.std(axis=0)
    assert np.all(np.isfinite(p.samples)), "expected finite samples"
    if sigma < 1:
        assert 0.5 * sigma < spread[1] < 1.0 * sigma, f"expected a middle-angle spread near 0.7 sigma, got {spread}"
    else:
        assert spread[1] > 0.3, f"expected the prior's spread (radians) in the middle angle, got {spread}"


def test_the_exact_sampler_is_iid_and_reproducible(near_lock: np.ndarray) -> None:
    a = posterior(near_lock, "ZYX", sigma=SIGMA, n_samples=5000, seed=4, method="exact")
    b = posterior(near_lock, "ZYX", sigma=SIGMA, n_samples=5000, seed=4, method="exact")
    np.testing.assert_array_equal(a.samples, b.samples)
    assert a.samples.shape == (5000, 3) and a.n_walkers == 1 and a.converged, (a.samples.shape, a.n_walkers)
    assert 0.3 < a.acceptance <= 1, a.acceptance
    for x in (*a.samples.T, a.combination):  # independent draws: no lag-1 correlation (sd 0.014 here)
        lag1 = float(np.corrcoef(x[:-1], x[1:])[0, 1])
        assert abs(lag1) < 0.06, f"exact draws correlated at lag 1: {lag1:.3f}"
    assert a.summary()["identifiable"]["combination"] == "a1 - a3"


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"method": "gibbs"}, r"method must be one of \('emcee', 'exact'\), got 'gibbs'"),
    ({"method": "exact", "prior": lambda a: np.ones(len(a))}, "Haar-prior posterior only"),
    ({"method": "exact", "log_prior": lambda a: np.zeros(len(a))}, "Haar-prior posterior only"),
], ids=["unknown-method", "exact-with-prior", "exact-with-log-prior"])
def test_the_exact_sampler_refuses_what_it_cannot_do(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        posterior(np.eye(3), "ZYX", sigma=0.01, **kwargs)


def _two_directions(truth: np.ndarray, sigma: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Gravity and a magnetic field (world frame), measured in the body frame with noise."""
    reference = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8]])
    body = reference @ eulerlab.compose(truth, "ZYX")  # rows: R^T r_i
    return body + sigma * np.random.default_rng(seed).normal(size=body.shape), reference


@pytest.mark.parametrize("middle", [0.4, math.pi / 2 - 0.002], ids=["away", "near-lock"])
def test_posterior_from_vectors_agrees_between_samplers_and_with_the_fit(middle: float) -> None:
    from eulerlab.fitting import fit_vectors, posterior_vectors

    sigma = 0.005
    body, reference = _two_directions(np.array([0.4, middle, -0.3]), sigma, 1)
    chain = posterior_vectors(body, reference, "ZYX", sigma=sigma, seed=1)
    exact = posterior_vectors(body, reference, "ZYX", sigma=sigma, seed=1, method="exact", n_samples=100_000)
    fitted = fit_vectors(body, reference, "ZYX", sigma=sigma)
    sc, se = chain.summary(), exact.summary()
    ratio = sc["identifiable"]["sd"] / se["identifiable"]["sd"]
    assert abs(ratio - 1) < 0.05, f"combination sd: emcee / exact = {ratio:.3f}"
    ratio = se["identifiable"]["sd"] / float(fitted.combination_stderr)
    assert abs(ratio - 1) < 0.05, f"combination sd: exact posterior / fit_vectors stderr = {ratio:.3f}"
    if middle < 1:  # away from the lock the posterior is Gaussian: every angle's width is the fit's
        widths = np.array([a["sd"] for a in se["angles"]]) / fitted.stderr
        assert np.all(np.abs(widths - 1) < 0.05), f"posterior sd / fit stderr per angle: {widths}"


@pytest.mark.parametrize(("body", "reference", "message"), [
    ([[0.0, 0.0, 1.0], [0.0, 0.0, 2.0]], [[1.0, 0.0, 0.0], [3.0, 0.0, 0.0]], "all parallel"),
    ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], r"body\[0\] = \[0.0, 0.0, 0.0\]"),
    (np.ones((2, 2, 3)), np.ones((2, 2, 3)), "one set of directions"),
], ids=["parallel", "zero-vector", "batch"])
def test_posterior_from_vectors_refuses_what_it_cannot_sample(body: Any, reference: Any, message: str) -> None:
    from eulerlab.fitting import posterior_vectors

    with pytest.raises(ValueError, match=message):
        posterior_vectors(body, reference, "ZYX", sigma=0.01)


@SAME_CHAIN
def test_no_ess_target_stops_at_n_samples(fixed_length: PosteriorResult) -> None:
    p = fixed_length
    assert len(p.samples) == 3200, f"target_ess=0 must keep exactly n_samples, got {len(p.samples)}"
    assert p.converged == (3200 / p.n_walkers > 50 * max(p.tau.max(), p.combination_tau)), (p.converged, p.tau)


@pytest.mark.parametrize("options, why", [
    pytest.param(["--target-ess", "100000", "--max-seconds", "0.5"], "--max-seconds ran out", id="out-of-time"),
    pytest.param(["--samples", "640", "--target-ess", "0"], "--target-ess 0 kept --samples draws", id="fixed-length"),
])
def test_a_posterior_that_did_not_converge_exits_1_and_says_why(options: list[str], why: str, tmp_path: Path,
                                                                 near_lock: np.ndarray,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    np.save(tmp_path / "m.npy", near_lock)
    code = main(["posterior", str(tmp_path / "m.npy"), "--seq", "ZYX", "--sigma", "0.01", *options])
    out = capsys.readouterr().out
    assert f"NOT converged: {why}" in out, f"expected 'NOT converged: {why}' in the output: {out[-500:]}"
    assert code == 1, f"a posterior that did not converge must exit 1 (a finding), got {code}"


@pytest.mark.parametrize("scale", [0.0, 1e-12, 1e-6, 9.99e-5, 1.01e-4, 1e-2, 0.5, 2.0, 3.1],
                         ids=lambda s: f"|w|={s:g}")
def test_the_likelihood_without_matrices_is_the_trace(scale: float) -> None:
    """log_prob's matrix-free agreement tr(C^T exp(hat w)) equals the trace formed from the matrices,
    on both sides of its series switch (|w| = 1e-4) and out to |w| near pi."""
    rng = np.random.default_rng(7)
    c = so3.project(rng.normal(size=(3, 3))) @ (np.eye(3) + 0.05 * rng.normal(size=(3, 3)))
    u = rng.normal(size=(64, 3))
    w = scale * u / np.linalg.norm(u, axis=1, keepdims=True)
    want = np.sum(c * so3.exp(w), axis=(1, 2))
    got = _agreement(w, c)
    err = float(np.max(np.abs(got - want)))
    assert err <= 4e-15, f"|w| = {scale:g}: the matrix-free trace is off by {err:.2g} (expected <= 4e-15)"
