"""The seed lecture notes' ``euler(alpha, theta, beta) = Rz(beta) Ry(theta) Rx(alpha)``, exactly as
the notes write it (extrinsic ``"xyz"`` with the angles in argument order, radians, one at a time).

Both functions transcribe the notes, mistakes included, so that ``eulerlab check`` has something
real to find:

* ``compose`` multiplies out the matrix as printed, whose entry r12 reads
  ``s_alpha c_theta c_beta - c_alpha s_beta``; the product has ``s_alpha s_theta c_beta - ...``.
* ``decompose`` takes ``theta = asin(-r31)`` (not clamped: a matrix one ulp past the lock raises),
  treats ``theta = +-pi/2`` as the lock only when ``r31`` is exactly ``-+1``, and there sets
  ``beta = 0`` and ``alpha = atan2(r12, r13)`` for both signs; at ``theta = -pi/2`` that is off by
  pi (it must be ``atan2(-r12, -r13)``).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["XZ_MATRIX", "compose", "convention", "decompose"]

#: The notes' convention: R = Rz(beta) Ry(theta) Rx(alpha) with arguments (alpha, theta, beta).
convention = "xyz"
batched = False

#: The notes' worked two-axis example R_XZ = Rx(x) Rz(z), as printed there (4 digits, so slightly
#: non-orthogonal; r12 = -0.2598 is misprinted: -sin(15 deg) = -0.2588). The notes read x = 30 deg,
#: z = 15 deg from it.
XZ_MATRIX = np.array([[0.9659, -0.2598, 0.0], [0.2241, 0.8365, -0.5], [0.1294, 0.4830, 0.8660]])


def compose(angles: np.ndarray) -> np.ndarray:
    """(alpha, theta, beta) radians -> the 3x3 matrix the notes print (r12 as misprinted)."""
    alpha, theta, beta = (float(v) for v in angles)
    ca, sa, ct, st, cb, sb = (math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta),
                              math.cos(beta), math.sin(beta))
    return np.array([
        [ct * cb, sa * ct * cb - ca * sb, sa * sb + ca * st * cb],
        [ct * sb, sa * st * sb + ca * cb, sb * st * ca - cb * sa],
        [-st, ct * sa, ct * ca],
    ])


def decompose(matrix: np.ndarray) -> np.ndarray:
    """3x3 rotation matrix -> (alpha, theta, beta) radians, by the notes' steps 1 and 2 and their
    lock case."""
    r = np.asarray(matrix, dtype=float)
    theta = math.asin(-r[2, 0])  # step 1: -s_theta = r31
    if abs(r[2, 0]) == 1.0:  # "what about when theta = pi/2 or -pi/2?": let beta = 0
        return np.array([math.atan2(r[0, 1], r[0, 2]), theta, 0.0])
    beta = math.atan2(r[1, 0], r[0, 0])  # step 2
    alpha = math.atan2(r[2, 1], r[2, 2])
    return np.array([alpha, theta, beta])
