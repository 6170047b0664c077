"""Posterior near the lock: eulerlab's tangent-space emcee, its exact i.i.d. sampler
(``method="exact"``) and naive emcee in Euler coordinates, side by side in one run
(``make bench-posterior``). Reports effective samples per second, the time to the default ESS
target, and every sampler's widths against an exact importance-sampling reference (``--docs`` adds the run
to the "posterior" section of ``docs/tutorials/explore.md``: :mod:`_docs`)."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import emcee
import numpy as np
from _docs import PAGE, Column, publish

import eulerlab
from eulerlab import ambiguity, so3
from eulerlab.fitting import posterior
from eulerlab.fitting._posterior import autocorrelation_time

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from fitting.test_posterior_validation import _reference, _weighted_sd  # noqa: E402 (one reference)

SIGMA = 0.01


def naive(m: np.ndarray, n_samples: int, n_walkers: int = 32, burn: int = 200,
          seed: int = 0) -> tuple[np.ndarray, float]:
    """emcee directly on (a1, a2, a3) with the Haar factor |cos a2|, started at the MLE angles."""
    mle = eulerlab.decompose(so3.project(m), "ZYX")

    def log_prob(a: np.ndarray) -> np.ndarray:
        with np.errstate(divide="ignore"):
            return np.sum(m * eulerlab.compose(a, "ZYX"), axis=(1, 2)) / SIGMA**2 + np.log(np.abs(np.cos(a[:, 1])))

    rng = np.random.default_rng(seed)
    start = mle + rng.normal(0, SIGMA / math.sqrt(2), (n_walkers, 3))
    s = emcee.EnsembleSampler(n_walkers, 3, log_prob, vectorize=True)
    s.random_state = np.random.RandomState(seed).get_state()
    s.run_mcmc(start, burn + n_samples // n_walkers, progress=False)
    return s.get_chain(discard=burn), float(np.mean(s.acceptance_fraction))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", action="store_true", help="add the run to docs/tutorials/explore.md")
    args = parser.parse_args()
    figures: dict[str, dict[str, float]] = {}
    rng = np.random.default_rng(1)
    m = eulerlab.compose([0.4, math.pi / 2 - 0.003, -0.8], "ZYX") + SIGMA * rng.standard_normal((3, 3))
    a_ref, wt, kappa = _reference(m, 400_000, rng)
    exact = {"combination": _weighted_sd(a_ref[:, 0] + kappa * a_ref[:, 2], wt),
             "middle": _weighted_sd(a_ref[:, 1], wt)}
    print(f"exact reference (importance sampling, ESS {1 / np.sum(wt**2):.0f}): "
          f"sd(a1 - a3) = {exact['combination']:.5f}, sd(a2) = {exact['middle']:.5f}")
    for n in (20_000, 40_000, 80_000):
        t0 = time.perf_counter()
        p = posterior(m, "ZYX", sigma=SIGMA, n_samples=n, seed=0)
        dt = time.perf_counter() - t0
        s = p.summary()
        ess = min(p.combination_ess, float(p.ess[1]))
        ratio_c = s["identifiable"]["sd"] / exact["combination"]
        ratio_m = s["angles"][1]["sd"] / exact["middle"]
        print(f"eulerlab  n={n:6d}: {dt:5.2f} s, ESS (combination, middle) = ({p.combination_ess:.0f}, "
              f"{p.ess[1]:.0f}), {ess / dt:6.0f} ESS/s; sd ratio to exact: combination {ratio_c:.3f}, "
              f"middle {ratio_m:.3f}")
        figures["eulerlab"] = {"seconds": dt, "ess": min(p.ess.min(), p.combination_ess),
                               "ess_per_s": min(p.ess.min(), p.combination_ess) / dt, "acceptance": p.acceptance,
                               "combination": ratio_c, "middle": ratio_m}
        print(f"  rounds to the default target_ess: {len(p.samples)} samples, smallest ESS of the angles and the "
              f"combination {min(p.ess.min(), p.combination_ess):.0f}, converged {p.converged}")
        if ess >= 1000:
            print(f"  -> >= 1000 effective samples in {dt:.2f} s (target <= 10 s)")
            break
    t0 = time.perf_counter()
    p = posterior(m, "ZYX", sigma=SIGMA, n_samples=200_000, seed=0, method="exact")
    dt = time.perf_counter() - t0
    s = p.summary()
    figures["exact"] = {"seconds": dt, "ess": len(p.samples), "ess_per_s": len(p.samples) / dt,
                        "acceptance": p.acceptance, "combination": s["identifiable"]["sd"] / exact["combination"],
                        "middle": s["angles"][1]["sd"] / exact["middle"]}
    print(f"exact     n=200000: {dt:5.2f} s, i.i.d. (ESS = n), {len(p.samples) / dt:8.0f} ESS/s, acceptance "
          f"{p.acceptance:.2f}; sd ratio to exact: combination {s['identifiable']['sd'] / exact['combination']:.3f}, "
          f"middle {s['angles'][1]['sd'] / exact['middle']:.3f}")
    for n in (20_000, 80_000):
        t0 = time.perf_counter()
        chain, acc = naive(m, n)
        dt = time.perf_counter() - t0
        flat = chain.reshape(-1, 3)
        comb = flat[:, 0] - flat[:, 2]
        tau_c, tau_m = autocorrelation_time(comb.reshape(chain.shape[:2])), autocorrelation_time(chain[:, :, 1])
        ess = min(len(flat) / tau_c, len(flat) / tau_m)
        sd_c = float(np.std(ambiguity.wrap(comb - np.angle(np.mean(np.exp(1j * comb))))))
        sd_m = float(np.std(flat[:, 1]))
        figures[f"naive {n}"] = {"seconds": dt, "ess": ess, "ess_per_s": ess / dt, "acceptance": acc,
                                 "combination": sd_c / exact["combination"], "middle": sd_m / exact["middle"]}
        print(f"naive     n={n:6d}: {dt:5.2f} s, acceptance {acc:.2f}, ESS {ess:.0f}, {ess / dt:6.0f} ESS/s; "
              f"sd ratio to exact: combination {sd_c / exact['combination']:.3f}, "
              f"middle {sd_m / exact['middle']:.3f}")

    if args.docs:
        columns = [Column(key="seconds", header="time", fmt="{:.2f} s"),
                   Column(key="ess", header="smallest ESS", fmt="{:,.0f}"),
                   Column(key="ess_per_s", header="ESS/s", fmt="{:,.0f}"),
                   Column(key="acceptance", header="acceptance", fmt="{:.2f}"),
                   Column(key="combination", header="width of a1 - a3 / exact", fmt="{:.3f}"),
                   Column(key="middle", header="width of a2 / exact", fmt="{:.3f}")]
        rows = {"eulerlab": "`posterior(m, \"ZYX\", sigma=0.01)` (tangent-space emcee, rounds to `target_ess`)",
                "exact": "`method=\"exact\"`, 200,000 i.i.d. draws",
                "naive 20000": "naive emcee in Euler coordinates, 20,000 samples",
                "naive 80000": "naive emcee in Euler coordinates, 80,000 samples"}
        publish("posterior", "make bench-posterior BENCH_ARGS=--docs", figures, rows, columns, first="sampler",
                page=PAGE.parent / "tutorials" / "explore.md",
                note="A noisy ZYX matrix 0.003 rad from the lock (sigma 0.01); the widths are the samplers' "
                     "standard deviations over an exact importance-sampling reference of 400,000 draws (1 is "
                     "right). ESS: the smallest over the three angles and the identifiable combination.")
        print("added the run to docs/tutorials/explore.md")


if __name__ == "__main__":
    main()
