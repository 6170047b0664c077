"""fit_series_vectors: frame-by-frame fits are fit_vectors', smoothing fits each window's directions
together (exactly fit_vectors on them), bad frames never enter a window, and the angles stay continuous
through the lock."""

from __future__ import annotations

import numpy as np
import pytest

import eulerlab
from eulerlab.fitting import fit_series_vectors, fit_vectors

REF = np.array([[0.0, 0.0, 1.0], [0.5, 0.0, 0.75**0.5], [0.0, 1.0, 0.0]])


def _recording(n: int, sigma: float, seed: int, pitch: tuple[float, float] = (0.2, 1.2)) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    angles = np.column_stack([np.linspace(0.1, 0.6, n), np.linspace(*pitch, n), np.linspace(-0.3, 0.1, n)])
    rot = eulerlab.compose(angles, "ZYX")
    reference = np.broadcast_to(REF, (n, 3, 3)).copy()
    body = np.einsum("nji,kj->nki", rot, REF) + sigma * rng.normal(size=(n, 3, 3))
    return body, reference, rot


def test_without_smoothing_the_frames_are_fit_vectors() -> None:
    body, reference, _ = _recording(30, 0.01, seed=1)
    res = fit_series_vectors(body, reference, "ZYX", sigma=0.01)
    want = fit_vectors(body, reference, "ZYX", sigma=0.01)
    assert np.array_equal(res.fit.angles, want.angles) and np.array_equal(res.fit.stderr, want.stderr)
    one = fit_series_vectors(body, reference, "ZYX", sigma=0.01, smooth=1)
    diff = np.abs(one.fit.rotation - want.rotation).max()  # sigma enters as weights 1 / sigma^2: rounding
    assert diff < 1e-15, f"a window of 1 is no smoothing: |R - fit_vectors| = {diff:.3g}"


@pytest.mark.parametrize("loss", ["l2", "huber"])
def test_a_window_is_fit_vectors_on_its_directions(loss: str) -> None:
    body, reference, _ = _recording(20, 0.01, seed=2)
    w = np.array([1.0, 0.5, 2.0])
    res = fit_series_vectors(body, reference, "ZYX", weights=w, smooth=5, loss=loss)
    for t in (0, 1, 10, 19):  # the ends have shorter windows
        lo, hi = max(0, t - 2), min(20, t + 3)
        want = fit_vectors(body[lo:hi].reshape(-1, 3), reference[lo:hi].reshape(-1, 3), "ZYX",
                           weights=np.tile(w, hi - lo), loss=loss)
        diff = np.abs(res.fit.rotation[t] - want.rotation).max()
        assert diff < 1e-12, f"frame {t}: |R - fit_vectors(window)| = {diff:.3g} [{loss}]"
        assert np.allclose(res.fit.stderr[t], want.stderr, rtol=1e-9, atol=0), f"frame {t}: stderr differs"


def test_smoothing_divides_the_error_by_about_the_root_of_the_window() -> None:
    body, reference, rot = _recording(2000, 0.01, seed=3)
    raw = fit_series_vectors(body, reference, "ZYX", sigma=0.01)
    smooth = fit_series_vectors(body, reference, "ZYX", sigma=0.01, smooth=9)
    e_raw = eulerlab.so3.geodesic_distance(rot, raw.fit.rotation)
    e_smooth = eulerlab.so3.geodesic_distance(rot, smooth.fit.rotation)
    ratio = np.sqrt(np.mean(e_raw**2) / np.mean(e_smooth**2))
    assert 2.6 < ratio < 3.3, f"RMS error divided by {ratio:.2f} with 9 frames, expected ~3"
    assert np.median(smooth.fit.stderr[:, 1] / raw.fit.stderr[:, 1]) == pytest.approx(1 / 3, rel=0.02)


def test_bad_frames_keep_their_status_and_stay_out_of_the_windows() -> None:
    body, reference, _ = _recording(12, 0.01, seed=4)
    body[5, 0, 1] = np.nan
    body[7, 2] = 0.0
    res = fit_series_vectors(body, reference, "ZYX", smooth=3)
    assert res.fit.status[5] == "non-finite" and res.fit.status[7] == "zero-length vector"
    assert np.isnan(res.angles[[5, 7]]).all() and np.isfinite(np.delete(res.angles, [5, 7], axis=0)).all()
    got = res.fit.rotation[6]
    want = fit_vectors(body[6], reference[6], "ZYX")
    assert np.abs(got - want.rotation).max() < 1e-12, "frame 6's window (5, 6, 7) holds only frame 6"


def test_per_frame_sigma_is_exact() -> None:
    body, reference, _ = _recording(9, 0.01, seed=5)
    sig = np.linspace(0.005, 0.02, 9)
    res = fit_series_vectors(body, reference, "ZYX", sigma=sig, smooth=3)
    want = fit_vectors(body[3:6].reshape(-1, 3), reference[3:6].reshape(-1, 3), "ZYX", sigma=1.0,
                       weights=np.repeat(1 / sig[3:6] ** 2, 3))
    assert np.abs(res.fit.rotation[4] - want.rotation).max() < 1e-12
    assert np.allclose(res.fit.stderr[4], want.stderr, rtol=1e-12)


def test_angles_stay_continuous_through_the_lock() -> None:
    body, reference, _ = _recording(400, 1e-4, seed=6, pitch=(1.2, 1.95))  # pitch passes +90 deg
    res = fit_series_vectors(body, reference, "ZYX", sigma=1e-4, smooth=3)
    canonical = np.degrees(np.abs(eulerlab.ambiguity.wrap(np.diff(res.fit.angles, axis=0)))).max()
    steps = np.degrees(np.abs(np.diff(res.angles, axis=0))).max(axis=0)
    assert canonical > 150, f"the canonical angles should flip at the lock (largest step {canonical:.1f} deg)"
    assert steps[1] < 0.5 and steps.max() < 20, f"largest steps per angle {steps.round(2)} deg"


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"smooth": 4}, "odd window"),
    ({"timestamps": np.arange(3)}, "one time per sample"),
    ({"seq": "ZY"}, "three-axis"),
], ids=["even-window", "timestamps", "two-axes"])
def test_bad_arguments(kwargs: dict, message: str) -> None:
    body, reference, _ = _recording(6, 0.01, seed=7)
    seq = kwargs.pop("seq", "ZYX")
    with pytest.raises(ValueError, match=message):
        fit_series_vectors(body, reference, seq, **kwargs)


def test_one_set_is_refused_with_the_way_out() -> None:
    with pytest.raises(ValueError, match="use fit_vectors for one set"):
        fit_series_vectors(REF, REF, "ZYX")


@pytest.mark.parametrize("smooth", [None, 1, 5])
def test_empty_series_give_empty_results(smooth: int | None) -> None:
    """Found by the fuzz tests: the windowed sums of an empty series raised numpy's "window shape
    cannot be larger than input array shape"."""
    from eulerlab.fitting import fit_series

    res = fit_series(np.empty((0, 3, 3)), "ZYX", smooth=smooth)
    assert res.angles.shape == (0, 3) and res.fit.status.shape == (0,)
