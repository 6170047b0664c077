"""Least-squares fits on SO(3): agreement with the SVD projection, honest standard errors, the lock."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import eulerlab
from eulerlab import ambiguity, so3
from eulerlab.fitting import fit


@pytest.mark.parametrize("seq", ["ZYX", "xyz", "ZXZ", "yzy"])
def test_fit_agrees_with_the_svd_projection(seq: str) -> None:
    rng = np.random.default_rng(1)
    r = so3.random_rotations(500, rng)
    m = r + 0.01 * rng.standard_normal(r.shape)
    res = fit(m, seq, sigma=0.01)
    err = float(np.max(np.abs(res.rotation - so3.project(m))))
    assert res.converged.all() and set(res.result) == {"successful"}, f"{set(res.result)} [seq={seq!r}]"
    assert err < 1e-9, f"fit differs from the SVD projection by {err:.3g}, should be < 1e-9 [seq={seq!r}]"
    np.testing.assert_allclose(eulerlab.compose(res.angles, seq), res.rotation, atol=2e-15)


def test_standard_errors_match_the_spread_and_the_crb() -> None:
    rng = np.random.default_rng(2)
    truth = np.array([0.4, 0.3, -0.8])
    m = eulerlab.compose(truth, "ZYX") + 0.01 * rng.standard_normal((4000, 3, 3))
    res = fit(m, "ZYX", sigma=0.01)
    crb = np.array([1 / math.cos(0.3), 1.0, 1 / math.cos(0.3)]) * 0.01 / math.sqrt(2)
    spread = res.angles.std(axis=0)
    np.testing.assert_allclose(res.stderr.mean(axis=0), crb, rtol=1e-3)
    np.testing.assert_allclose(spread, crb, rtol=0.07)  # 4000 samples: ~2% sampling error


def test_sigma_is_estimated_from_the_residuals() -> None:
    rng = np.random.default_rng(3)
    m = so3.random_rotations(3000, rng) + 0.02 * rng.standard_normal((3000, 3, 3))
    res = fit(m, "XYZ")
    assert abs(float(np.sqrt(np.mean(res.sigma**2))) - 0.02) < 0.001, f"estimated sigma {np.mean(res.sigma)}"


def test_near_the_lock_the_combination_is_identified() -> None:
    rng = np.random.default_rng(4)
    m = eulerlab.compose([0.4, math.pi / 2, -0.8], "ZYX") + 0.01 * rng.standard_normal((200, 3, 3))
    res = fit(m, "ZYX", sigma=0.01)
    assert res.locked.all() and np.all(res.kappa == -1), "ZYX at +pi/2 fixes a1 - a3"
    np.testing.assert_allclose(res.combination_stderr, 0.01 / math.sqrt(2), rtol=1e-3)
    spread = float(np.std(np.angle(np.exp(1j * (res.combination - 1.2)))))
    assert abs(spread / (0.01 / math.sqrt(2)) - 1) < 0.15, f"combination spread {spread}"
    assert np.all(res.stderr[:, 0] > 10 * res.combination_stderr), "the outer angles alone are not identified"
    assert "a1 - a3" in res.identifiable(0)


def test_bad_rows_are_reported_and_the_batch_goes_on() -> None:
    m = so3.random_rotations(4, seed=5)
    m[1, 0, 0] = np.nan
    m[2] = -m[2]
    m[3] = 3 * m[3] + 1
    res = fit(m, "ZYX", sigma=0.01)
    assert list(res.status[:3]) == ["ok", "non-finite", "reflection (det <= 0)"]
    assert res.status[3].startswith("far from a rotation")
    assert np.isfinite(res.angles[0]).all() and np.isnan(res.angles[1:]).all()


def test_single_matrix_and_bad_shape() -> None:
    res = fit(so3.random_rotations(1, seed=6)[0], "ZYX", sigma=0.01)
    assert res.angles.shape == (3,) and res.stderr.shape == (3,)
    with pytest.raises(ValueError, match=r"shape \(3, 3\) or \(n, 3, 3\)"):
        fit(np.zeros((4, 3)), "ZYX")


def test_notes_xz_example_is_fitted_in_angle_space() -> None:
    from eulerlab.examples.notes_formula import XZ_MATRIX as NOTES_XZ_MATRIX

    res = fit(NOTES_XZ_MATRIX, "XZ")
    x, z = np.degrees(res.angles)
    assert abs(x - 30) < 0.01 and abs(z - 15) < 0.05, f"x = {x}, z = {z}: the notes' matrix is Rx(30) Rz(15)"
    # the printed r12 (-0.2598 for -sin 15 = -0.2588) is what keeps the data off the family
    assert 5e-4 < res.residual < 2e-3, f"distance from the XZ family {res.residual}"


@pytest.mark.parametrize("seq", ["XZ", "y"])
def test_family_fit_errors_match_the_spread(seq: str) -> None:
    rng = np.random.default_rng(7)
    truth = np.array([0.5, -0.26][: len(seq)])
    m = eulerlab.compose(np.tile(truth, (3000, 1)), seq) + 0.01 * rng.standard_normal((3000, 3, 3))
    res = fit(m, seq, sigma=0.01)
    np.testing.assert_allclose(res.angles.mean(axis=0), truth, atol=1e-3)
    np.testing.assert_allclose(res.angles.std(axis=0), res.stderr.mean(axis=0), rtol=0.07)


def test_series_through_the_lock_is_continuous_and_flagged() -> None:
    from eulerlab.fitting import fit_series

    t = np.linspace(0, 1, 400)
    truth = np.stack([0.3 + 2 * t, np.pi / 2 + 0.2 * (t - 0.5), -0.5 + 0.5 * t], -1)
    rng = np.random.default_rng(8)
    m = eulerlab.compose(truth, "ZYX") + 0.002 * rng.standard_normal((400, 3, 3))
    raw = fit(m, "ZYX", sigma=0.002).angles
    s = fit_series(m, "ZYX", sigma=0.002, smooth=9)
    assert np.abs(np.diff(raw, axis=0)).max() > 3, "the canonical angles jump by whole class moves"
    # no class-move jumps (those are >= pi); what remains near the lock is the free combination's own
    # uncertainty there, sd = sigma / (sqrt(2) d) at distance d
    steps = np.abs(np.diff(s.angles, axis=0))
    assert steps.max() < 1.0, f"the series jumps by {steps.max():.3g}: a class move, not noise"
    assert steps[:, 1].max() < 0.01, "the middle angle moves smoothly"
    # flagged: within 3 sd of the lock, sd = (sigma / sqrt(9 samples averaged)) / sqrt(2)
    sd = 0.002 / 3 / np.sqrt(2)
    crossing = np.abs(truth[:, 1] - np.pi / 2) < 2 * sd
    assert s.near_lock[crossing].mean() > 0.5 and not s.near_lock[np.abs(truth[:, 1] - np.pi / 2) > 0.05].any()
    # the identifiable combination a1 - a3 follows the truth throughout
    comb = s.angles[:, 0] - s.angles[:, 2]
    assert np.max(np.abs(ambiguity.wrap(comb - (truth[:, 0] - truth[:, 2])))) < 0.01
    with pytest.raises(ValueError, match="odd window"):
        fit_series(m, "ZYX", smooth=4)


@pytest.mark.parametrize("given", [False, True], ids=["sigma-estimated", "sigma-given"])
def test_smoothed_series_reports_the_noise_of_the_mean(given: bool) -> None:
    """With smooth=w the fit sees the mean of w samples: its noise is sigma / sqrt(w), whether sigma
    is given or estimated from the raw samples (estimating it after smoothing would see almost none)."""
    from eulerlab.fitting import fit_series

    sigma, w = 0.01, 5
    t = np.linspace(0, 1, 2000)
    truth = np.stack([0.3 + t, 0.5 + 0 * t, -0.2 + 0 * t], -1)
    m = eulerlab.compose(truth, "ZYX") + sigma * np.random.default_rng(1).standard_normal((2000, 3, 3))
    s = fit_series(m, "ZYX", smooth=w, sigma=sigma if given else None)
    expected = sigma / np.sqrt(w)
    assert abs(np.median(s.fit.sigma) / expected - 1) < 0.05, f"sigma used {np.median(s.fit.sigma):.4g}, " \
                                                              f"expected {expected:.4g}"
    spread, reported = np.std(s.angles[:, 1] - truth[:, 1]), np.median(s.fit.stderr[:, 1])
    assert abs(reported / spread - 1) < 0.1, f"stderr {reported:.4g} vs spread {spread:.4g} of the pitch"


def test_concatenate_equals_one_fit() -> None:
    """The CLI fits large files in chunks; the concatenated result is the fit of all rows."""
    from eulerlab.fitting._results import concatenate

    m = eulerlab.compose(np.random.default_rng(4).uniform(-1, 1, (30, 3)), "ZYX")
    m = m + 0.01 * np.random.default_rng(5).standard_normal(m.shape)
    m[7] = -m[7]  # a reflection: not fitted, reported
    whole, parts = fit(m, "ZYX"), concatenate([fit(m[:11], "ZYX"), fit(m[11:], "ZYX")])
    for name in ("angles", "stderr", "residual", "sigma", "status", "locked", "combination", "result"):
        a, b = getattr(whole, name), getattr(parts, name)
        assert a.shape == b.shape and (np.allclose(a, b, equal_nan=True, atol=1e-12) if a.dtype.kind == "f"
                                       else (a == b).all()), f"{name}: {a} vs {b}"
    with pytest.raises(ValueError, match="different conventions"):
        concatenate([fit(m[:3], "ZYX"), fit(m[:3], "XYZ")])


def test_a_solve_cut_short_is_named_with_optimistix_result() -> None:
    """The iterative path names what optimistix returned: one step is not enough to fit a
    two-axis sequence to a rotation off its family (XYZ angles, all far from zero)."""
    m = eulerlab.compose(np.array([[0.9, 0.7, -0.8], [0.0, 0.0, 0.0]]), "XYZ")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = fit(m, "XZ", max_steps=1, method="iterative")
    assert list(res.result) == ["nonlinear_max_steps_reached", "successful"], (
        f"expected the first row cut short and the identity fitted, got {list(res.result)}")
    assert not res.converged[0] and res.converged[1], f"converged flags {res.converged} do not match the results"
