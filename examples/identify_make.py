"""Writes identify_matrices.csv and identify_angles.csv: 40 rows of a log at 10 Hz whose angle file
says "t,roll,pitch,yaw" in degrees and whose matrices are the passive (transposed) aerospace
rotation Rz(yaw) Ry(pitch) Rx(roll). ``eulerlab identify`` should find that without being told.

    python examples/identify_make.py
    eulerlab identify --matrices examples/identify_matrices.csv --angles examples/identify_angles.csv
"""

from pathlib import Path

import numpy as np

import eulerlab

HERE = Path(__file__).parent

t = np.arange(40) / 10.0
roll = 10 * np.sin(2 * np.pi * t / 4)
pitch = 5 + 20 * np.sin(2 * np.pi * t / 3)
yaw = 30 + 45 * t
# the files hold 6 decimals: the matrices are made from the angles as written
angles = np.round(np.stack([roll, pitch, yaw], axis=-1), 6) + 0.0  # + 0.0: no -0.000000 in the file
matrices = np.swapaxes(eulerlab.compose(angles[:, ::-1], "ZYX", degrees=True), -1, -2)

with open(HERE / "identify_angles.csv", "w") as fh:
    fh.write("t,roll,pitch,yaw\n")
    for ti, a in zip(t, angles, strict=True):
        fh.write(f"{ti:.1f}," + ",".join(f"{v:.6f}" for v in a) + "\n")
with open(HERE / "identify_matrices.csv", "w") as fh:
    fh.write("t," + ",".join(f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)) + "\n")
    for ti, m in zip(t, matrices, strict=True):
        fh.write(f"{ti:.1f}," + ",".join(f"{v:.12f}" for v in m.ravel()) + "\n")
