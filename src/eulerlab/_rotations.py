"""compose / decompose Euler angles to and from rotation matrices and unit quaternions.

All functions take any leading batch shape, keep float32 as float32 and float64 as float64, return
numpy for numpy (or list) input and jax for jax input. The jax path is pure ``jax.numpy`` and works
under ``jit``, ``vmap`` and ``grad`` (gradients are finite away from the lock). JAX computes in
float32 unless the caller enabled x64; eulerlab never changes that setting, and numpy input never
goes through jax, so numpy float64 is always computed in float64.

Accuracy (float64, measured by the test-suite over all 24 three-axis sequences, Haar-random, exact
locks, 1e-17 .. 1e-2 from the lock, and near-lock matrices whose small entries are rounding
noise): max |compose(decompose(R)) - R| <= 1.5e-15; float32: <= 1e-6. There is no threshold: see
:mod:`eulerlab._kernels` for the method. numpy float64 batches run on its compiled twin,
:mod:`eulerlab._ckernels` (the same method in one pass of C), when that was built.

Bad input (checked by :mod:`eulerlab._args`, by dtype and shape only, so the checks cost O(1) per
call): complex, object, text and float128 arrays, wrong shapes, non-bool flags and tolerances
that are negative, NaN, inf or not real numbers raise a ValueError naming the argument and the
value. Matrices that are not rotations (reflections such as -I, the zero matrix, 1e200 R) raise
a ValueError naming the row, or give NaN with ``invalid="nan"``; NaN or inf entries give NaN.
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING, Any, Literal, overload

import numpy as np

from . import _args, _backend, _ckernels, _dask, _kernels
from ._kernels import LOCK_POLICIES, LockPolicy
from ._typing import ArrayLike, FloatArray, NumericArray
from ._validation import OK, ORTHOGONALITY_TOL, invalid_rows, matrix_status, raise_for_rows, surely_ok
from .ambiguity import nearest
from .conventions import Convention, convention

if TYPE_CHECKING:
    from ._typing import DaskArray, JaxArray

__all__ = [
    "compose",
    "decompose",
    "compose_quaternion",
    "decompose_quaternion",
    "matrix_to_quaternion",
    "quaternion_to_matrix",
    "ORTHOGONALITY_TOL",
    "LOCK_POLICIES",
]

Invalid = Literal["raise", "nan"]



@overload
def compose(angles: JaxArray, seq: str | Convention, *,  # type: ignore[overload-overlap]
            degrees: bool = ...) -> JaxArray: ...


@overload
def compose(angles: DaskArray, seq: str | Convention, *,
            degrees: bool = ...) -> DaskArray: ...


@overload
def compose(angles: ArrayLike, seq: str | Convention, *, degrees: bool = ...) -> FloatArray: ...


def compose(angles: Any, seq: str | Convention, *, degrees: bool = False) -> Any:
    """Rotation matrices from Euler angles.

    Args:
        angles: (..., n) angles in ``seq``'s argument order, n = number of axes (1 to 3); radians
            unless ``degrees``. A scalar is accepted for one-axis sequences.
        seq: sequence string (``"ZYX"`` intrinsic, ``"xyz"`` extrinsic, ``"XZ"``, ...) or preset.
        degrees: angles in degrees; multiples of 90 are then exact (cos(90 deg) == 0).

    Returns:
        (..., 3, 3) rotation matrices, numpy or jax like the input, same float dtype (a dask array
        (n, n_axes) gives a lazy dask array (n, 3, 3), chunk by chunk).

    Examples:
        >>> import numpy as np, eulerlab
        >>> R = eulerlab.compose([np.pi / 2, 0.0, 0.0], "ZYX")   # yaw 90 degrees
        >>> (R.round(12) + 0.0).tolist()
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
        >>> eulerlab.compose([[10.0, 20.0, 30.0], [40.0, 50.0, 60.0]], "xyz", degrees=True).shape   # a batch
        (2, 3, 3)
    """
    conv = convention(seq)
    degrees = _args.flag("degrees", degrees)
    if _dask.is_dask(angles):  # lazy, chunk by chunk (eulerlab._dask)
        def rows(a: np.ndarray) -> np.ndarray:
            return compose(a, conv, degrees=degrees)

        return _dask.map_rows(rows, angles, "angles", (conv.n_axes,))
    if _backend.is_jax(angles):
        import jax.numpy as jnp

        a = _jax_float(angles, "angles")
        if conv.n_axes == 1 and a.ndim == 0:
            a = a[None]
        _backend.check_tail(a.shape, "angles", (conv.n_axes,))
        ent = _kernels.compose_entries(jnp, [a[..., k] for k in range(conv.n_axes)], conv, degrees)
        return jnp.stack([jnp.stack(row, axis=-1) for row in ent], axis=-2)

    a = _args.real_array("angles", angles)
    if conv.n_axes == 1 and a.ndim == 0:
        a = a[None]
    _backend.check_tail(a.shape, "angles", (conv.n_axes,))
    batch = a.shape[:-1]
    flat = a.reshape(-1, conv.n_axes)
    out = np.empty((flat.shape[0], 3, 3), dtype=a.dtype)
    lib = _ckernels.library() if a.dtype == np.float64 else None
    if lib is not None:
        flat = np.ascontiguousarray(flat)

    def run(rows: slice) -> None:
        if lib is not None:  # the same method in one pass of C, to 2 ulps (see eulerlab._ckernels)
            _ckernels.compose(lib, flat[rows], conv, degrees, out[rows])
            return
        chunk = np.ascontiguousarray(flat[rows].T)  # angle-major: each angle contiguous
        ent = _kernels.compose_entries(np, list(chunk), conv, degrees)
        o = out[rows]
        for r in range(3):
            for c in range(3):
                o[:, r, c] = ent[r][c]

    with np.errstate(invalid="ignore"):
        _backend.chunked(run, flat.shape[0])
    return out.reshape(*batch, 3, 3)


@overload
def decompose(matrix: JaxArray, seq: str | Convention, *,  # type: ignore[overload-overlap]
              degrees: bool = ..., lock: LockPolicy = ..., reference: ArrayLike | None = ..., invalid: Invalid = ...,
              tol: float = ...) -> JaxArray: ...


@overload
def decompose(matrix: DaskArray, seq: str | Convention, *, degrees: bool = ..., lock: LockPolicy = ...,
              reference: ArrayLike | None = ..., invalid: Invalid = ..., tol: float = ...) -> DaskArray: ...


@overload
def decompose(matrix: ArrayLike, seq: str | Convention, *, degrees: bool = ..., lock: LockPolicy = ...,
              reference: ArrayLike | None = ..., invalid: Invalid = ..., tol: float = ...) -> FloatArray: ...


def decompose(
    matrix: Any,
    seq: str | Convention,
    *,
    degrees: bool = False,
    lock: LockPolicy = "third",
    reference: ArrayLike | None = None,
    invalid: Invalid = "raise",
    tol: float = ORTHOGONALITY_TOL,
) -> Any:
    """Euler angles from rotation matrices.

    Args:
        matrix: (..., 3, 3) rotation matrices.
        seq: sequence string or preset (see :func:`eulerlab.conventions.convention`).
        degrees: return degrees instead of radians.
        lock: split policy at the *exact* lock, where only ``a1 + a3`` or ``a1 - a3`` is defined:
            ``"third"`` (default, as the seed notes and scipy) sets the last angle to 0, ``"first"``
            the first, ``"split"`` shares the combination equally. Near (not at) the lock the
            angles come from the data, continuously.
        reference: optional (..., n) angles (same units); return, instead of the canonical
            triple, the member of each rotation's equivalence class nearest to it (see
            :func:`eulerlab.ambiguity.nearest`).
        invalid: what a row that is not a rotation does: ``"raise"`` a ValueError naming the
            first bad row, or ``"nan"``: that row's angles are NaN and the rest of the batch is
            returned. NaN or inf entries always give NaN angles (never an error). Huge finite
            entries (1e200 R) are not rescaled: such a row is "far from orthogonal" like any
            other (the checks themselves cannot overflow).
        tol: largest accepted max |R R^T - I|: a finite real number >= 0.

    Returns:
        (..., n) angles in ``seq``'s argument order: outer angles in [-pi, pi], the middle one in
        [-pi/2, pi/2] (Tait–Bryan) or [0, pi] (proper Euler); lazy, chunk by chunk, for a dask
        array (n, 3, 3).

    Raises:
        ValueError: wrong shape or dtype, or (``invalid="raise"``) a reflection or a matrix
            further than ``tol`` from orthogonal.

    Examples:
        >>> import numpy as np, eulerlab
        >>> R = eulerlab.compose([0.5, np.pi / 2 - 1e-12, 0.2], "ZYX")   # 1e-12 rad from the lock
        >>> eulerlab.decompose(R, "ZYX").round(12).tolist()              # no threshold: the angles come back
        [0.5, 1.570796326794, 0.2]
        >>> eulerlab.decompose(R, "ZYX", degrees=True).round(6).tolist()
        [28.64789, 90.0, 11.459156]
        >>> eulerlab.decompose(np.diag([1.0, 1.0, -1.0]), "ZYX", invalid="nan").tolist()   # a reflection
        [nan, nan, nan]
    """
    conv = convention(seq)
    _args.choice("lock", lock, LOCK_POLICIES)
    _args.choice("invalid", invalid, ("raise", "nan"))
    degrees = _args.flag("degrees", degrees)
    tol = _args.tolerance("tol", tol)
    if _dask.is_dask(matrix):  # lazy, chunk by chunk (eulerlab._dask); reference rows chunked alike
        def run(m: np.ndarray, *ref: np.ndarray) -> np.ndarray:
            return decompose(m, conv, degrees=degrees, lock=lock, reference=ref[0] if ref else None,
                             invalid=invalid, tol=tol)

        others = () if reference is None else ((reference, "reference", (conv.n_axes,)),)
        return _dask.map_rows(run, matrix, "matrix", (3, 3), *others)
    if _backend.is_jax(matrix):
        out = _decompose_jax(matrix, conv, lock, invalid, tol)
    else:
        out = _decompose_numpy(matrix, conv, lock, invalid, tol)
    if degrees:
        out = out * (180.0 / math.pi)
    if reference is not None:
        out = nearest(out, conv, reference, degrees=degrees)
    return out


def _warn_level(dtype: np.dtype) -> float:
    return max(1e-6, 64 * float(np.finfo(dtype).eps))


def _decompose_numpy(
    matrix: NumericArray, conv: Convention, lock: LockPolicy, invalid: Invalid, tol: float
) -> np.ndarray:
    m = _args.real_array("matrix", matrix, (3, 3))
    batch = m.shape[:-2]
    flat = m.reshape(-1, 3, 3)
    n = flat.shape[0]
    out = np.empty((n, conv.n_axes), dtype=m.dtype)
    screened = np.empty(n, dtype=bool)
    screen_tol = min(tol, _warn_level(m.dtype))  # rows between the two get the exact check
    lib = _ckernels.library() if m.dtype == np.float64 and conv.n_axes == 3 else None
    if lib is not None:
        flat = np.ascontiguousarray(flat)

    def run(rows: slice) -> None:
        if lib is not None:  # screen and angles in one pass (see eulerlab._ckernels)
            _ckernels.decompose(lib, flat[rows], conv, lock, screen_tol, out[rows], screened[rows])
            return
        chunk = _backend.entry_major(flat[rows])
        screened[rows] = surely_ok(np, chunk, screen_tol)
        ang = _kernels.decompose_angles(np, chunk, conv, lock)
        o = out[rows]
        for k in range(conv.n_axes):
            o[:, k] = ang[k]

    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        _backend.chunked(run, n)
        suspects = np.flatnonzero(~screened)
        if suspects.size:  # the exact checks, on the few rows the screen did not clear
            status, det, dev = matrix_status(np, flat[suspects], tol)
            raise_for_rows(suspects, status, det, dev, batch, invalid, tol)
            out[suspects[status != OK]] = np.nan
            _warn_if_loose(dev[status == OK], m.dtype)
        if conv.n_axes < 3:
            _warn_if_outside_family(_kernels.family_residual(np, flat, conv), conv, m.dtype)
    return out.reshape(*batch, conv.n_axes)


def _decompose_jax(
    matrix: NumericArray, conv: Convention, lock: LockPolicy, invalid: Invalid, tol: float
) -> NumericArray:
    import jax.numpy as jnp

    m = _jax_float(matrix, "matrix")
    _backend.check_tail(m.shape, "matrix", (3, 3))
    status, det, dev = matrix_status(jnp, m, tol)
    if not _backend.is_tracer(m):  # concrete values: the same checks as for numpy
        st, dt, dv = (np.asarray(v).reshape(-1) for v in (status, det, dev))
        raise_for_rows(np.arange(st.size), st, dt, dv, m.shape[:-2], invalid, tol)
        _warn_if_loose(dv[st == OK], np.dtype(m.dtype))
    ang = jnp.stack(_kernels.decompose_angles(jnp, m, conv, lock), axis=-1)
    # Under tracing nothing can be raised: bad rows become NaN whatever ``invalid`` says.
    return jnp.where((status != OK)[..., None], jnp.nan, ang)


def _warn_rows(measure: np.ndarray, dtype: np.dtype, what: str, then: str) -> None:
    """One warning (pointing at the caller of decompose) for rows whose ``measure`` exceeds the
    dtype's warning level; ``what`` describes them, given the count, level and largest value."""
    level = _warn_level(dtype)
    over = measure > level
    if over.any():
        text = what.format(n=int(over.sum()), level=level, worst=float(measure.max()))
        warnings.warn(f"{text}; {then}", UserWarning, stacklevel=5)


def _warn_if_loose(dev_ok: np.ndarray, dtype: np.dtype) -> None:
    """Warn when accepted rows are visibly non-orthogonal (the angles use only some entries)."""
    _warn_rows(dev_ok, dtype, "{n} matrix row(s) are not orthogonal to {level:g} (largest |R R^T - I| = {worst:.3g})",
               "their angles are read from a subset of the entries. Project with eulerlab.so3.project first "
               "to use all of them.")


def _warn_if_outside_family(residual: np.ndarray, conv: Convention, dtype: np.dtype) -> None:
    """Warn when a one- or two-axis sequence cannot express the given rotations."""
    _warn_rows(residual, dtype, f"{{n}} matrix row(s) are not rotations of the {conv.n_axes}-axis sequence "
               f"{conv.seq!r} (an entry that vanishes on it is {{worst:.3g}})",
               "the angles come from some of the entries only.")


def _jax_float(x: Any, name: str) -> Any:
    """A jax array with a real floating dtype (ints and bools cast; complex refused)."""
    return _args.real_array_xp(name, x)[1]


# --- quaternions -----------------------------------------------------------------------------


@overload
def quaternion_to_matrix(quat: JaxArray, *, scalar_first: bool = ...) -> JaxArray: ...  # type: ignore[overload-overlap]


@overload
def quaternion_to_matrix(quat: ArrayLike, *, scalar_first: bool = ...) -> FloatArray: ...


@_args.nan_in_nan_out
def quaternion_to_matrix(quat: Any, *, scalar_first: bool = False) -> Any:
    """(..., 4) quaternions (any nonzero finite norm; normalised) -> (..., 3, 3) rotation matrices.

    ``scalar_first=False`` (scipy's default) reads (x, y, z, w). Each quaternion is first divided
    by its largest absolute component, so norms from 1e-300 to 1e300 neither underflow nor
    overflow. NaN or inf in gives NaN out. Under jax tracing a zero quaternion gives NaN.

    Args:
        quat: (..., 4) quaternions (numpy or jax).
        scalar_first: True reads and writes (w, x, y, z); False (default, as scipy) (x, y, z, w).

    Returns:
        (..., 3, 3) rotation matrices.

    Raises:
        ValueError: a zero quaternion (naming its row), a wrong shape or dtype.

    Examples:
        >>> import eulerlab
        >>> (eulerlab.quaternion_to_matrix([0.0, 0.0, 2.0, 0.0]).round(12) + 0.0).tolist()   # normalised: pi about z
        [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    scalar_first = _args.flag("scalar_first", scalar_first)
    xp, q = _args.real_array_xp("quaternion", quat, (4,))
    scale = xp.max(xp.abs(q), axis=-1, keepdims=True)
    if xp is np or not _backend.is_tracer(q):
        zero = np.asarray(scale[..., 0] == 0)
        if zero.any():
            idx = np.unravel_index(int(np.flatnonzero(zero.reshape(-1))[0]), zero.shape)
            where = f"quaternion[{', '.join(str(int(v)) for v in idx)}]" if zero.ndim else "quaternion"
            raise ValueError(f"{where} is zero (0, 0, 0, 0); expected a nonzero (ideally unit) quaternion. "
                             "A zero quaternion is no rotation: check how it was produced")
    with np.errstate(invalid="ignore"):  # inf / inf: NaN in, NaN out
        q = q / scale
    w, x, y, z = (q[..., 0], q[..., 1], q[..., 2], q[..., 3]) if scalar_first else (
        q[..., 3], q[..., 0], q[..., 1], q[..., 2])
    n2 = w * w + x * x + y * y + z * z  # in [1, 4] after the scaling
    s = 2.0 / n2
    rows = [
        [1 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y)],
        [s * (x * y + w * z), 1 - s * (x * x + z * z), s * (y * z - w * x)],
        [s * (x * z - w * y), s * (y * z + w * x), 1 - s * (x * x + y * y)],
    ]
    return xp.stack([xp.stack(r, axis=-1) for r in rows], axis=-2)


@overload
def matrix_to_quaternion(matrix: JaxArray, *, scalar_first: bool = ..., invalid: Invalid = ...,  # type: ignore[overload-overlap]
                         tol: float = ...) -> JaxArray: ...


@overload
def matrix_to_quaternion(matrix: ArrayLike, *, scalar_first: bool = ..., invalid: Invalid = ...,
                         tol: float = ...) -> FloatArray: ...


@_args.nan_in_nan_out
def matrix_to_quaternion(
    matrix: Any, *, scalar_first: bool = False, invalid: Invalid = "raise", tol: float = ORTHOGONALITY_TOL
) -> Any:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions with w >= 0 (Shepperd's method:
    the largest of w, x, y, z is computed from the diagonal, the others from off-diagonal sums,
    so rotations by pi are exact: diag(1, -1, -1) gives exactly (1, 0, 0, 0) in (x, y, z, w)).

    Rows are checked as in :func:`decompose`: a reflection (such as -I, det -1) or a matrix
    further than ``tol`` from orthogonal (the zero matrix, 1e200 R) raises a ValueError naming
    the row, or with ``invalid="nan"`` gives NaN; NaN or inf entries give NaN.

    Args:
        matrix: (..., 3, 3) rotation matrices (numpy or jax).
        scalar_first: True reads and writes (w, x, y, z); False (default, as scipy) (x, y, z, w).
        invalid: ``"raise"`` (default) or ``"nan"`` for rows that are not rotations.
        tol: the largest max |R R^T - I| accepted as a rotation (default 1e-2).

    Returns:
        (..., 4) unit quaternions with w >= 0, in the input's float dtype.

    Raises:
        ValueError: a row that is not a rotation (with ``invalid="raise"``), a wrong shape or dtype,
            a bad ``invalid`` or ``tol``.

    Examples:
        >>> import numpy as np, eulerlab
        >>> eulerlab.matrix_to_quaternion(np.eye(3)).tolist()   # (x, y, z, w)
        [0.0, 0.0, 0.0, 1.0]
    """
    scalar_first = _args.flag("scalar_first", scalar_first)
    _args.choice("invalid", invalid, ("raise", "nan"))
    tol = _args.tolerance("tol", tol)
    xp, m = _args.real_array_xp("matrix", matrix, (3, 3))
    bad = invalid_rows(xp, m, tol, invalid)
    e = [[m[..., i, j] for j in range(3)] for i in range(3)]
    tr = e[0][0] + e[1][1] + e[2][2]
    # 4 candidates, each 4 * (the large component) * (w, x, y, z)
    cands = [
        (1 + tr, e[2][1] - e[1][2], e[0][2] - e[2][0], e[1][0] - e[0][1]),
        (e[2][1] - e[1][2], 1 + 2 * e[0][0] - tr, e[0][1] + e[1][0], e[0][2] + e[2][0]),
        (e[0][2] - e[2][0], e[0][1] + e[1][0], 1 + 2 * e[1][1] - tr, e[1][2] + e[2][1]),
        (e[1][0] - e[0][1], e[0][2] + e[2][0], e[1][2] + e[2][1], 1 + 2 * e[2][2] - tr),
    ]
    diag = xp.stack([tr, e[0][0], e[1][1], e[2][2]], axis=-1)
    pick = xp.argmax(diag, axis=-1)
    comps = []
    for k in range(4):
        v = cands[0][k]
        for c in range(1, 4):
            v = xp.where(pick == c, cands[c][k], v)
        comps.append(v)
    q = xp.stack(comps, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # only in rows set to NaN below
        q = q / xp.sqrt(xp.sum(q * q, axis=-1, keepdims=True))
    q = xp.where(q[..., :1] < 0, -q, q)
    q = xp.where(bad[..., None], xp.nan, q)
    return q if scalar_first else xp.concatenate([q[..., 1:], q[..., :1]], axis=-1)


@overload
def compose_quaternion(angles: JaxArray, seq: str | Convention, *, degrees: bool = ...,  # type: ignore[overload-overlap]
                       scalar_first: bool = ...) -> JaxArray: ...


@overload
def compose_quaternion(angles: ArrayLike, seq: str | Convention, *, degrees: bool = ...,
                       scalar_first: bool = ...) -> FloatArray: ...


@_args.nan_in_nan_out
def compose_quaternion(
    angles: Any, seq: str | Convention, *, degrees: bool = False, scalar_first: bool = False
) -> Any:
    """Unit quaternions (..., 4) from Euler angles, as the product of the elementary rotations'
    quaternions (no matrix in between); sign as composed (not canonicalised). NaN or inf
    angles give NaN.

    Args:
        angles: (..., n_axes) angles in argument order (radians unless ``degrees``).
        seq: the convention (see :func:`~eulerlab.convention`).
        degrees: the angles are in degrees.
        scalar_first: True reads and writes (w, x, y, z); False (default, as scipy) (x, y, z, w).

    Returns:
        (..., 4) unit quaternions.

    Raises:
        ValueError: a wrong shape or dtype, an unknown ``seq``.

    Examples:
        >>> import eulerlab
        >>> eulerlab.compose_quaternion([0.0, 0.0, 3.141592653589793], "ZYX").round(12).tolist()   # (x, y, z, w)
        [1.0, 0.0, 0.0, 0.0]
    """
    conv = convention(seq)
    degrees = _args.flag("degrees", degrees)
    scalar_first = _args.flag("scalar_first", scalar_first)
    xp, a = _args.real_array_xp("angles", angles)
    if conv.n_axes == 1 and a.ndim == 0:
        a = a[None]
    _backend.check_tail(a.shape, "angles", (conv.n_axes,))
    with np.errstate(invalid="ignore"):  # sin(inf): NaN in, NaN out
        half_sin, half_cos = _kernels._sincos(xp, a * 0.5, degrees)
    zero = xp.zeros_like(a[..., 0])

    def elementary(k: int) -> tuple[NumericArray, ...]:
        v = [zero, zero, zero]
        v[conv.axes[k]] = half_sin[..., k]
        return (half_cos[..., k], *v)

    # intrinsic: q = q1 q2 q3; extrinsic "abc": q = q_c q_b q_a
    order = list(range(conv.n_axes)) if conv.intrinsic else list(range(conv.n_axes))[::-1]
    q = elementary(order[0])
    for k in order[1:]:
        q = _hamilton(q, elementary(k))
    w, x, y, z = q
    parts = [w, x, y, z] if scalar_first else [x, y, z, w]
    return xp.stack(parts, axis=-1)


def _hamilton(p: tuple[NumericArray, ...], q: tuple[NumericArray, ...]) -> tuple[NumericArray, ...]:
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    )


@overload
def decompose_quaternion(quat: JaxArray, seq: str | Convention, *, degrees: bool = ..., scalar_first: bool = ...,  # type: ignore[overload-overlap]
                         lock: LockPolicy = ...) -> JaxArray: ...


@overload
def decompose_quaternion(quat: ArrayLike, seq: str | Convention, *, degrees: bool = ..., scalar_first: bool = ...,
                         lock: LockPolicy = ...) -> FloatArray: ...


def decompose_quaternion(
    quat: Any,
    seq: str | Convention,
    *,
    degrees: bool = False,
    scalar_first: bool = False,
    lock: LockPolicy = "third",
) -> Any:
    """Euler angles from (..., 4) quaternions (normalised first, see :func:`quaternion_to_matrix`;
    q and -q give the same angles).

    Args:
        quat: (..., 4) quaternions of any nonzero finite norm.
        seq: the convention (see :func:`~eulerlab.convention`).
        degrees: return degrees.
        scalar_first: True reads and writes (w, x, y, z); False (default, as scipy) (x, y, z, w).
        lock: the split at an exact lock, as for :func:`decompose`.

    Returns:
        (..., n_axes) angles in the canonical ranges.

    Raises:
        ValueError: a zero quaternion (naming its row), a wrong shape or dtype, an unknown ``seq``
            or ``lock``.

    Examples:
        >>> import eulerlab
        >>> q = eulerlab.compose_quaternion([0.3, -0.2, 0.1], "ZYX")
        >>> eulerlab.decompose_quaternion(q, "ZYX").round(12).tolist()
        [0.3, -0.2, 0.1]
        >>> eulerlab.decompose_quaternion(-q, "ZYX").round(12).tolist()   # -q is the same rotation
        [0.3, -0.2, 0.1]
    """
    return decompose(quaternion_to_matrix(quat, scalar_first=scalar_first), seq, degrees=degrees, lock=lock)
