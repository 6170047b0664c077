"""nlopt searches: bounds (gimbal limits, arcs across the +-pi seam), constraints, the
derivative-free fallback, and the multi-start search that returns the whole class."""

from __future__ import annotations

import math

import numpy as np
import pytest

import eulerlab
import eulerlab.fitting
from eulerlab import ambiguity, so3
from eulerlab.fitting import global_search, search

RNG = np.random.default_rng(0)


def _noisy(angles: list[float], seq: str = "ZYX", sigma: float = 0.01) -> np.ndarray:
    return eulerlab.compose(angles, seq) + sigma * RNG.standard_normal((3, 3))


@pytest.mark.parametrize("seq", ["ZYX", "zxz", "XZ"])
def test_unbounded_search_is_the_least_squares_fit(seq: str) -> None:
    m = _noisy([0.4, 0.3, -0.8][: len(seq)], seq)
    r = search(m, seq)
    expected = eulerlab.fitting.fit(m, seq).angles
    assert np.max(np.abs(ambiguity.wrap(r.angles - expected))) < 1e-6, (r.angles, expected)


def test_global_search_returns_both_class_members() -> None:
    m = _noisy([0.4, 0.3, -0.8])
    g = global_search(m, "ZYX", n_starts=24)
    assert len(g.members) == 2, [x.angles for x in g.members]
    a, b = (np.array(x.angles) for x in g.members)
    assert abs(g.members[0].misfit - g.members[1].misfit) < 1e-12
    assert np.max(np.abs(ambiguity.wrap(ambiguity.alternate(a, "ZYX") - b))) < 1e-6


def test_gimbal_limit_clamps_the_pitch() -> None:
    m = eulerlab.compose([0.4, math.radians(85), -0.8], "ZYX")
    limits = [(-math.pi, math.pi), (math.radians(-80), math.radians(80)), (-math.pi, math.pi)]
    r = search(m, "ZYX", bounds=limits)
    assert math.degrees(r.angles[1]) == pytest.approx(80, abs=1e-6)
    assert r.misfit > 1e-3, "the limited fit cannot reach the data"


@pytest.mark.parametrize("yaw_deg", [178.0, -178.0, 171.0])
def test_a_yaw_arc_across_the_seam_has_no_spurious_minimum(yaw_deg: float) -> None:
    m = eulerlab.compose([math.radians(yaw_deg), 0.2, 0.1], "ZYX")
    arc = [(math.radians(170), math.radians(190)), (-1.5, 1.5), (-math.pi, math.pi)]
    r = search(m, "ZYX", bounds=arc)
    assert r.misfit < 1e-20, f"yaw {yaw_deg}: stuck at {np.degrees(r.angles)} (misfit {r.misfit})"
    assert math.degrees(ambiguity.wrap(r.angles[0] - math.radians(yaw_deg))) == pytest.approx(0, abs=1e-6)


def test_constraints_use_cobyla() -> None:
    m = eulerlab.compose([0.9, 0.2, 0.9], "ZYX")
    r = search(m, "ZYX", constraints=[lambda a: a[0] + a[2] - 1.0])  # a1 + a3 <= 1
    assert r.angles[0] + r.angles[2] <= 1.0 + 1e-6 and "COBYLA" in r.algorithm


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="bounds must give 3"):
        search(so3.random_rotations(1, seed=0)[0], "ZYX", bounds=[(0, 1)])
    with pytest.raises(ValueError, match="one \\(3, 3\\) matrix"):
        search(np.zeros((2, 3, 3)), "ZYX")


def test_fit_with_bounds_delegates_to_the_search() -> None:
    m = np.stack([eulerlab.compose([0.4, math.radians(p), -0.8], "ZYX") for p in (30.0, 85.0)])
    limits = [(-math.pi, math.pi), (math.radians(-80), math.radians(80)), (-math.pi, math.pi)]
    res = eulerlab.fitting.fit(m, "ZYX", sigma=0.01, bounds=limits)
    np.testing.assert_allclose(np.degrees(res.angles[:, 1]), [30.0, 80.0], atol=1e-6)
    assert res.residual[0] < 1e-9 < res.residual[1]


def test_at_the_lock_the_family_is_one_minimum() -> None:
    m = eulerlab.compose([20.0, 90.0, 35.0], "ZYX", degrees=True)
    g = global_search(m, "ZYX", n_starts=16)
    assert len(g.members) == 1 and g.misfit < 1e-20, [(x.angles, x.misfit) for x in g.members]
    a = np.array(g.members[0].angles)
    assert math.degrees(ambiguity.wrap(a[0] - a[2])) == pytest.approx(-15.0, abs=1e-5)
