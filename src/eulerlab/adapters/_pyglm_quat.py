"""PyGLM in double precision: ``dquat(dvec3(x, y, z))`` and ``eulerAngles(quat_cast(m))``. GLM's
Euler quaternion is Rz(z) Ry(y) Rx(x), eulerlab's extrinsic "xyz" on (x, y, z) (pitch, yaw, roll
in GLM's names). One convention."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..targets import ScalarAdapter, require


@dataclass(frozen=True)
class PyglmAdapter(ScalarAdapter):
    library: tuple[str, str] = ("pyglm.glm", "pyglm")
    convention: str = "xyz"
    conventions: tuple[str, ...] = ("xyz",)

    def compose(self, angles: Any) -> Any:
        glm = require("pyglm.glm", "pyglm")
        a = np.asarray(angles, dtype=float)
        m = glm.mat3_cast(glm.dquat(glm.dvec3(float(a[0]), float(a[1]), float(a[2]))))
        return np.array(m.to_list()).T  # GLM stores columns

    def decompose(self, matrix: Any) -> Any:
        glm = require("pyglm.glm", "pyglm")
        m = np.asarray(matrix, dtype=float)
        cols = [glm.dvec3(*(float(v) for v in m[:, c])) for c in range(3)]
        return np.array(glm.eulerAngles(glm.quat_cast(glm.dmat3(*cols))).to_list())


ADAPTER = PyglmAdapter()
