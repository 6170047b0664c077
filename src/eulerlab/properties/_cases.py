"""Input families ("cases") for the property catalogue, each drawn two ways from one parameter vector.

A case maps a parameter vector ``p`` (a row of floats) to one input (an angle triple, a rotation
matrix or a quaternion, as (x, y, z, w)) with :meth:`Case.build`. The engine draws parameters in
bulk with numpy for the sweep (:meth:`Case.sample`) and with Hypothesis for shrinking
(:meth:`Case.strategy`); the strategies put the lock and the boundary values first, so Hypothesis
shrinks toward them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from hypothesis import strategies as st

from .. import _rotations, so3
from ..conventions import Convention

__all__ = ["ANGLE_CASES", "MATRIX_CASES", "QUATERNION_CASES", "Case"]

Output = Literal["angles", "matrix", "quaternion"]

_BOUNDARY = np.array([0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi])


@dataclass(frozen=True)
class Case:
    """One input family.

    Attributes:
        name: readable id, e.g. ``"near-lock"``.
        output: whether :meth:`build` gives ``"angles"`` (n, k), ``"matrix"`` (n, 3, 3) or
            ``"quaternion"`` (n, 4), as (x, y, z, w).
        width: length of a parameter vector.
        sample_fn: ``(conv, rng, n) -> (n, width)`` parameters.
        strategy_fn: ``conv -> strategy of width-tuples``.
        build_fn: ``(conv, params (n, width)) -> inputs``.
        axes: the numbers of axes (1 to 3) of the sequences the case applies to.
    """

    name: str
    output: Output
    width: int
    sample_fn: Callable[[Convention, np.random.Generator, int], np.ndarray]
    strategy_fn: Callable[[Convention], st.SearchStrategy[tuple[float, ...]]]
    build_fn: Callable[[Convention, np.ndarray], np.ndarray]
    axes: tuple[int, ...] = (1, 2, 3)

    def sample(self, conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
        """(n, width) parameters drawn with numpy."""
        return self.sample_fn(conv, rng, n)

    def strategy(self, conv: Convention) -> st.SearchStrategy[tuple[float, ...]]:
        """A Hypothesis strategy of parameter tuples that shrinks toward locks and boundaries."""
        return self.strategy_fn(conv)

    def build(self, conv: Convention, params: Any) -> np.ndarray:
        """Inputs for (n, width) parameters (a single (width,) row gives a batch of one)."""
        p = np.atleast_2d(np.asarray(params, dtype=float))
        return self.build_fn(conv, p)

    def applies_to(self, conv: Convention) -> bool:
        """False for lock cases on sequences without a lock, and for general rotations on
        sequences with fewer than three axes (they express only a subset of SO(3))."""
        return conv.n_axes in self.axes


# --- parameter helpers ------------------------------------------------------------------------

def _outer(n: int, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(-math.pi, math.pi, n)


_angle = st.one_of(st.sampled_from([0.0, math.pi / 2, -math.pi / 2, math.pi]), st.floats(-math.pi, math.pi))
_degree = st.one_of(st.sampled_from([0.0, 90.0, -90.0, 180.0, 45.0, 30.0]), st.floats(-180.0, 180.0))


def _lock_middle(conv: Convention, index: np.ndarray) -> np.ndarray:
    middle: np.ndarray = np.asarray(conv.lock_values)[index.astype(int)]
    return middle


def _inward(conv: Convention, lock: np.ndarray) -> np.ndarray:
    """+1 where the canonical box lies above the lock value, -1 where below."""
    mean = 0.0 if conv.is_tait_bryan else math.pi / 2
    return np.where(lock > mean, -1.0, 1.0)


# --- angle-valued cases ------------------------------------------------------------------------

def _random_sample(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(-math.pi, math.pi, (n, 3))


def _random_strategy(conv: Convention) -> st.SearchStrategy[tuple[float, ...]]:
    return st.tuples(_angle, _angle, _angle)


def _first_angles(conv: Convention, p: np.ndarray) -> np.ndarray:
    return p[:, : conv.n_axes]


def _lock_angle_sample(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    return np.stack([rng.uniform(-180, 180, n), rng.integers(0, 2, n).astype(float), rng.uniform(-180, 180, n)], -1)


def _lock_angle_strategy(conv: Convention) -> st.SearchStrategy[tuple[float, ...]]:
    return st.tuples(_degree, st.sampled_from([1.0, 0.0]), _degree)


def _lock_angles(conv: Convention, p: np.ndarray) -> np.ndarray:
    """Exact-lock triples (radians) from degrees; build their matrices with degrees=True."""
    return np.stack([np.radians(p[:, 0]), _lock_middle(conv, p[:, 1]), np.radians(p[:, 2])], -1)


def _near_sample(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    return np.stack([_outer(n, rng), rng.integers(0, 2, n).astype(float), 10 ** rng.uniform(-17, -2, n),
                     _outer(n, rng), rng.choice([-1.0, 1.0], n)], -1)


def _near_elements() -> tuple[st.SearchStrategy[float], ...]:
    dist = st.one_of(st.just(0.0), st.sampled_from([1e-17, 1e-16, 1e-12, 1e-8, 1e-4]), st.floats(1e-17, 1e-2))
    return _angle, st.sampled_from([1.0, 0.0]), dist, _angle, st.sampled_from([1.0, -1.0])


def _near_strategy(conv: Convention) -> st.SearchStrategy[tuple[float, ...]]:
    return st.tuples(*_near_elements())


def _near_angles(conv: Convention, p: np.ndarray) -> np.ndarray:
    """Tait–Bryan: either side of the lock (beyond it is a valid, non-canonical triple); proper
    Euler: inside [0, pi]."""
    lock = _lock_middle(conv, p[:, 1])
    side = p[:, 4] if conv.is_tait_bryan else _inward(conv, lock)
    return np.stack([p[:, 0], lock + side * p[:, 2], p[:, 3]], -1)


# --- matrix-valued cases -----------------------------------------------------------------------

def _haar_sample(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.standard_normal((n, 4))


def _haar_strategy(conv: Convention) -> st.SearchStrategy[tuple[float, ...]]:
    comp = st.one_of(st.sampled_from([0.0, 1.0, 0.5]), st.floats(-1, 1))
    return st.tuples(comp, comp, comp, comp)


def _haar_build(conv: Convention, p: np.ndarray) -> np.ndarray:
    scale = np.max(np.abs(p), axis=1, keepdims=True)  # tiny components must not underflow
    q = np.where(scale > 0, p / np.where(scale > 0, scale, 1.0), [0.0, 0.0, 0.0, 1.0])
    return _rotations.quaternion_to_matrix(q)


def _exact_lock_build(conv: Convention, p: np.ndarray) -> np.ndarray:
    deg = np.stack([p[:, 0], np.degrees(_lock_middle(conv, p[:, 1])), p[:, 2]], -1)
    return _rotations.compose(np.round(deg, 12), conv, degrees=True)


def _near_build(conv: Convention, p: np.ndarray) -> np.ndarray:
    return _rotations.compose(_near_angles(conv, p), conv)


def _noise_sample(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    w = rng.standard_normal((n, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    via_quat = rng.integers(0, 2, (n, 1)).astype(float)
    return np.concatenate([_lock_angle_sample(conv, rng, n), w, rng.uniform(-17, -2, (n, 1)), via_quat], axis=1)


def _noise_strategy(conv: Convention) -> st.SearchStrategy[tuple[float, ...]]:
    comp = st.one_of(st.sampled_from([1.0, 0.0]), st.floats(-1, 1))
    expo = st.one_of(st.sampled_from([-16.0, -17.0, -12.0, -8.0]), st.floats(-17, -2))
    return st.tuples(_degree, st.sampled_from([1.0, 0.0]), _degree, comp, comp, comp, expo, st.sampled_from([0.0, 1.0]))


def _noise_build(conv: Convention, p: np.ndarray) -> np.ndarray:
    """A tiny rotation times a locked one; with p[7] = 1 also passed through a quaternion (as
    real pipelines do), which leaves absolute rounding noise of ~1e-16 in the small entries."""
    locked = _exact_lock_build(conv, p[:, :3])
    w = p[:, 3:6]
    norm = np.linalg.norm(w, axis=1, keepdims=True)
    w = np.where(norm > 0, w / np.where(norm > 0, norm, 1.0), [1.0, 0.0, 0.0]) * (10 ** p[:, 6:7])
    m = so3.exp(w) @ locked
    via_quat = _rotations.quaternion_to_matrix(_rotations.matrix_to_quaternion(m))
    out: np.ndarray = np.where((p[:, 7] > 0)[:, None, None], via_quat, m)
    return out


def _boundary_sample(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    idx = rng.integers(0, len(_BOUNDARY), (n, 3)).astype(float)
    nudge = rng.choice([-1.0, 0.0, 0.0, 1.0], (n, 3))
    return np.concatenate([idx, nudge], axis=1)


def _boundary_strategy(conv: Convention) -> st.SearchStrategy[tuple[float, ...]]:
    i = st.sampled_from([0.0, 1.0, 2.0, 3.0, 4.0])
    nudge = st.sampled_from([0.0, 1.0, -1.0])
    return st.tuples(i, i, i, nudge, nudge, nudge)


def _boundary_angles(conv: Convention, p: np.ndarray) -> np.ndarray:
    a: np.ndarray = _BOUNDARY[p[:, :3].astype(int)]
    a = np.where(p[:, 3:] != 0, np.nextafter(a, np.copysign(4.0, p[:, 3:])), a)
    return a[:, : conv.n_axes]


def _boundary_build(conv: Convention, p: np.ndarray) -> np.ndarray:
    return _rotations.compose(_boundary_angles(conv, p), conv)


def _nonorth_sample(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    return np.concatenate([_haar_sample(conv, rng, n), rng.standard_normal((n, 9))], axis=1)


def _nonorth_strategy(conv: Convention) -> st.SearchStrategy[tuple[float, ...]]:
    comp = st.one_of(st.sampled_from([0.0, 1.0]), st.floats(-1, 1))
    return st.tuples(*([comp] * 13))


def _nonorth_build(conv: Convention, p: np.ndarray) -> np.ndarray:
    if conv.n_axes == 3:
        base = _haar_build(conv, p[:, :4])
    else:  # a member of the sequence's family
        base = _rotations.compose(np.pi * p[:, : conv.n_axes], conv)
    # only the perturbation's part off the rotations counts: R S with S symmetric (a tangent one, R W
    # with W antisymmetric, leaves R R^T = I to first order, and the input orthogonal to rounding)
    body = np.swapaxes(base, -1, -2) @ p[:, 4:].reshape(-1, 3, 3)
    sym = body + np.swapaxes(body, -1, -2)
    sym = np.where((np.abs(sym).max(axis=(1, 2)) > 0)[:, None, None], sym, np.diag([1.0, 0.0, 0.0]))
    pert = base @ sym
    # the largest entry of the perturbation is 1e-12: never exactly orthogonal, never underflowing
    pert /= np.max(np.abs(pert), axis=(1, 2), keepdims=True)
    return base + 1e-12 * pert


def _family_build(conv: Convention, p: np.ndarray) -> np.ndarray:
    return _rotations.compose(p[:, : conv.n_axes], conv)


# --- quaternion-valued cases -------------------------------------------------------------------
# Built from the angles as the product of the elementary rotations' quaternions (no matrix in
# between), as integrators and engines hold them: at the exact lock the components a formula tests
# (2 (w y - x z) = 1 for ZYX) come out one rounding either side of their exact values.

def _unit_quaternion(conv: Convention, p: np.ndarray) -> np.ndarray:
    scale = np.max(np.abs(p), axis=1, keepdims=True)  # tiny components must not underflow
    q = np.where(scale > 0, p / np.where(scale > 0, scale, 1.0), [0.0, 0.0, 0.0, 1.0])
    unit: np.ndarray = q / np.linalg.norm(q, axis=1, keepdims=True)
    return unit


def _q_family(conv: Convention, p: np.ndarray) -> np.ndarray:
    return _rotations.compose_quaternion(p[:, : conv.n_axes], conv)


def _q_exact_lock(conv: Convention, p: np.ndarray) -> np.ndarray:
    deg = np.stack([p[:, 0], np.degrees(_lock_middle(conv, p[:, 1])), p[:, 2]], -1)
    return _rotations.compose_quaternion(np.round(deg, 12), conv, degrees=True)


def _q_near(conv: Convention, p: np.ndarray) -> np.ndarray:
    return _rotations.compose_quaternion(_near_angles(conv, p), conv)


def _q_boundary(conv: Convention, p: np.ndarray) -> np.ndarray:
    return _rotations.compose_quaternion(_boundary_angles(conv, p), conv)


def _at_or_near_lock_sample(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    """Near-lock parameters, half of them exactly at the lock (distance 0)."""
    p = _near_sample(conv, rng, n)
    p[rng.random(n) < 0.5, 2] = 0.0
    return p


def _drift_sample(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    return np.concatenate([_at_or_near_lock_sample(conv, rng, n), rng.uniform(-10, -6.7, (n, 1)),
                           rng.choice([-1.0, 1.0], (n, 1))], axis=1)


def _drift_strategy(conv: Convention) -> st.SearchStrategy[tuple[float, ...]]:
    expo = st.one_of(st.sampled_from([-7.0, -6.7, -8.0]), st.floats(-10, -6.7))
    return st.tuples(*_near_elements(), expo, st.sampled_from([1.0, -1.0]))


def _q_drifted(conv: Convention, p: np.ndarray) -> np.ndarray:
    """Norms 1 +- 2e-7 down to 1e-10 (an integrator's drift between renormalisations), at and near the lock."""
    drift: np.ndarray = _q_near(conv, p[:, :5]) * (1.0 + p[:, 6:7] * 10 ** p[:, 5:6])
    return drift


def _q_float32(conv: Convention, p: np.ndarray) -> np.ndarray:
    """Unit quaternions normalised in float32 (as a float32 filter stores them: norms 1 +- 1e-7), at
    and near the lock."""
    q = _q_near(conv, p).astype(np.float32)
    q = q / np.linalg.norm(q, axis=1, keepdims=True).astype(np.float32)
    out: np.ndarray = q.astype(np.float64)
    return out


def _scaled_sample(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    return np.concatenate([_haar_sample(conv, rng, n), rng.uniform(-3, 3, (n, 1))], axis=1)


def _scaled_strategy(conv: Convention) -> st.SearchStrategy[tuple[float, ...]]:
    comp = st.one_of(st.sampled_from([0.0, 1.0, 0.5]), st.floats(-1, 1))
    return st.tuples(comp, comp, comp, comp, st.one_of(st.sampled_from([1.0, -1.0, 0.3]), st.floats(-3, 3)))


def _q_scaled(conv: Convention, p: np.ndarray) -> np.ndarray:
    """Quaternions of norm 1e-3 to 1e3 (never normalised: a sum of weighted quaternions, a raw
    filter state): the rotation of q / |q|."""
    scaled: np.ndarray = _unit_quaternion(conv, p[:, :4]) * 10 ** p[:, 4:5]
    return scaled


_THREE = (3,)
_FEW = (1, 2)


def _case(name: str, output: Output, width: int, sample: Any, strategy: Any, build: Any,
          axes: tuple[int, ...] = (1, 2, 3)) -> Case:
    return Case(name, output, width, sample, strategy, build, axes)


#: Matrix-valued cases (inputs of decompose).
MATRIX_CASES: dict[str, Case] = {
    c.name: c
    for c in [
        _case("haar", "matrix", 4, _haar_sample, _haar_strategy, _haar_build, _THREE),
        _case("family", "matrix", 3, _random_sample, _random_strategy, _family_build, _FEW),
        _case("exact-lock", "matrix", 3, _lock_angle_sample, _lock_angle_strategy, _exact_lock_build, _THREE),
        _case("near-lock", "matrix", 5, _near_sample, _near_strategy, _near_build, _THREE),
        _case("near-lock-noise", "matrix", 8, _noise_sample, _noise_strategy, _noise_build, _THREE),
        _case("boundary", "matrix", 6, _boundary_sample, _boundary_strategy, _boundary_build),
        _case("non-orthogonal", "matrix", 13, _nonorth_sample, _nonorth_strategy, _nonorth_build),
    ]
}

#: Quaternion-valued cases (inputs of from_quaternion), as (x, y, z, w).
QUATERNION_CASES: dict[str, Case] = {
    c.name: c
    for c in [
        _case("haar", "quaternion", 4, _haar_sample, _haar_strategy, _unit_quaternion, _THREE),
        _case("family", "quaternion", 3, _random_sample, _random_strategy, _q_family, _FEW),
        _case("exact-lock", "quaternion", 3, _lock_angle_sample, _lock_angle_strategy, _q_exact_lock, _THREE),
        _case("near-lock", "quaternion", 5, _near_sample, _near_strategy, _q_near, _THREE),
        _case("boundary", "quaternion", 6, _boundary_sample, _boundary_strategy, _q_boundary),
        _case("drifted", "quaternion", 7, _drift_sample, _drift_strategy, _q_drifted, _THREE),
        _case("float32", "quaternion", 5, _at_or_near_lock_sample, _near_strategy, _q_float32, _THREE),
        _case("scaled", "quaternion", 5, _scaled_sample, _scaled_strategy, _q_scaled, _THREE),
    ]
}

#: Angle-valued cases (inputs of compose).
ANGLE_CASES: dict[str, Case] = {
    c.name: c
    for c in [
        _case("random", "angles", 3, _random_sample, _random_strategy, _first_angles),
        _case("lock", "angles", 3, _lock_angle_sample, _lock_angle_strategy, _lock_angles, _THREE),
        _case("near-lock", "angles", 5, _near_sample, _near_strategy, _near_angles, _THREE),
        _case("boundary", "angles", 6, _boundary_sample, _boundary_strategy, _boundary_angles),
    ]
}
