"""SO(3) tools: hat/vee, exp/log, projection onto SO(3), geodesic distance, Haar sampling/density.

hat, vee, exp, log, project and geodesic_distance accept numpy or jax arrays (any leading batch
shape) and return the same kind; the jax versions are jit/vmap/grad-safe (exp and log use
series expansions, not divisions, near their removable singularities).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _backend
from .conventions import Convention, convention

__all__ = [
    "exp",
    "geodesic_distance",
    "haar_density",
    "hat",
    "log",
    "project",
    "random_rotations",
    "vee",
]

Array = Any

# Below this angle the series are used: the next omitted terms are < 1e-22 relative.
_SMALL = 1e-3


def _xp_of(x: Array) -> Any:
    if _backend.is_jax(x):
        import jax.numpy as jnp

        return jnp
    return np


def _input(x: Array, name: str, tail: tuple[int, ...]) -> tuple[Any, Array]:
    xp = _xp_of(x)
    if xp is np:
        return np, _backend.as_float_array(x, name, tail)
    _backend.check_tail(x.shape, name, tail)
    return xp, x


def hat(w: Array) -> Array:
    """(..., 3) vectors -> (..., 3, 3) skew-symmetric matrices with hat(w) @ v == cross(w, v)."""
    xp, w = _input(w, "w", (3,))
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    o = xp.zeros_like(x)
    rows = [[o, -z, y], [z, o, -x], [-y, x, o]]
    return xp.stack([xp.stack(r, axis=-1) for r in rows], axis=-2)


def vee(m: Array) -> Array:
    """(..., 3, 3) -> (..., 3): the vector of the skew part, vee(hat(w)) == w."""
    xp, m = _input(m, "matrix", (3, 3))
    return 0.5 * xp.stack(
        [m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], axis=-1
    )


def exp(w: Array) -> Array:
    """Rotation matrices exp(hat(w)) for (..., 3) rotation vectors w (radians), Rodrigues' formula
    ``I + A K + B K^2`` with ``A = sin t / t`` and ``B = 2 sin^2(t/2) / t^2`` (no cancellation)."""
    xp, w = _input(w, "w", (3,))
    t2 = xp.sum(w * w, axis=-1)
    small = t2 < _SMALL**2
    t = xp.sqrt(xp.where(small, 1.0, t2))  # the "double where" keeps gradients finite at 0
    a = xp.where(small, 1 - t2 / 6 + t2 * t2 / 120, xp.sin(t) / t)
    half = xp.sin(0.5 * t) / t
    b = xp.where(small, 0.5 - t2 / 24 + t2 * t2 / 720, 2 * half * half)
    k = hat(w)
    eye = xp.eye(3, dtype=w.dtype)
    return eye + a[..., None, None] * k + b[..., None, None] * (k @ k)


def log(r: Array) -> Array:
    """(..., 3) rotation vectors (radians, norm in [0, pi]) of (..., 3, 3) rotation matrices.

    The angle is ``atan2(|v|, (tr R - 1) / 2)`` with v = vee(R - R^T) / 2 = sin(t) n, accurate at
    every angle; for t < pi/2 the axis is v / |v| (series near 0), beyond it the axis comes from
    the symmetric part (R + R^T) / 2 - cos(t) I = (1 - cos t) n n^T, so the log is accurate near
    pi too, where v vanishes.
    """
    xp, r = _input(r, "matrix", (3, 3))
    v = vee(r)
    c = 0.5 * (r[..., 0, 0] + r[..., 1, 1] + r[..., 2, 2] - 1)
    s2 = xp.sum(v * v, axis=-1)
    s = xp.sqrt(s2)
    t = xp.arctan2(s, c)
    # regular branch: w = t / sin(t) * v
    small = s < _SMALL
    s_safe = xp.where(small, 1.0, s)
    ratio = xp.where(small, 1 + s2 / 6 + 3 * s2 * s2 / 40, t / s_safe)
    w_reg = ratio[..., None] * v
    # near-pi branch: axis from the column of B with the largest diagonal
    sym = 0.5 * (r + xp.swapaxes(r, -1, -2)) - c[..., None, None] * xp.eye(3, dtype=r.dtype)
    diag = xp.stack([sym[..., 0, 0], sym[..., 1, 1], sym[..., 2, 2]], axis=-1)
    k = xp.argmax(diag, axis=-1)
    col = sym[..., :, 0]
    for idx in (1, 2):
        col = xp.where((k == idx)[..., None], sym[..., :, idx], col)
    dkk = xp.max(diag, axis=-1)
    norm = xp.sqrt(xp.where(c < 0, dkk * (1 - c), 1.0))
    n = col / norm[..., None]
    sign = xp.where(xp.sum(n * v, axis=-1) < 0, -1.0, 1.0)
    w_pi = (sign * t)[..., None] * n
    return xp.where((c < 0)[..., None], w_pi, w_reg)


def project(m: Array) -> Array:
    """The nearest rotation (Frobenius norm) to each (..., 3, 3) matrix: the proper SVD
    projection ``U diag(1, 1, det(U V^T)) V^T``. It is the maximum-likelihood rotation under
    i.i.d. Gaussian entry noise. Rows holding NaN or inf give NaN (numpy path)."""
    xp, m = _input(m, "matrix", (3, 3))
    if xp is np:
        finite = np.isfinite(m).all(axis=(-2, -1))
        m = np.where(finite[..., None, None], m, 0.0)
    u, _, vt = xp.linalg.svd(m)
    d = xp.sign(xp.linalg.det(u @ vt))
    d = xp.where(d == 0, 1.0, d)
    u = xp.concatenate([u[..., :2], u[..., 2:] * d[..., None, None]], axis=-1)
    out = u @ vt
    if xp is np:
        out = np.where(finite[..., None, None], out, np.nan)
    return out


def geodesic_distance(r1: Array, r2: Array) -> Array:
    """Rotation angle (radians, in [0, pi]) of R1^T R2 for (..., 3, 3) rotations, computed as
    ``atan2(|vee(A - A^T)| / 2, (tr A - 1) / 2)``: accurate near 0 and near pi."""
    xp, r1 = _input(r1, "r1", (3, 3))
    _, r2 = _input(r2, "r2", (3, 3))
    a = xp.swapaxes(r1, -1, -2) @ r2
    v = vee(a)
    c = 0.5 * (a[..., 0, 0] + a[..., 1, 1] + a[..., 2, 2] - 1)
    return xp.arctan2(xp.sqrt(xp.sum(v * v, axis=-1)), c)


def random_rotations(
    n: int | tuple[int, ...], seed: int | np.random.Generator | None = None, dtype: Any = np.float64
) -> np.ndarray:
    """Haar-uniform random rotations, shape (*n, 3, 3), from normalised Gaussian quaternions."""
    from .rotations import quaternion_to_matrix

    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    shape = (n,) if isinstance(n, int) else tuple(n)
    q = rng.standard_normal((*shape, 4))
    return quaternion_to_matrix(q).astype(dtype, copy=False)


def haar_density(angles: Array, seq: str | Convention, *, degrees: bool = False) -> np.ndarray:
    """Density of the Haar (uniform) measure on SO(3) in Euler coordinates, on the canonical box.

    ``|cos a2| / (8 pi^2)`` (Tait–Bryan) or ``|sin a2| / (8 pi^2)`` (proper Euler), per radian^3
    (per degree^3 if ``degrees``); it integrates to 1 over the canonical box. Zero at the lock.
    """
    conv = convention(seq)
    if conv.n_axes != 3:
        raise ValueError(
            f"the Haar density needs a three-axis sequence, got {conv.seq!r}: {conv.n_axes} angles "
            "parametrise only a lower-dimensional subset of SO(3)"
        )
    a = _backend.as_float_array(angles, "angles", (3,))
    mid = np.deg2rad(a[..., 1]) if degrees else a[..., 1]
    dens = (np.abs(np.cos(mid)) if conv.is_tait_bryan else np.abs(np.sin(mid))) / (8 * math.pi**2)
    return dens * (math.pi / 180) ** 3 if degrees else dens
