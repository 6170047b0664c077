"""Study: fit_quaternions against the Cramér–Rao bound, across the middle angle up to the lock.

Each measured quaternion is q(a) + e with e ~ N(0, sigma^2 I_4) per component (not normalised, as a
filter's state; fit_quaternions normalises). q(a) is unit, so its derivatives are tangent and the
Fisher information of the angles is J^T J / sigma^2 with J = dq/da (4 x 3): computed here by
central differences of eulerlab.compose_quaternion, independently of the fit's own covariance
algebra. The bound is its inverse. Where the angles are identifiable (cos a2 >> sigma) the spread
of the fitted angles must be within 5% of the bound and the reported standard errors within 5% of
the spread (and so the identifiable combination a1 + kappa a3, where kappa = sign(sin a2) is one
sign). At and near the lock (within the noise of it) only the combination is asserted, and that
the fit calls the rows locked: a2 is then folded at the edge of its range (pi/2 - |error|,
a sample sd about 2/3 of the linear bound, measured 2026-12-25) and no linear bound describes it.
With sigma estimated from the norms (sigma=None, pooled) the reported errors must match as well.
Writes ``quaternion_crb.csv``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import eulerlab
from eulerlab import ambiguity
from eulerlab.fitting import fit_quaternions

pytestmark = pytest.mark.xdist_group("quaternion-crb")

SIGMA = 0.003
N = 4000
SEQ = "ZYX"
#: the linear regime: every angle identifiable (cos a2 >= 0.17 >> 2 sigma = 0.006)
LINEAR = [0.0, 0.4, 0.8, 1.2, 1.4]
#: at and near the lock: a2 and the combination only
LOCK = [math.pi / 2 - 1e-3, math.pi / 2]


def _bound(truth: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """(3, 3) Cramér–Rao covariance of the angles: sigma^2 (J^T J)^-1, J = dq/da by central differences
    (pinv: at the lock J has rank 2)."""
    cols = []
    for k in range(3):
        d = np.zeros(3)
        d[k] = step
        cols.append((eulerlab.compose_quaternion(truth + d, SEQ, scalar_first=True)
                     - eulerlab.compose_quaternion(truth - d, SEQ, scalar_first=True)) / (2 * step))
    jac = np.stack(cols, axis=1)
    out: np.ndarray = SIGMA**2 * np.linalg.pinv(jac.T @ jac)
    return out


def _study(middle: float, seed: int) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    truth = np.array([0.7, middle, -1.1])
    q = eulerlab.compose_quaternion(truth, SEQ, scalar_first=True)
    flip = np.where(rng.random(N) < 0.5, -1.0, 1.0)[:, None]  # either sign: one rotation
    measured = flip * (q + SIGMA * rng.standard_normal((N, 4)))
    res = fit_quaternions(measured, SEQ, sigma=SIGMA)
    pooled = fit_quaternions(measured, SEQ)  # sigma from the norms
    err = ambiguity.wrap(res.angles - truth)
    kappa = float(res.kappa[0])
    comb_err = ambiguity.wrap(res.combination - (truth[0] + kappa * truth[2]))
    spread = np.append(err.std(axis=0), comb_err.std())
    crb = _bound(truth)
    g = np.array([1.0, 0.0, kappa])  # the combination's gradient in the angles
    bound = np.append(np.sqrt(np.diagonal(crb)), math.sqrt(g @ crb @ g))
    reported = np.append(res.stderr.mean(axis=0), res.combination_stderr.mean())
    reported_pooled = np.append(pooled.stderr.mean(axis=0), pooled.combination_stderr.mean())
    names = ("a1", "a2", "a3", "comb")
    return {"middle": middle, "ok": float(np.mean(res.status == "ok")),
            "sigma_pooled_over_true": float(pooled.sigma[0] / SIGMA),
            **{f"spread_over_crb_{n}": float(spread[i] / bound[i]) for i, n in enumerate(names)},
            **{f"reported_over_spread_{n}": float(reported[i] / spread[i]) for i, n in enumerate(names)},
            **{f"pooled_over_spread_{n}": float(reported_pooled[i] / spread[i]) for i, n in enumerate(names)},
            "locked": float(np.mean(res.locked))}


@pytest.fixture(scope="module")
def table(study_out: Path) -> dict[float, dict[str, float]]:
    rows = {mid: _study(mid, seed) for seed, mid in enumerate(LINEAR + LOCK)}
    keys = list(next(iter(rows.values())))
    with open(study_out / "quaternion_crb.csv", "w") as fh:
        fh.write(",".join(keys) + "\n")
        for r in rows.values():
            fh.write(",".join(f"{r[k]:.5f}" for k in keys) + "\n")
    return rows


def _within(table: dict[float, dict[str, float]], middle: float, quantities: tuple[str, ...],
            names: tuple[str, ...]) -> None:
    row = table[middle]
    assert row["ok"] == 1.0, f"a2 = {middle}: {1 - row['ok']:.1%} of the quaternions were not fitted"
    for quantity in quantities:
        for n in names:
            ratio = row[f"{quantity}_{n}"]
            assert abs(ratio - 1) < 0.05, f"{n} at a2 = {middle:.6f}: {quantity} = {ratio:.4f}, expected 1 +- 0.05"


@pytest.mark.parametrize("middle", LINEAR, ids=lambda m: f"a2={m}")
def test_every_angle_meets_the_bound_within_5_percent(table: dict[float, dict[str, float]], middle: float) -> None:
    names = ("a1", "a2", "a3") + (("comb",) if middle > 0 else ())  # at a2 = 0 kappa's sign is the noise's
    _within(table, middle, ("spread_over_crb", "reported_over_spread", "pooled_over_spread"), names)


@pytest.mark.parametrize("middle", LOCK, ids=["near-lock", "at-lock"])
def test_at_the_lock_what_is_identifiable_meets_the_bound(table: dict[float, dict[str, float]], middle: float) -> None:
    _within(table, middle, ("spread_over_crb", "reported_over_spread", "pooled_over_spread"), ("comb",))
    locked = table[middle]["locked"]
    assert locked > 0.95, f"a2 = {middle:.6f}: the fit should call {locked:.1%} > 95% of the rows locked"


def test_the_norms_estimate_sigma(table: dict[float, dict[str, float]]) -> None:
    ratios = [r["sigma_pooled_over_true"] for r in table.values()]
    assert all(abs(r - 1) < 0.05 for r in ratios), f"pooled sigma / true sigma: {ratios}, expected 1 +- 0.05"
