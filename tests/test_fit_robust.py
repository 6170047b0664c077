"""fit(loss="huber" | "cauchy"): robust fits of measured matrices (optimistix BFGS + Newton), their
entry weights, covariances and lock handling, and the argument checks."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import eulerlab
from eulerlab import so3
from eulerlab.fitting import fit

LOSSES = ["huber", "cauchy"]


def _glitched(n: int, sigma: float, seed: int, size: float = 0.08) -> tuple[np.ndarray, np.ndarray, tuple]:
    """(true rotations, measured matrices with one entry per matrix off by +-size, (rows, i, j))."""
    rng = np.random.default_rng(seed)
    rot = Rotation.random(n, random_state=seed).as_matrix()
    m = rot + sigma * rng.normal(size=rot.shape)
    where = (np.arange(n), rng.integers(0, 3, n), rng.integers(0, 3, n))
    m[where] += rng.choice([-1.0, 1.0], n) * size
    return rot, m, where


@pytest.mark.parametrize("loss", LOSSES)
def test_noise_free_matrices_with_one_bad_entry_are_fitted_exactly(loss: str) -> None:
    """Eight exact entries fix the rotation: the scale estimated from them is ~0, so the bad entry
    gets no weight (least squares is 1 degree off on the same data)."""
    rot, m, (rows, i, j) = _glitched(50, 0.0, seed=1)
    generic = np.sort(np.abs(rot).reshape(-1, 9), axis=1)[:, 1] > 0.05  # not near a signed permutation
    res = fit(m, "ZYX", loss=loss)
    err = so3.geodesic_distance(rot, res.rotation)[generic]
    ls = so3.geodesic_distance(rot, fit(m, "ZYX").rotation)[generic]
    assert err.max() < 1e-9, f"{loss}: max attitude error {err.max():.3g} rad on exact entries, expected ~0"
    assert ls.min() > 1e-3, f"least squares should be pulled by the bad entry, min error {ls.min():.3g}"
    assert res.converged.all() and set(res.result) == {"successful"}, sorted(set(res.result))
    bad_w = res.loss_weights[rows, i, j][generic]
    assert bad_w.max() < 1e-3, f"{loss}: the bad entry keeps weight {bad_w.max():.3g}, expected ~0"


#: `make test` fits each loss and each convention family (Tait–Bryan, proper Euler, extrinsic) at least once:
#: the loss sets the tangent covariance and the convention only maps it to angles, so the other pairs add
#: no behaviour and are left to `make test-all` (each is a 4,000-row robust fit, about 1 CPU-s)
_CLEAN_QUICK = {("huber", "ZXZ"), ("huber", "xyz"), ("cauchy", "ZYX")}


@pytest.mark.parametrize(("loss", "seq"), [
    pytest.param(loss, seq, id=f"{loss}-{seq}", marks=() if (loss, seq) in _CLEAN_QUICK else pytest.mark.slow)
    for loss in LOSSES for seq in ["ZYX", "ZXZ", "xyz"]])
def test_clean_data_give_the_least_squares_answer_and_its_uncertainty(loss: str, seq: str) -> None:
    """Without outliers a robust fit is close to least squares (its weights ~1), and its standard
    errors, with sigma given, match the spread of the estimates over noise draws."""
    rng = np.random.default_rng(3)
    sigma, n = 1e-3, 4000
    truth = eulerlab.ambiguity.canonicalize(rng.uniform(-2.5, 2.5, (n, 3)) * [1, 0.4, 1], seq)
    rot = eulerlab.compose(truth, seq)
    m = rot + sigma * rng.normal(size=rot.shape)
    res = fit(m, seq, loss=loss, sigma=sigma)
    ls = fit(m, seq, sigma=sigma)
    dist = so3.geodesic_distance(ls.rotation, res.rotation)
    assert np.median(dist) < 0.2 * sigma, f"{loss}: median distance from least squares {np.median(dist):.3g}"
    z = eulerlab.ambiguity.wrap(res.angles - truth) / res.stderr
    sd = z.std(axis=0)
    assert np.all(np.abs(sd - 1) < 0.08), f"{loss} [{seq}]: (error / stderr) sd per angle {sd.round(3)}, want 1"
    # weights <= 1: the robust tangent covariance is at least least squares' sigma^2 / 2 I in every direction
    low = np.linalg.eigvalsh(res.cov_tangent - ls.cov_tangent).min()
    assert low >= -1e-12 * sigma**2, f"{loss}: cov_tangent below least squares' by {low:.3g} in some direction"


@pytest.mark.parametrize("loss", LOSSES)
def test_the_lock_keeps_the_combination_identifiable(loss: str) -> None:
    rng = np.random.default_rng(4)
    truth = np.array([[0.3, np.pi / 2, -0.2]] * 20)
    m = eulerlab.compose(truth, "ZYX") + 1e-4 * rng.normal(size=(20, 3, 3))
    m[:, 0, 1] += 0.05  # a glitch in every matrix
    res = fit(m, "ZYX", loss=loss, sigma=1e-4)
    assert res.locked.all(), f"{loss}: rows at the lock not flagged: {np.flatnonzero(~res.locked)}"
    assert np.isfinite(res.combination_stderr).all() and np.isfinite(res.stderr[:, 1]).all()
    err = np.abs(eulerlab.ambiguity.wrap(res.combination - (0.3 + res.kappa * -0.2)))
    assert err.max() < 5 * res.combination_stderr.max(), f"{loss}: combination off by {err.max():.3g}"


@pytest.mark.parametrize("loss", LOSSES)
def test_bad_rows_keep_their_status_and_the_batch_is_fitted(loss: str) -> None:
    rot, m, _ = _glitched(6, 1e-3, seed=5)
    m[1, 0, 0] = np.nan
    m[3] = -m[3]  # a reflection
    m[4] *= 1e200
    before = m.copy()
    res = fit(m, "ZYX", loss=loss)
    assert np.array_equal(m, before, equal_nan=True), "fit changed its input"
    assert list(res.status) == ["ok", "non-finite", "ok", "reflection (det <= 0)",
                                "far from a rotation (max |M M^T - I| > 0.25)", "ok"], list(res.status)
    ok = res.status == "ok"
    assert np.isfinite(res.angles[ok]).all() and np.isnan(res.angles[~ok]).all()
    assert np.isnan(res.loss_weights[~ok]).all() and np.isfinite(res.loss_weights[ok]).all()
    assert list(res.result[~ok]) == ["", "", ""] and res.converged[ok].all()


def test_a_single_matrix_gives_unbatched_fields() -> None:
    _, m, _ = _glitched(1, 1e-3, seed=6)
    res = fit(m[0], "ZYX", loss="huber")
    assert res.angles.shape == (3,) and res.loss_weights.shape == (3, 3) and res.cov.shape == (3, 3)


def test_a_given_scale_is_used() -> None:
    """A scale far above the noise makes Huber least squares (every weight 1)."""
    _, m, _ = _glitched(10, 1e-3, seed=7)
    res = fit(m, "ZYX", loss="huber", scale=10.0)
    ls = fit(m, "ZYX")
    assert np.all(res.loss_weights == 1.0), res.loss_weights.min()
    assert np.abs(res.rotation - ls.rotation).max() < 1e-12


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"loss": "l1"}, "loss must be one of"),
    ({"loss": "huber", "scale": 0.0}, "scale"),
    ({"loss": "huber", "scale": float("nan")}, "scale"),
    ({"loss": "huber", "method": "closed-form"}, "loss='l2'"),
    ({"loss": "cauchy", "bounds": [(-1, 1)] * 3}, "bounds are given"),
], ids=["unknown-loss", "zero-scale", "nan-scale", "closed-form", "bounds"])
def test_bad_loss_arguments(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        fit(np.eye(3), "ZYX", **kwargs)


def test_fewer_axes_are_refused_with_the_way_out() -> None:
    with pytest.raises(ValueError, match="three-axis sequence"):
        fit(np.eye(3), "ZY", loss="huber")


@pytest.mark.parametrize("loss", LOSSES)
def test_agrees_with_scipy_least_squares_with_the_same_loss(loss: str) -> None:
    """scipy's rho is twice ours (same minimiser): with the same fixed scale and start both find the
    same rotation (to scipy's tolerance)."""
    from scipy.optimize import least_squares

    from eulerlab.fitting._losses import TUNING

    sigma = 0.002
    _, m, _ = _glitched(30, sigma, seed=8, size=0.06)
    ours = fit(m, "ZYX", loss=loss, sigma=sigma).rotation
    r0 = so3.project(m)
    for i in range(len(m)):
        def residual(w: np.ndarray, i: int = i) -> np.ndarray:
            return (r0[i] @ Rotation.from_rotvec(w).as_matrix() - m[i]).ravel()

        w = least_squares(residual, np.zeros(3), loss=loss, f_scale=TUNING[loss] * sigma, xtol=1e-14, ftol=1e-14,
                          gtol=1e-14).x
        theirs = r0[i] @ Rotation.from_rotvec(w).as_matrix()
        dist = float(so3.geodesic_distance(ours[i], theirs))
        assert dist < 1e-8, f"row {i}: {dist:.3g} rad from scipy least_squares(loss={loss!r})"
