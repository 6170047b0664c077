"""Study: an accelerometer + magnetometer recording whose pitch passes +90 deg, fitted frame by frame
by eulerlab's ``fit_vectors`` and as a series by ``fit_series_vectors`` (continuity through the
lock, 5-frame smoothing) and, on the same data, by ``ahrs``'s TRIAD, QUEST and Davenport
estimators and scipy's ``Rotation.align_vectors``.

The body pitches from 30 to 150 deg (so the ZYX pitch rises to +90 deg and comes back, while yaw
and roll flip by 180 deg) with a slow yaw and roll on top. The heading comes from the field's
horizontal part (cos 60 deg = 0.5), so every estimator's attitude error is ~0.012 / 0.5 rad. Gravity (0, 0, 1) and a
field with 60 deg dip are measured in the body frame with direction noise 0.003 rad (accelerometer)
and 0.012 rad (magnetometer); eulerlab and QUEST/Davenport get the optimal weights (1 / sigma^2),
TRIAD trusts the accelerometer fully, scipy gets the same weights. Reported: the attitude error of
each estimator (RMS over all frames and within 5 deg of the lock), the ZYX angles' largest frame-to-
frame jump (what a user plotting angles sees at the lock: the canonical angles flip yaw and roll by
~180 deg there) and the same after ``ambiguity.unwrap`` (each frame the class member nearest the
previous one; what is left is the free combination a1 - a3 wandering with the noise), and
eulerlab's standard errors against the spread over 200 noise realisations (within 10%). The series
fit's angles are continuous where the canonical ones flip (pitch moves by under 1 deg a frame; what
moves a1 and a3 more near the lock is the free combination, which the data do not fix) and its
smoothing divides the attitude error by ~sqrt(5). ``ahrs`` is a test extra, not a dependency.
Writes ``sensor_study.csv`` and ``sensor_study.png``.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import eulerlab
from eulerlab import ambiguity, so3
from eulerlab.fitting import fit_series_vectors, fit_vectors

#: the module's study fixture runs once per session: its tests stay on one xdist worker
pytestmark = pytest.mark.xdist_group("sensor-study")

ahrs = pytest.importorskip("ahrs", reason="the sensor study compares with ahrs (pip install ahrs, a test extra)")

T, DIP = 400, 60.0
SIGMA_ACC, SIGMA_MAG = 0.003, 0.012
GRAVITY = np.array([0.0, 0.0, 1.0])
FIELD = np.array([math.cos(math.radians(DIP)), 0.0, math.sin(math.radians(DIP))])
WEIGHTS = np.array([1.0, (SIGMA_ACC / SIGMA_MAG) ** 2])  # relative to the accelerometer's sigma


def _trajectory() -> np.ndarray:
    t = np.linspace(0, 1, T)
    tilt = np.radians(30 + 120 * t)  # the turn about y: ZYX pitch rises to +90 deg at t = 0.5 and falls back
    return eulerlab.compose(np.column_stack([0.4 + 0.3 * t, tilt, -0.2 + 0.2 * t]), "ZYX")


def _measure(rot: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    acc = rot.transpose(0, 2, 1) @ GRAVITY + SIGMA_ACC * rng.normal(size=(len(rot), 3))
    mag = rot.transpose(0, 2, 1) @ FIELD + SIGMA_MAG * rng.normal(size=(len(rot), 3))
    return acc, mag


def _estimators(acc: np.ndarray, mag: np.ndarray) -> dict[str, np.ndarray]:
    """Each estimator's rotations R (reference = R @ body), (T, 3, 3)."""
    from ahrs import Quaternion
    from ahrs.filters import QUEST, TRIAD, Davenport

    body = np.stack([acc, mag], axis=1)
    reference = np.broadcast_to(np.stack([GRAVITY, FIELD]), body.shape)
    unit = body / np.linalg.norm(body, axis=2, keepdims=True)
    triad, quest = TRIAD(v1=GRAVITY, v2=FIELD), QUEST(magnetic_dip=DIP, weights=WEIGHTS / WEIGHTS.sum())
    dav = Davenport(magnetic_dip=DIP, weights=WEIGHTS / WEIGHTS.sum())
    return {
        "eulerlab fit_vectors": fit_vectors(body, reference, "ZYX", weights=WEIGHTS, sigma=SIGMA_ACC).rotation,
        # TRIAD returns the matrix that maps the world frame to the body frame: R is its transpose
        "ahrs TRIAD": np.stack([triad.estimate(a, m).T for a, m in zip(acc, mag)]),
        "ahrs QUEST": np.stack([Quaternion(quest.estimate(a, m)).to_DCM() for a, m in zip(acc, mag)]),
        "ahrs Davenport": np.stack([Quaternion(dav.estimate(a, m)).to_DCM() for a, m in zip(acc, mag)]),
        "scipy align_vectors": np.stack([Rotation.align_vectors(reference[i], unit[i], weights=WEIGHTS)[0]
                                         .as_matrix() for i in range(len(acc))]),
    }


def _attitude_error_deg(truth: np.ndarray, est: np.ndarray) -> np.ndarray:
    return np.degrees(so3.geodesic_distance(truth, est))


def test_every_estimator_reads_the_noise_free_data_exactly() -> None:
    """The frame conventions above are right: without noise every estimator returns the truth."""
    rot = _trajectory()
    body = rot.transpose(0, 2, 1)
    for name, est in _estimators(body @ GRAVITY, body @ FIELD).items():
        worst = float(_attitude_error_deg(rot, est).max())
        assert worst < 1e-6, f"{name}: {worst:.3g} deg from the truth on noise-free data"


@pytest.fixture(scope="module")
def study(study_out: Path) -> dict[str, dict[str, float]]:
    rot = _trajectory()
    truth = eulerlab.decompose(rot, "ZYX")
    near = np.abs(np.abs(truth[:, 1]) - math.pi / 2) < math.radians(5)
    acc, mag = _measure(rot, np.random.default_rng(3))
    rows, errors = {}, {}
    for name, est in _estimators(acc, mag).items():
        err = _attitude_error_deg(rot, est)
        errors[name] = err
        angles = eulerlab.decompose(est, "ZYX")
        jump = np.degrees(np.abs(ambiguity.wrap(np.diff(angles, axis=0)))).max()
        smooth = ambiguity.unwrap(angles, "ZYX")  # the class member nearest the previous frame's
        smooth_jump = np.degrees(np.abs(np.diff(smooth, axis=0))).max()
        rows[name] = {"rms_deg": float(np.sqrt(np.mean(err**2))),
                      "rms_near_lock_deg": float(np.sqrt(np.mean(err[near] ** 2))),
                      "max_deg": float(err.max()), "largest_zyx_step_deg": float(jump),
                      "largest_step_unwrapped_deg": float(smooth_jump)}
    series = fit_series_vectors(np.stack([acc, mag], 1), np.broadcast_to(np.stack([GRAVITY, FIELD]), (T, 2, 3)), "ZYX",
                                weights=WEIGHTS, sigma=SIGMA_ACC, smooth=5)
    err = _attitude_error_deg(rot, series.fit.rotation)
    errors["eulerlab fit_series_vectors, smooth 5"] = err
    steps = np.degrees(np.abs(np.diff(series.angles, axis=0))).max(axis=0)
    rows["eulerlab fit_series_vectors, smooth 5"] = {
        "rms_deg": float(np.sqrt(np.mean(err**2))), "rms_near_lock_deg": float(np.sqrt(np.mean(err[near] ** 2))),
        "max_deg": float(err.max()), "largest_step_a1_deg": float(steps[0]), "largest_step_a2_deg": float(steps[1]),
        "largest_step_a3_deg": float(steps[2])}
    # eulerlab's standard errors against the spread over noise realisations
    runs = 200
    rng = np.random.default_rng(4)
    frames = np.flatnonzero(~near)[::10]
    draws = np.empty((runs, len(frames), 3))
    comb = np.empty((runs, int(near.sum())))
    reported = None
    for i in range(runs):
        acc, mag = _measure(rot, rng)
        res = fit_vectors(np.stack([acc, mag], 1), np.broadcast_to(np.stack([GRAVITY, FIELD]), (T, 2, 3)), "ZYX",
                          weights=WEIGHTS, sigma=SIGMA_ACC)
        draws[i] = ambiguity.wrap(res.angles[frames] - truth[frames])
        comb[i] = ambiguity.wrap(res.combination[near] - (truth[near, 0] + res.kappa[near] * truth[near, 2]))
        reported = res if reported is None else reported
    assert reported is not None
    spread = draws.std(axis=0)
    rows["eulerlab stderr / spread"] = {
        "a1": float(np.median(reported.stderr[frames, 0] / spread[:, 0])),
        "a2": float(np.median(reported.stderr[frames, 1] / spread[:, 1])),
        "a3": float(np.median(reported.stderr[frames, 2] / spread[:, 2])),
        "combination_near_lock": float(np.median(reported.combination_stderr[near] / comb.std(axis=0))),
    }
    with open(study_out / "sensor_study.csv", "w") as fh:
        fh.write("row,quantity,value\n")
        for name, r in rows.items():
            for key, value in r.items():
                fh.write(f"{name},{key},{value:.6g}\n")
    fig, ax = plt.subplots(figsize=(8, 4))
    pitch = np.degrees(truth[:, 1])
    for name, err in errors.items():
        ax.plot(err, lw=0.8, label=f"{name} (RMS {rows[name]['rms_deg']:.3f} deg)")
    ax.fill_between(np.arange(T), 0, 1, where=near, color="0.9", transform=ax.get_xaxis_transform(),
                    label="within 5 deg of the lock")
    ax.set(xlabel=f"frame (ZYX pitch {pitch.min():.0f} .. {pitch.max():.0f} deg)", ylabel="attitude error (deg)",
           yscale="log", title="accelerometer + magnetometer through pitch = +90 deg")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(study_out / "sensor_study.png", dpi=110)
    plt.close(fig)
    return rows


def test_eulerlab_is_as_accurate_as_the_optimal_estimators(study: dict[str, dict[str, float]]) -> None:
    ours = study["eulerlab fit_vectors"]
    for name in ("ahrs QUEST", "ahrs Davenport", "scipy align_vectors"):
        assert ours["rms_deg"] <= 1.02 * study[name]["rms_deg"], f"eulerlab {ours} vs {name} {study[name]}"
    assert ours["rms_deg"] < study["ahrs TRIAD"]["rms_deg"], "weighting both sensors must beat TRIAD"
    assert ours["rms_near_lock_deg"] < 1.5 * ours["rms_deg"], f"the attitude error must not grow at the lock: {ours}"
    # the canonical angles flip by ~180 deg at the lock; unwrapped, what is left is the free combination
    # a1 - a3 wandering with the noise (tens of degrees between frames for every estimator: the data
    # do not fix it there, which is what fit_series smooths)
    assert ours["largest_zyx_step_deg"] > 2 * ours["largest_step_unwrapped_deg"], ours


@pytest.mark.parametrize("quantity", ["a1", "a2", "a3", "combination_near_lock"])
def test_standard_errors_match_the_spread(study: dict[str, dict[str, float]], quantity: str) -> None:
    ratio = study["eulerlab stderr / spread"][quantity]
    assert abs(ratio - 1) < 0.10, f"{quantity}: reported stderr / observed spread = {ratio:.3f} (want within 10%)"


def test_the_series_is_continuous_and_smoothing_divides_the_error(study: dict[str, dict[str, float]]) -> None:
    frames, series = study["eulerlab fit_vectors"], study["eulerlab fit_series_vectors, smooth 5"]
    ratio = frames["rms_deg"] / series["rms_deg"]
    assert 1.8 < ratio < 2.6, f"5-frame smoothing divided the RMS error by {ratio:.2f}, expected ~sqrt(5) = 2.24"
    assert series["largest_step_a2_deg"] < 1.0, f"pitch must move smoothly: largest step {series}"
    # no flips of ~180 deg (the canonical angles' steps); a1 and a3 move with the free combination near the lock
    assert max(series["largest_step_a1_deg"], series["largest_step_a3_deg"]) < 30, series
    assert frames["largest_zyx_step_deg"] > 150, f"the canonical angles flip at the lock: {frames}"
