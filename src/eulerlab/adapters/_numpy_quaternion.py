"""numpy-quaternion: ``from_euler_angles(alpha, beta, gamma)`` (R = Rz(alpha) Ry(beta) Rz(gamma),
eulerlab's intrinsic "ZYZ") with ``as_rotation_matrix``, and ``as_euler_angles(from_rotation_matrix(R))``.
Batched."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..targets import BatchedAdapter, require


@dataclass(frozen=True)
class NumpyQuaternionAdapter(BatchedAdapter):
    library: tuple[str, str] = ("quaternion", "numpy-quaternion")
    convention: str = "ZYZ"
    conventions: tuple[str, ...] = ("ZYZ",)

    def compose(self, angles: Any) -> Any:
        quaternion = require("quaternion", "numpy-quaternion")
        return quaternion.as_rotation_matrix(quaternion.from_euler_angles(np.asarray(angles, dtype=float)))

    def decompose(self, matrix: Any) -> Any:
        quaternion = require("quaternion", "numpy-quaternion")
        return quaternion.as_euler_angles(quaternion.from_rotation_matrix(np.asarray(matrix, dtype=float)))


ADAPTER = NumpyQuaternionAdapter()
