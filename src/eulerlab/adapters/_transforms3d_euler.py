"""transforms3d.euler: ``euler2mat(ai, aj, ak, axes)`` / ``mat2euler(m, axes)``. Its axes strings
are 's' (static = extrinsic) or 'r' (rotating = intrinsic) plus the axes: 'sxyz' is eulerlab's
"xyz" and 'rxyz' is "XYZ", angles in the same order. All 24 sequences."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..targets import ScalarAdapter, require


def _axes(seq: str) -> str:
    return ("s" if seq.islower() else "r") + seq.lower()


@dataclass(frozen=True)
class Transforms3dAdapter(ScalarAdapter):
    library: tuple[str, str] = ("transforms3d.euler", "transforms3d")
    def compose(self, angles: Any) -> Any:
        euler = require("transforms3d.euler", "transforms3d")
        return euler.euler2mat(*angles, axes=_axes(self.convention))

    def decompose(self, matrix: Any) -> Any:
        euler = require("transforms3d.euler", "transforms3d")
        return np.array(euler.mat2euler(matrix, axes=_axes(self.convention)))


ADAPTER = Transforms3dAdapter()
