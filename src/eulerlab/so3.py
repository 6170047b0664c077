"""SO(3) tools: hat/vee, exp/log, projection onto SO(3), geodesic distance, Haar sampling/density.

hat, vee, exp, log, project and geodesic_distance accept numpy or jax arrays (any leading batch
shape) and return the same kind; the jax versions are jit/vmap/grad-safe (exp and log use
series expansions, not divisions, near their removable singularities).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, overload

import numpy as np

from . import _args, _dask
from ._rotations import quaternion_to_matrix
from ._typing import ArrayLike, DTypeLike, FloatArray, NumericArray
from ._validation import ORTHOGONALITY_TOL, invalid_rows
from .conventions import Convention, convention

if TYPE_CHECKING:
    from ._typing import JaxArray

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


# Below this angle the series are used: the next omitted terms are < 1e-22 relative.
_SMALL = 1e-3


#: The default orthogonality tolerance of the functions that need rotations (decompose's).
_TOL = ORTHOGONALITY_TOL


def _input(x: NumericArray, name: str, tail: tuple[int, ...]) -> tuple[Any, NumericArray]:
    return _args.real_array_xp(name, x, tail)


def _rotations(x: NumericArray, name: str, tol: float, invalid: str) -> tuple[Any, NumericArray, NumericArray]:
    """(xp, array, mask of rows that are not rotations), raising unless ``invalid == "nan"``."""
    _args.choice("invalid", invalid, ("raise", "nan"))
    tol = _args.tolerance("tol", tol)
    xp, r = _input(x, name, (3, 3))
    return xp, r, invalid_rows(xp, r, tol, invalid, name)


@overload
def hat(w: JaxArray) -> JaxArray: ...  # type: ignore[overload-overlap]


@overload
def hat(w: ArrayLike) -> FloatArray: ...


@_args.nan_in_nan_out
def hat(w: Any) -> Any:
    """(..., 3) vectors -> (..., 3, 3) skew-symmetric matrices with hat(w) @ v == cross(w, v).

    Args:
        w: (..., 3) vectors (numpy or jax).

    Returns:
        (..., 3, 3) skew-symmetric matrices.

    Raises:
        ValueError: a wrong shape or a non-real dtype.

    Examples:
        >>> from eulerlab import so3
        >>> so3.hat([1.0, 2.0, 3.0]).tolist()
        [[0.0, -3.0, 2.0], [3.0, 0.0, -1.0], [-2.0, 1.0, 0.0]]
    """
    xp, w = _input(w, "w", (3,))
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    o = xp.zeros_like(x)
    rows = [[o, -z, y], [z, o, -x], [-y, x, o]]
    return xp.stack([xp.stack(r, axis=-1) for r in rows], axis=-2)


@overload
def vee(m: JaxArray) -> JaxArray: ...  # type: ignore[overload-overlap]


@overload
def vee(m: ArrayLike) -> FloatArray: ...


@_args.nan_in_nan_out
def vee(m: Any) -> Any:
    """(..., 3, 3) -> (..., 3): the vector of the skew part, vee(hat(w)) == w (exactly, also for
    entries near the float limit, where the difference of two entries would overflow).

    Args:
        m: (..., 3, 3) matrices (numpy or jax); only the skew part is read.

    Returns:
        (..., 3) vectors.

    Raises:
        ValueError: a wrong shape or a non-real dtype.

    Examples:
        >>> from eulerlab import so3
        >>> so3.vee(so3.hat([1.0, 2.0, 3.0])).tolist()
        [1.0, 2.0, 3.0]
    """
    xp, m = _input(m, "matrix", (3, 3))

    def half_diff(a: NumericArray, b: NumericArray) -> NumericArray:
        d = 0.5 * (a - b)
        alt = 0.5 * a - 0.5 * b  # differs from d only below the normal range; used where d overflowed
        return xp.where(xp.isinf(d) & xp.isfinite(alt), alt, d)

    return xp.stack([half_diff(m[..., 2, 1], m[..., 1, 2]), half_diff(m[..., 0, 2], m[..., 2, 0]),
                     half_diff(m[..., 1, 0], m[..., 0, 1])], axis=-1)


@overload
def exp(w: JaxArray) -> JaxArray: ...  # type: ignore[overload-overlap]


@overload
def exp(w: ArrayLike) -> FloatArray: ...


@_args.nan_in_nan_out
def exp(w: Any) -> Any:
    """Rotation matrices exp(hat(w)) for (..., 3) rotation vectors w (radians), Rodrigues' formula
    ``I + A K + B K^2`` with ``A = sin t / t`` and ``B = 2 sin^2(t/2) / t^2`` (no cancellation).

    Any finite w is accepted: on the numpy path a vector so long that |w|^2 nears overflow
    (|w| > 1e153 in float64, 4e18 in float32) is first reduced to the same rotation with its
    angle reduced into (-pi, pi] (a norm beyond the float range is a ValueError). NaN or inf
    give NaN.

    Args:
        w: (..., 3) rotation vectors, radians (numpy or jax).

    Returns:
        (..., 3, 3) rotation matrices.

    Raises:
        ValueError: a wrong shape or dtype, a norm beyond the float range.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import so3
        >>> (so3.exp([0.0, 0.0, np.pi / 2]).round(12) + 0.0).tolist()   # a quarter turn about z
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    xp, w = _input(w, "w", (3,))
    if xp is np:
        with np.errstate(invalid="ignore", over="ignore"):  # NaN or inf in: NaN out; the series branch of
            return _exp(np, _reduce_huge(w))  # long vectors may overflow where it is not used
    return _exp(xp, w)


def _exp(xp: Any, w: NumericArray) -> NumericArray:
    t2 = xp.sum(w * w, axis=-1)
    small = t2 < _SMALL**2
    t = xp.sqrt(xp.where(small, 1.0, t2))  # the "double where" keeps gradients finite at 0
    a = xp.where(small, 1 - t2 / 6 + t2 * t2 / 120, xp.sin(t) / t)
    half = xp.sin(0.5 * t) / t
    b = xp.where(small, 0.5 - t2 / 24 + t2 * t2 / 720, 2 * half * half)
    k = hat(w)
    eye = xp.eye(3, dtype=w.dtype)
    return eye + a[..., None, None] * k + b[..., None, None] * (k @ k)


def _reduce_huge(w: np.ndarray) -> np.ndarray:
    """``w`` with the rows whose squared norm overflows replaced by ``n * t'`` with t' = |w| reduced into (-pi, pi]."""
    with np.errstate(over="ignore", invalid="ignore"):
        huge = (np.sum(w * w, axis=-1) > np.finfo(w.dtype).max / 16) & np.isfinite(w).all(axis=-1)
    if not huge.any():
        return w
    big = w[huge]
    s = np.max(np.abs(big), axis=-1, keepdims=True)
    with np.errstate(over="ignore"):
        t = s * np.sqrt(np.sum((big / s) ** 2, axis=-1, keepdims=True))
    if not np.isfinite(t).all():
        i = int(np.flatnonzero(huge)[int(np.flatnonzero(~np.isfinite(t[:, 0]))[0])])
        raise ValueError(f"w row {i} has a norm beyond the float range ({w.reshape(-1, 3)[i].tolist()}); "
                         "expected a rotation vector whose length (the angle, radians) is a float")
    out = w.copy()
    out[huge] = (big / s) / (t / s) * np.arctan2(np.sin(t), np.cos(t))  # sin/cos reduce t exactly
    return out


@overload
def log(r: JaxArray, *, tol: float = ..., invalid: str = ...) -> JaxArray: ...  # type: ignore[overload-overlap]


@overload
def log(r: ArrayLike, *, tol: float = ..., invalid: str = ...) -> FloatArray: ...


def log(r: Any, *, tol: float = _TOL, invalid: str = "raise") -> Any:
    """(..., 3) rotation vectors (radians, norm in [0, pi]) of (..., 3, 3) rotation matrices.

    Rows that are not rotations (a reflection, or further than ``tol`` in max |R R^T - I| from
    orthogonal: the zero matrix, 1e200 R) raise a ValueError naming the row, or give NaN with
    ``invalid="nan"``; NaN or inf entries give NaN.

    The angle is ``atan2(|v|, (tr R - 1) / 2)`` with v = vee(R - R^T) / 2 = sin(t) n, accurate at
    every angle; for t < pi/2 the axis is v / |v| (series near 0), beyond it the axis comes from
    the symmetric part (R + R^T) / 2 - cos(t) I = (1 - cos t) n n^T, so the log is accurate near
    pi too, where v vanishes.

    Args:
        r: (..., 3, 3) rotation matrices (numpy or jax).
        tol: the largest max |R R^T - I| accepted as a rotation.
        invalid: ``"raise"`` (default) or ``"nan"`` for rows that are not rotations.

    Returns:
        (..., 3) rotation vectors, radians, norm in [0, pi].

    Raises:
        ValueError: a row that is not a rotation (with ``invalid="raise"``), a wrong shape or dtype,
            a bad ``tol`` or ``invalid``.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import so3
        >>> so3.log(so3.exp([0.1, -0.2, 0.3])).round(12).tolist()
        [0.1, -0.2, 0.3]
    """
    xp, r, bad = _rotations(r, "matrix", tol, invalid)
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        w = _log(xp, r)
    return xp.where(bad[..., None], xp.nan, w)


def _log(xp: Any, r: NumericArray) -> NumericArray:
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


@overload
def project(m: JaxArray) -> JaxArray: ...  # type: ignore[overload-overlap]


@overload
def project(m: ArrayLike) -> FloatArray: ...


def project(m: Any) -> Any:
    """The nearest rotation (Frobenius norm) to each (..., 3, 3) matrix: the proper SVD
    projection ``U diag(1, 1, det(U V^T)) V^T``. It is the maximum-likelihood rotation under
    i.i.d. Gaussian entry noise. Any real matrix is accepted: the projection is scale-invariant
    (1e200 R and 1e-200 R give R; each row is divided by its largest entry first, so the SVD
    cannot overflow), and where it is not unique (rank-deficient input, e.g. the zero matrix,
    which gives I) one of the nearest rotations is returned. Rows holding NaN or inf give NaN
    (numpy path). A dask array (n, 3, 3) gives a lazy dask result, chunk by chunk.

    Args:
        m: (..., 3, 3) real matrices (numpy, jax, or a dask array chunked along the batch).

    Returns:
        (..., 3, 3) rotation matrices (det +1).

    Raises:
        ValueError: a wrong shape or a non-real dtype.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import so3
        >>> R = so3.project(np.eye(3) + 0.01)      # the nearest rotation (proper SVD)
        >>> bool(np.allclose(R @ R.T, np.eye(3))), round(float(np.linalg.det(R)), 12)
        (True, 1.0)
    """
    if _dask.is_dask(m):
        return _dask.map_rows(project, m, "matrix", (3, 3))
    xp, m = _input(m, "matrix", (3, 3))
    if xp is np:
        finite = np.isfinite(m).all(axis=(-2, -1))
        m = np.where(finite[..., None, None], m, 0.0)
        scale = np.max(np.abs(m), axis=(-2, -1), keepdims=True)
        m = m / np.where(scale > 0, scale, 1.0)
    u, _, vt = xp.linalg.svd(m)
    d = xp.sign(xp.linalg.det(u @ vt))
    d = xp.where(d == 0, 1.0, d)
    u = xp.concatenate([u[..., :2], u[..., 2:] * d[..., None, None]], axis=-1)
    out = u @ vt
    if xp is np:
        out = np.where(finite[..., None, None], out, np.nan)
    return out


@overload
def geodesic_distance(r1: JaxArray, r2: JaxArray | ArrayLike, *, tol: float = ...,  # type: ignore[overload-overlap]
                      invalid: str = ...) -> JaxArray: ...


@overload
def geodesic_distance(r1: ArrayLike, r2: ArrayLike, *, tol: float = ..., invalid: str = ...) -> FloatArray: ...


def geodesic_distance(r1: Any, r2: Any, *, tol: float = _TOL, invalid: str = "raise") -> Any:
    """Rotation angle (radians, in [0, pi]) of R1^T R2 for (..., 3, 3) rotations (batch shapes
    broadcast), computed as ``atan2(|vee(A - A^T)| / 2, (tr A - 1) / 2)``: accurate near 0 and
    near pi. Rows that are not rotations are refused as by :func:`log` (``tol``, ``invalid``).

    Args:
        r1: (..., 3, 3) rotation matrices.
        r2: (..., 3, 3) rotation matrices, broadcast against ``r1``.
        tol: the largest max |R R^T - I| accepted as a rotation.
        invalid: ``"raise"`` (default) or ``"nan"`` for rows that are not rotations.

    Returns:
        (...) angles, radians in [0, pi].

    Raises:
        ValueError: a row that is not a rotation (with ``invalid="raise"``), a wrong shape or dtype,
            a bad ``tol`` or ``invalid``.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import so3
        >>> round(float(so3.geodesic_distance(np.eye(3), so3.exp([0.0, 0.3, 0.0]))), 12)   # radians
        0.3
    """
    xp, r1, bad1 = _rotations(r1, "r1", tol, invalid)
    _, r2, bad2 = _rotations(r2, "r2", tol, invalid)
    try:
        batch = np.broadcast_shapes(tuple(r1.shape[:-2]), tuple(r2.shape[:-2]))
    except ValueError:
        raise ValueError(f"r1 and r2 must have broadcastable batch shapes, got shapes {tuple(r1.shape)} and "
                         f"{tuple(r2.shape)}") from None
    with np.errstate(invalid="ignore", over="ignore"):  # rows with NaN/inf (or refused): NaN
        a = xp.swapaxes(r1, -1, -2) @ r2
        v = vee(a)
        c = 0.5 * (a[..., 0, 0] + a[..., 1, 1] + a[..., 2, 2] - 1)
        d = xp.arctan2(xp.sqrt(xp.sum(v * v, axis=-1)), c)
    return xp.where(xp.broadcast_to(bad1, batch) | xp.broadcast_to(bad2, batch), xp.nan, d)


def random_rotations(
    n: int | tuple[int, ...], seed: int | np.random.Generator | None = None, dtype: DTypeLike = np.float64
) -> FloatArray:
    """Haar-uniform random rotations, shape (*n, 3, 3), from normalised Gaussian quaternions.

    Args:
        n: the batch shape, an integer >= 0 or a tuple of them.
        seed: None, an integer >= 0 or a numpy Generator.
        dtype: float32 or float64.

    Returns:
        (*n, 3, 3) rotation matrices.

    Raises:
        ValueError: a negative or non-integer ``n``, a bad ``seed`` or ``dtype``.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import so3
        >>> so3.random_rotations(5, np.random.default_rng(0)).shape
        (5, 3, 3)
    """
    seed = _args.seed("seed", seed, generator=True)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    if isinstance(n, tuple):
        shape = tuple(_args.count(f"n[{i}]", k, minimum=0) for i, k in enumerate(n))
    else:
        shape = (_args.count("n", n, minimum=0),)
    try:
        dt = np.dtype(dtype)
    except TypeError:
        dt = np.dtype(object)
    if dt not in (np.float32, np.float64):
        raise ValueError(f"dtype must be float32 or float64, got {_args.show(dtype)}")
    q = rng.standard_normal((*shape, 4))
    return quaternion_to_matrix(q).astype(dt, copy=False)


@_args.nan_in_nan_out
def haar_density(angles: ArrayLike, seq: str | Convention, *, degrees: bool = False) -> FloatArray:
    """Density of the Haar (uniform) measure on SO(3) in Euler coordinates, on the canonical box.

    ``|cos a2| / (8 pi^2)`` (Tait–Bryan) or ``|sin a2| / (8 pi^2)`` (proper Euler), per radian^3
    (per degree^3 if ``degrees``); it integrates to 1 over the canonical box. Zero at the lock.

    Args:
        angles: (..., 3) angles of a three-axis ``seq``.
        seq: the convention.
        degrees: the angles (and the density's unit) are in degrees.

    Returns:
        (...) densities.

    Raises:
        ValueError: a convention with fewer than three axes, a wrong shape or dtype.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import so3
        >>> so3.haar_density([[0.0, 0.0, 0.0], [0.0, np.pi / 2, 0.0]], "ZYX").round(6).tolist()   # zero at the lock
        [0.012665, 0.0]
    """
    conv = convention(seq)
    degrees = _args.flag("degrees", degrees)
    if conv.n_axes != 3:
        raise ValueError(
            f"the Haar density needs a three-axis sequence, got {conv.seq!r}: {conv.n_axes} angles "
            "parametrise only a lower-dimensional subset of SO(3)"
        )
    a = _args.real_array("angles", angles, (3,))
    mid = np.deg2rad(a[..., 1]) if degrees else a[..., 1]
    dens: FloatArray = (np.abs(np.cos(mid)) if conv.is_tait_bryan else np.abs(np.sin(mid))) / (8 * math.pi**2)
    return dens * (math.pi / 180) ** 3 if degrees else dens
