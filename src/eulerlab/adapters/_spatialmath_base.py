"""spatialmath.base (Peter Corke's toolbox): ``rpy2r(roll, pitch, yaw, order)`` / ``tr2rpy(R,
order)`` and ``eul2r`` / ``tr2eul`` (ZYZ). Its ``order`` names the axes of (yaw, pitch, roll):
'zyx' is R = Rz(yaw) Ry(pitch) Rx(roll), i.e. eulerlab's extrinsic "xyz" on (roll, pitch, yaw);
'xyz' is extrinsic "zyx"; 'yxz' is extrinsic "zxy"; eul2r is intrinsic "ZYZ"."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..targets import ScalarAdapter, require

_RPY_ORDER = {"xyz": "zyx", "zyx": "xyz", "zxy": "yxz"}


@dataclass(frozen=True)
class SpatialmathAdapter(ScalarAdapter):
    library: tuple[str, str] = ("spatialmath.base", "spatialmath-python")
    convention: str = "xyz"
    conventions: tuple[str, ...] = ("xyz", "zyx", "zxy", "ZYZ")

    def compose(self, angles: Any) -> Any:
        base = require("spatialmath.base", "spatialmath-python")
        a = np.asarray(angles, dtype=float)
        if self.convention == "ZYZ":
            return base.eul2r(*a)
        return base.rpy2r(*a, order=_RPY_ORDER[self.convention])

    def decompose(self, matrix: Any) -> Any:
        base = require("spatialmath.base", "spatialmath-python")
        m = np.asarray(matrix, dtype=float)
        if self.convention == "ZYZ":
            return base.tr2eul(m)
        return base.tr2rpy(m, order=_RPY_ORDER[self.convention])


ADAPTER = SpatialmathAdapter()
