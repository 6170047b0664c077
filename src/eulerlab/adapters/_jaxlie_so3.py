"""jaxlie.SO3: ``from_rpy_radians(roll, pitch, yaw)`` / ``as_rpy_radians()``, R = Rz(yaw) Ry(pitch)
Rx(roll): eulerlab's extrinsic "xyz" on (roll, pitch, yaw). Run with JAX's x64 enabled for the
call (scoped), so that the algorithm, not float32, is what is measured."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..targets import ScalarAdapter, require


@dataclass(frozen=True)
class JaxlieAdapter(ScalarAdapter):
    library: tuple[str, str] = ("jaxlie", "jaxlie")
    convention: str = "xyz"
    conventions: tuple[str, ...] = ("xyz",)

    def compose(self, angles: Any) -> Any:
        jaxlie = require("jaxlie", "jaxlie")
        import jax

        a = np.asarray(angles, dtype=float)
        with jax.enable_x64(True):
            return np.asarray(jaxlie.SO3.from_rpy_radians(*(float(v) for v in a)).as_matrix())

    def decompose(self, matrix: Any) -> Any:
        jaxlie = require("jaxlie", "jaxlie")
        import jax
        import jax.numpy as jnp

        with jax.enable_x64(True):
            rpy = jaxlie.SO3.from_matrix(jnp.asarray(np.asarray(matrix, dtype=float))).as_rpy_radians()
            return np.array([float(rpy.roll), float(rpy.pitch), float(rpy.yaw)])


ADAPTER = JaxlieAdapter()
