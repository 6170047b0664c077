"""Study: a sensor-like series (an IMU/AHRS orientation at 100 Hz, noise sigma = 0.003) whose
pitch passes through +90 degrees. The fitted series must be continuous (no class-move jumps),
flag the samples near the lock, and keep the identifiable combination (yaw - roll for ZYX at
+90) on the truth throughout, while yaw and roll individually are not identified there.
Writes ``series_through_lock.png`` and ``series_through_lock.csv``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import eulerlab
from eulerlab import ambiguity
from eulerlab.fitting import fit_series, series_plot

SIGMA = 0.003


def test_series_through_the_lock(study_out: Path) -> None:
    t = np.arange(0, 4, 0.01)
    yaw = 0.4 + 0.3 * t
    pitch = np.pi / 2 + 0.25 * np.sin(np.pi * (t - 2) / 4)
    roll = -0.2 + 0.1 * np.sin(2 * t)
    truth = np.stack([yaw, pitch, roll], -1)
    rng = np.random.default_rng(11)
    m = eulerlab.compose(truth, "ZYX") + SIGMA * rng.standard_normal((len(t), 3, 3))
    s = fit_series(m, "ZYX", sigma=SIGMA, smooth=5, timestamps=t)
    steps = np.abs(np.diff(s.angles, axis=0))
    comb_err = ambiguity.wrap((s.angles[:, 0] - s.angles[:, 2]) - (yaw - roll))
    with open(study_out / "series_through_lock.csv", "w") as fh:
        fh.write("t,yaw,pitch,roll,near_lock,combination_error\n")
        for i in range(len(t)):
            fh.write(f"{t[i]:.2f},{s.angles[i, 0]:.6f},{s.angles[i, 1]:.6f},{s.angles[i, 2]:.6f},"
                     f"{int(s.near_lock[i])},{comb_err[i]:.2e}\n")
    series_plot(s, study_out / "series_through_lock.png", truth=truth,
                title=f"ZYX through pitch = +90 deg, sigma = {SIGMA}")
    assert s.near_lock.any() and not s.near_lock[np.abs(pitch - np.pi / 2) > 0.05].any()
    assert steps.max() < 1.0, f"a jump of {steps.max():.3g} rad: the series is not continuous"
    assert np.max(np.abs(comb_err)) < 0.01, f"yaw - roll off the truth by {np.max(np.abs(comb_err)):.3g}"
