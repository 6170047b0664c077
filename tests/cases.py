"""Test inputs for the core: the rotation families the accuracy targets speak of.

Each case builds ``n`` matrices for one convention with a fixed seed, so a failure reproduces.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

import eulerlab
from eulerlab import so3
from eulerlab.conventions import Convention

Case = Callable[[Convention, np.random.Generator, int], np.ndarray]


def _angles(conv: Convention, rng: np.random.Generator, n: int, middle: np.ndarray) -> np.ndarray:
    a = rng.uniform(-np.pi, np.pi, (n, 3))
    a[:, 1] = middle
    return a


def _lock_values(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.choice(np.array(conv.lock_values), n)


def haar(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    return so3.random_rotations(n, rng)


def exact_lock(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    """Composed at the lock value (in float64 pi/2 carries its rounding: cos = 6e-17) and in
    degrees (cos(90 deg) == 0 exactly: the entries that vanish at the lock are exact zeros)."""
    a = np.degrees(_angles(conv, rng, n, 0.0))
    a[:, 1] = np.degrees(_lock_values(conv, rng, n))
    half = n // 2
    radians = eulerlab.compose(np.radians(a[:half]), conv)
    degrees = eulerlab.compose(a[half:], conv, degrees=True)
    return np.concatenate([radians, degrees])


def near_lock(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    """Built from angles 1e-17 .. 1e-2 from the lock, on both sides."""
    lock = _lock_values(conv, rng, n)
    inward = np.where(lock > 0, -1.0, 1.0) if conv.is_tait_bryan else np.where(lock > 1, -1.0, 1.0)
    side = rng.choice([-1.0, 1.0], n) if conv.is_tait_bryan else inward
    dist = 10 ** rng.uniform(-17, -2, n)
    return eulerlab.compose(_angles(conv, rng, n, lock + side * dist), conv)


def near_lock_noise(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    """A tiny random rotation (1e-17 .. 1e-2 rad) times a locked one: the small entries are
    unstructured rounding noise, not cos(middle) times something."""
    locked = eulerlab.compose(_angles(conv, rng, n, _lock_values(conv, rng, n)), conv)
    w = rng.standard_normal((n, 3))
    w *= (10 ** rng.uniform(-17, -2, n) / np.linalg.norm(w, axis=1))[:, None]
    return so3.exp(w) @ locked


def boundary(conv: Convention, rng: np.random.Generator, n: int) -> np.ndarray:
    """Every angle drawn from 0, +-pi/2, +-pi (and their float neighbours)."""
    vals = np.array([0.0, np.pi / 2, -np.pi / 2, np.pi, -np.pi])
    a = rng.choice(vals, (n, 3))
    a = np.where(rng.random((n, 3)) < 0.3, np.nextafter(a, rng.choice([-4.0, 4.0], (n, 3))), a)
    return eulerlab.compose(a, conv)


CASES: dict[str, Case] = {
    "haar": haar,
    "exact-lock": exact_lock,
    "near-lock": near_lock,
    "near-lock-noise": near_lock_noise,
    "boundary": boundary,
}
