"""Writes imu.csv and imu.npy: 60 orientation readings of a simulated IMU at 20 Hz (ZYX, noise
sigma = 0.01 per matrix entry) whose pitch sweeps from 60 deg through +90 deg and back.

    python examples/make_imu.py
"""

from pathlib import Path

import numpy as np

import eulerlab

HERE = Path(__file__).parent
SIGMA = 0.01

t = np.arange(60) / 20.0
truth = np.stack([0.3 + 0.2 * t, np.radians(60 + 32 * np.sin(np.pi * t / 3)), -0.1 + 0.05 * t], -1)
noisy = eulerlab.compose(truth, "ZYX") + SIGMA * np.random.default_rng(2026).standard_normal((len(t), 3, 3))
np.save(HERE / "imu.npy", noisy)
with open(HERE / "imu.csv", "w") as fh:
    fh.write("t," + ",".join(f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)) + "\n")
    for ti, m in zip(t, noisy):
        fh.write(f"{ti:.2f}," + ",".join(f"{v:.6f}" for v in m.ravel()) + "\n")
