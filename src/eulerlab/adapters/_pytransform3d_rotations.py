"""pytransform3d.rotations: ``matrix_from_euler(e, i, j, k, extrinsic)`` /
``euler_from_matrix(R, i, j, k, extrinsic)`` with axis indices 0, 1, 2. All 24 sequences."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..targets import ScalarAdapter, require


def _args(seq: str) -> tuple[int, int, int, bool]:
    i, j, k = ("xyz".index(c) for c in seq.lower())
    return i, j, k, seq.islower()


@dataclass(frozen=True)
class Pytransform3dAdapter(ScalarAdapter):
    library: tuple[str, str] = ("pytransform3d.rotations", "pytransform3d")
    def compose(self, angles: Any) -> Any:
        pr = require("pytransform3d.rotations", "pytransform3d")
        return pr.matrix_from_euler(angles, *_args(self.convention))

    def decompose(self, matrix: Any) -> Any:
        pr = require("pytransform3d.rotations", "pytransform3d")
        return pr.euler_from_matrix(matrix, *_args(self.convention), strict_check=True)


ADAPTER = Pytransform3dAdapter()
