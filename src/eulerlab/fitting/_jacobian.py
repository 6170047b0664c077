"""The body-frame Jacobian of compose: the one every fit uses (the closed-form, robust and vector
covariances, the one- and two-axis fits' angle-space curvature, and the gradient of
:func:`~eulerlab.fitting.search`'s objective).

Column j of B is vee(R^T dR/da_j), the body-frame rotation rate per unit rate of angle j. With R
the product of the elementary rotations in multiplication order, the column of the rotation at
position m is (the product of the rotations from m on)^T times its axis: exact, numpy, for one,
two or three axes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .. import _rotations
from ..conventions import Convention

__all__ = ["body_jacobian"]


def body_jacobian(angles: NDArray[np.float64], conv: Convention) -> NDArray[np.float64]:
    """(n, 3, k): column j is vee(R^T dR/da_j) for angles (n, k) radians in argument order
    (k = ``conv.n_axes``)."""
    k = conv.n_axes
    order = list(range(k)) if conv.intrinsic else list(range(k))[::-1]  # argument index at each position
    axes = conv.intrinsic_axes
    elementary = [_rotations.compose(angles[:, order[m], None], "XYZ"[axes[m]]) for m in range(k)]
    out = np.empty((len(angles), 3, k))
    tail = np.broadcast_to(np.eye(3), (len(angles), 3, 3))
    for m in reversed(range(k)):
        tail = elementary[m] @ tail
        out[:, :, order[m]] = tail[:, axes[m], :]  # row axes[m] of tail = tail^T e_axis
    return out
