"""Probe a target: the readings (:class:`~eulerlab._readings.Reading`) that reproduce what its
compose or decompose does.

The search space is :func:`~eulerlab._readings.readings` for the target's number of axes: every
sequence with that many axes x the orders of the angles x transposed or not x the angle units. A
reading reproduces a direction when it matches the target on every probe input to 1e-6. The root
causes (:mod:`._root_causes`) choose one reading for both directions from these lists.
"""

from __future__ import annotations

import numpy as np

from .. import so3
from .._readings import Reading, readings
from ..targets import Target

__all__ = ["probe_compose", "probe_decompose"]

#: The largest max-abs matrix difference at which a reading reproduces a probe.
_MATCH = 1e-6
#: Probe inputs per direction.
_PROBES = 8


def _simplest_first(found: list[Reading]) -> list[Reading]:
    return sorted(found, key=lambda r: (not r.in_order, r.transposed, r.unit != "radians"))


def probe_compose(target: Target, rng: np.random.Generator) -> list[Reading]:
    """The readings whose compose equals the target's compose on random angles, simplest first
    (``[]`` when the target's answers are not finite)."""
    angles = rng.uniform(-1.4, 1.4, (_PROBES, target.conv.n_axes))
    got = target.compose(angles).values
    if not np.isfinite(got).all():
        return []
    return _simplest_first([r for r in readings(target.conv.n_axes)
                            if np.max(np.abs(r.compose(angles) - got)) < _MATCH])


def probe_decompose(target: Target, rng: np.random.Generator) -> list[Reading]:
    """The readings whose compose maps the target's decompose outputs back to the rotations it was
    given, simplest first (``[]`` when the target's answers are not finite). Three axes are probed
    with Haar-random rotations; fewer axes express only their own family, so each reading is
    probed with members of its family."""
    n = target.conv.n_axes
    if n == 3:
        matrices = so3.random_rotations(_PROBES, rng)
        out = target.decompose(matrices).values
        if not np.isfinite(out).all():
            return []
        return _simplest_first([r for r in readings(n) if np.max(np.abs(r.compose(out) - matrices)) < _MATCH])
    angles = rng.uniform(-1.2, 1.2, (_PROBES, n))
    found = []
    for r in readings(n):
        m = r.compose(angles)
        out = target.decompose(m).values
        if np.isfinite(out).all() and np.max(np.abs(r.compose(out) - m)) < _MATCH:
            found.append(r)
    return _simplest_first(found)
