"""Round-trip error against distance to the lock: where an implementation starts to lose accuracy.

:func:`lock_profile` builds rotations at exact distances ``d`` from the locked set of a convention
(``d = 0`` and ``10**-18 .. 1`` rad, both lock values, random outer angles), decomposes them with
the implementation under test, recomposes with eulerlab's reference and records
``max |compose(decompose(R)) - R|`` per matrix. The report plots it per convention
(:func:`~eulerlab.properties.lock_profile_plot`).

"Lock profile" is this curve only: the ``--profile`` timings of ``eulerlab fit`` are
``cli._timings.Timings``, and Hypothesis settings profiles are the test suite's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .. import _rotations, ambiguity
from .._json import JsonObject, strict_object
from ..conventions import Convention, convention
from ..targets import Target

__all__ = ["LockProfile", "lock_profile"]

_AXES = "XYZ"


@dataclass(frozen=True)
class LockProfile:
    """Round-trip errors of one implementation and convention near the lock.

    Attributes:
        target: the implementation's name.
        seq: the convention.
        distance: (n,) geodesic distance (rad) of each input rotation from the locked set, as
            measured from the matrix itself (0 at an exact lock).
        error: (n,) max-abs entry error of the reference compose of the decomposed angles; ``inf``
            where the implementation raised or returned a non-finite value.
        raised: (n,) True where the implementation raised.
    """

    target: str
    seq: str
    distance: NDArray[np.float64]
    error: NDArray[np.float64]
    raised: NDArray[np.bool_]

    def worst(self) -> float:
        """The largest error over all inputs (inf when some call failed)."""
        return float(np.max(self.error)) if self.error.size else 0.0

    def to_json(self) -> JsonObject:
        """Plain strict-JSON-ready lists (an inf error is ``null``, listed in ``error_nonfinite``)."""
        data = strict_object({"target": self.target, "seq": self.seq, "distance": self.distance,
                                            "error": self.error, "raised": self.raised})
        return data


def _axis(index: int, angles_deg: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(_rotations.compose(angles_deg[:, None], _AXES[index], degrees=True), dtype=np.float64)


def near_lock_rotations(conv: Convention, distances: NDArray[np.float64], rng: np.random.Generator
                        ) -> NDArray[np.float64]:
    """(n, 3, 3) rotations exactly ``distances`` (rad) from the lock of ``conv``: the product
    ``R_i(a) R_j(lock) R_j(+-d) R_k(b)`` of the intrinsic axes with the lock value taken in exact
    degrees, so that even d = 1e-18 is not lost to the rounding of pi/2."""
    i, j, k = conv.intrinsic_axes
    n = len(distances)
    lock_deg = np.degrees(np.asarray(conv.lock_values))[rng.integers(0, 2, n)]
    side = rng.choice([-1.0, 1.0], n) if conv.is_tait_bryan else np.where(lock_deg > 90, -1.0, 1.0)
    outer = rng.uniform(-180.0, 180.0, (n, 2))
    step = _rotations.compose((side * distances)[:, None], _AXES[j])
    return _axis(i, outer[:, 0]) @ _axis(j, lock_deg) @ step @ _axis(k, outer[:, 1])


def lock_profile(target: Target, seq: str | None = None, *, decades: tuple[int, int] = (-18, 0),
                 per_decade: int = 2, samples: int = 6, seed: int = 0) -> LockProfile | None:
    """Measure the round-trip error of ``target`` (for ``seq``, default its own convention) at
    distances ``0`` and ``10**decades[0] .. 10**decades[1]`` rad (``per_decade`` points a decade,
    ``samples`` rotations each). None when the target has no decompose or the convention no lock.

    Args:
        target: a loaded target.
        seq: the convention (None: the target's own).
        decades: the powers of ten of the smallest and largest distances, radians.
        per_decade: distances per decade.
        samples: rotations at each distance.
        seed: the rotations' seed.

    Returns:
        A :class:`~eulerlab.properties.LockProfile` (``distance``, ``error``, ``raised``), or None.

    Examples:
        >>> import numpy as np
        >>> from eulerlab.properties import load_target, lock_profile
        >>> profile = lock_profile(load_target("eulerlab", isolate=False), "ZYX")
        >>> profile.seq, float(np.nanmax(profile.error)) < 1e-14    # the error at each distance from the lock
        ('ZYX', True)
    """
    tgt = target if seq is None or seq == target.seq else target.for_seq(seq)
    conv = convention(tgt.seq)
    if tgt.decompose_fn is None or not conv.has_lock:
        return None
    lo, hi = decades
    grid = np.concatenate([[0.0], np.logspace(lo, hi, (hi - lo) * per_decade + 1)])
    d = np.repeat(grid, samples)
    m = near_lock_rotations(conv, d, np.random.default_rng(seed))
    res = tgt.decompose(m)
    with np.errstate(invalid="ignore"):
        back = _rotations.compose(np.where(np.isfinite(res.values), res.values, 0.0), conv)
        err = np.max(np.abs(back - m), axis=(1, 2))
    bad = res.failed | ~np.isfinite(res.values).all(axis=1)
    err = np.where(bad, np.inf, err)
    dist = np.asarray(ambiguity.lock_distance_matrix(m, conv), dtype=float)
    return LockProfile(tgt.name, conv.seq, dist, err, res.failed)
