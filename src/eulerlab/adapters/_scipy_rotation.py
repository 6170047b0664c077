"""scipy.spatial.transform.Rotation: ``from_euler(seq, a).as_matrix()`` and
``from_matrix(R).as_euler(seq)``, all 24 conventions, radians. Lock warnings are silenced (the
suites measure the behaviour, not the warning)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

from ..targets import BatchedAdapter


@dataclass(frozen=True)
class ScipyAdapter(BatchedAdapter):
    def compose(self, angles: Any) -> Any:
        from scipy.spatial.transform import Rotation

        return Rotation.from_euler(self.convention, angles).as_matrix()

    def decompose(self, matrix: Any) -> Any:
        from scipy.spatial.transform import Rotation

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            return Rotation.from_matrix(matrix).as_euler(self.convention)


ADAPTER = ScipyAdapter()
