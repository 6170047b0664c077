"""Hypothesis fuzz of every public function (issue 11, part 6): arbitrary arrays (any dtype, any
shape, complex, object, text, huge, tiny, NaN) and arbitrary scalars for the keyword arguments.

Each call must give a sane result or exactly one ValueError whose message names one of the
arguments; never another exception type, never a numpy RuntimeWarning (overflow, invalid value,
complex casting) on the way, and never a modified input. The number of examples follows the
Hypothesis profile of tests/conftest.py (the fitting functions, which solve or sample, take at
most 40).
"""

from __future__ import annotations

import copy
import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import eulerlab
from eulerlab import ambiguity, so3
from eulerlab import fitting as fitting_pkg

SEQS = ["ZYX", "xyz", "ZXZ", "yxy", "XZ", "X"]
SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, math.pi, -math.pi, math.pi / 2, 1e200, -1e200, 1e-200, 1e-300, 1e300,
           1.7e308, math.nan, math.inf, -math.inf]
FLOATS = st.one_of(st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True),
                   st.floats(-4, 4))
DTYPES = ["float64", "float32", "float16", "int64", "int8", "uint8", "bool", "complex128", "longdouble", "object",
          "str"]

#: keyword values that are wrong for most arguments, and a few right ones of unusual types
JUNK = st.one_of(
    FLOATS, st.integers(-3, 70), st.booleans(), st.complex_numbers(max_magnitude=10), st.text(max_size=3), st.none(),
    st.sampled_from([np.float32(0.5), np.int64(3), np.bool_(True), np.array(0.25), np.array([1.0, 2.0]), b"ZYX",
                     [0.1, 0.2], (1, 2), {"a": 1}]),
)


@st.composite
def _cast(draw: st.DrawFn, shape: tuple[int, ...]) -> np.ndarray:
    dtype = draw(st.sampled_from(DTYPES))
    n = math.prod(shape)
    vals = np.array(draw(st.lists(FLOATS, min_size=n, max_size=n)), dtype=float).reshape(shape)
    if dtype == "object":
        flat = vals.astype(object).ravel()
        if n:
            flat[draw(st.integers(0, n - 1))] = draw(st.sampled_from([None, "a", 1j, [1.0]]))
        out = np.empty(n, dtype=object)
        out[:] = list(flat)
        return out.reshape(shape)
    if dtype == "str":
        return vals.astype(str)
    if dtype == "complex128":
        return vals + 1j * draw(st.sampled_from([0.0, 1e-17, 1.0]))
    with np.errstate(all="ignore"):
        if dtype in ("int64", "int8", "uint8", "bool"):
            return np.nan_to_num(np.clip(vals, -100, 100)).astype(dtype)
        return vals.astype(dtype)


def _batch_shapes(tail: tuple[int, ...]) -> st.SearchStrategy[tuple[int, ...]]:
    batch = st.lists(st.integers(0, 3), max_size=2).map(tuple)
    odd = st.lists(st.integers(0, 5), max_size=4).map(tuple)  # shapes that need not end in tail
    return st.one_of(batch.map(lambda b: b + tail), batch.map(lambda b: b + tail), odd)


@st.composite
def _rotations(draw: st.DrawFn, tail: tuple[int, ...], single: bool = False) -> np.ndarray:
    """Rotations, angles or quaternions of the right shape, sometimes spoilt in one row
    (``single``: mostly one of them, unbatched)."""
    n = 1 if single and draw(st.integers(0, 3)) else draw(st.integers(0, 4))
    seed = draw(st.integers(0, 2**16))
    if tail == (3, 3):
        x = so3.random_rotations(n, seed=seed)
    else:
        x = np.random.default_rng(seed).uniform(-3.5, 3.5, (n, *tail))
    if n and draw(st.booleans()):
        i = draw(st.integers(0, n - 1))
        how = draw(st.sampled_from(["negate", "scale", "nan", "zero", "noise", "entry"]))
        with np.errstate(all="ignore"):
            if how == "negate":
                x[i] = -x[i]
            elif how == "scale":
                x[i] = x[i] * draw(st.sampled_from([1e200, 1e-200, 1e300, 1e-300, 3.0, 0.0]))
            elif how == "nan":
                x[i] = np.nan
            elif how == "zero":
                x[i] = 0.0
            elif how == "noise":
                x[i] = x[i] + draw(st.sampled_from([1e-12, 1e-4, 0.05, 0.5]))
            else:
                x[(i, *(0 for _ in tail))] = draw(FLOATS)
    if n == 1 and (single or draw(st.booleans())):
        x = x[0]
    if draw(st.integers(0, 5)) == 0:
        with np.errstate(over="ignore"):
            x = x.astype(np.float32)
    return x


def values(tail: tuple[int, ...], single: bool = False) -> st.SearchStrategy[Any]:
    """Anything for an array argument whose documented shape is (..., *tail) (``single``: tail)."""
    good = _rotations(tail, single)
    kinds = [good, good.map(lambda a: a.tolist()), _batch_shapes(tail).flatmap(_cast), JUNK]
    return _weighted(kinds, [6, 1, 2, 1])


def _weighted(kinds: list[st.SearchStrategy[Any]], weights: list[int]) -> st.SearchStrategy[Any]:
    """One of ``kinds`` with the given relative weights (st.one_of flattens nested one_ofs, so
    the many branches of JUNK would otherwise outweigh the others), shrinking towards the first."""
    table = [i for i, w in enumerate(weights) for _ in range(w)]
    return st.integers(0, len(table) - 1).flatmap(lambda k: kinds[table[k]])


def arg(valid: st.SearchStrategy[Any]) -> st.SearchStrategy[Any]:
    """A keyword value: mostly a valid one, sometimes junk."""
    return _weighted([valid, JUNK], [5, 1])


SEQ = arg(st.sampled_from(SEQS))
FLAG = arg(st.booleans())


def _snapshot(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        if x.dtype == object:
            return ("object", x.shape, [id(v) for v in x.ravel()])
        return (x.dtype.str, x.shape, x.tobytes())
    return copy.deepcopy(x)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, tuple) and len(a) == 3 and isinstance(a[2], bytes | list):
        return bool(a == b)
    try:
        return bool(np.array_equal(np.asarray(a, dtype=object), np.asarray(b, dtype=object))) or repr(a) == repr(b)
    except Exception:
        return repr(a) == repr(b)


def _call(fn: Callable[..., Any], kwargs: dict[str, Any], names: tuple[str, ...], *,
          allow: tuple[str, ...] = ()) -> Any:
    """``fn(**kwargs)``: its result, or None after exactly one ValueError naming one of ``names``.
    numpy warnings are errors; eulerlab's own UserWarnings (loose matrices) are allowed, and the
    RuntimeWarnings whose message starts with one of ``allow`` (eulerlab's own, asked for)."""
    before = {k: _snapshot(v) for k, v in kwargs.items()}
    out = None
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # overflow, invalid value, ComplexWarning, ...
        warnings.simplefilter("ignore", UserWarning)
        for message in allow:
            warnings.filterwarnings("ignore", message, RuntimeWarning)
        try:
            out = fn(**kwargs)
        except ValueError as exc:
            msg = str(exc)
            assert any(n in msg for n in names), (
                f"{fn.__name__}: the ValueError should name one of {names}: {msg!r} [kwargs={kwargs!r}]")
    for k, v in kwargs.items():
        assert _same(_snapshot(v), before[k]), f"{fn.__name__} modified its argument {k}: {v!r}"
    return out


def _finite_or_nan(x: Any) -> np.ndarray:
    return np.asarray(x, dtype=float)


def _angles_ok(out: Any, n: int, degrees: bool) -> None:
    a = _finite_or_nan(out)
    assert a.shape[-1:] == (n,), f"expected (..., {n}) angles, got shape {a.shape}"
    bound = 180.0 if degrees else math.pi
    assert np.all(np.isnan(a) | (np.abs(a) <= bound * (1 + 1e-6))), f"angles outside the box: {a}"


def _rotations_ok(out: Any) -> None:
    m = _finite_or_nan(out)
    assert m.shape[-2:] == (3, 3), f"expected (..., 3, 3), got {m.shape}"
    rows = m.reshape(-1, 3, 3)
    good = np.isfinite(rows).all(axis=(1, 2))
    dev = np.abs(rows[good] @ np.swapaxes(rows[good], -1, -2) - np.eye(3))
    assert dev.size == 0 or dev.max() < 1e-5, f"not a rotation: max |R R^T - I| = {dev.max():.3g}"


NUMPY_SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
SLOW_SETTINGS = settings(NUMPY_SETTINGS, max_examples=min(40, settings().max_examples))


# --- eulerlab: compose / decompose / quaternions / convention --------------------------------


@NUMPY_SETTINGS
@given(angles=values((3,)), seq=SEQ, degrees=FLAG)
def test_fuzz_compose(angles: Any, seq: Any, degrees: Any) -> None:
    out = _call(eulerlab.compose, {"angles": angles, "seq": seq, "degrees": degrees},
                ("angles", "seq", "Euler sequence", "degrees"))
    if out is not None:
        assert np.all(np.isnan(out) | (np.abs(out) <= 1 + 1e-6)), "compose gave entries beyond 1"


@NUMPY_SETTINGS
@given(matrix=values((3, 3)), seq=SEQ, degrees=FLAG, lock=arg(st.sampled_from(eulerlab.LOCK_POLICIES)),
       invalid=arg(st.sampled_from(["raise", "nan"])), tol=arg(st.sampled_from([1e-2, 0.0, 0.3])),
       reference=_weighted([st.none(), values((3,))], [2, 1]))
def test_fuzz_decompose(matrix: Any, seq: Any, degrees: Any, lock: Any, invalid: Any, tol: Any, reference: Any) -> None:
    kw = {"matrix": matrix, "seq": seq, "degrees": degrees, "lock": lock, "invalid": invalid, "tol": tol,
          "reference": reference}
    out = _call(eulerlab.decompose, kw, ("matrix", "seq", "Euler sequence", "degrees", "lock", "invalid", "tol",
                                        "reference"))
    if out is not None and reference is None:
        _angles_ok(out, eulerlab.convention(seq).n_axes, degrees)


@NUMPY_SETTINGS
@given(angles=values((3,)), seq=SEQ, degrees=FLAG, scalar_first=FLAG)
def test_fuzz_compose_quaternion(angles: Any, seq: Any, degrees: Any, scalar_first: Any) -> None:
    out = _call(eulerlab.compose_quaternion, {"angles": angles, "seq": seq, "degrees": degrees,
                                              "scalar_first": scalar_first},
                ("angles", "seq", "Euler sequence", "degrees", "scalar_first"))
    if out is not None:
        norm = np.linalg.norm(np.asarray(out, dtype=float), axis=-1)
        assert np.all(np.isnan(norm) | (np.abs(norm - 1) < 1e-5)), f"not unit quaternions: norms {norm}"


@NUMPY_SETTINGS
@given(quat=values((4,)), seq=SEQ, degrees=FLAG, scalar_first=FLAG, lock=arg(st.sampled_from(eulerlab.LOCK_POLICIES)))
def test_fuzz_decompose_quaternion(quat: Any, seq: Any, degrees: Any, scalar_first: Any, lock: Any) -> None:
    out = _call(eulerlab.decompose_quaternion, {"quat": quat, "seq": seq, "degrees": degrees,
                                                "scalar_first": scalar_first, "lock": lock},
                ("quaternion", "seq", "Euler sequence", "degrees", "scalar_first", "lock"))
    if out is not None:
        _angles_ok(out, eulerlab.convention(seq).n_axes, degrees)


@NUMPY_SETTINGS
@given(matrix=values((3, 3)), scalar_first=FLAG, invalid=arg(st.sampled_from(["raise", "nan"])),
       tol=arg(st.sampled_from([1e-2, 1e-6])))
def test_fuzz_matrix_to_quaternion(matrix: Any, scalar_first: Any, invalid: Any, tol: Any) -> None:
    out = _call(eulerlab.matrix_to_quaternion, {"matrix": matrix, "scalar_first": scalar_first, "invalid": invalid,
                                                "tol": tol}, ("matrix", "scalar_first", "invalid", "tol"))
    if out is not None:
        norm = np.linalg.norm(np.asarray(out), axis=-1)
        assert np.all(np.isnan(norm) | (np.abs(norm - 1) < 1e-5)), f"not unit quaternions: norms {norm}"


@NUMPY_SETTINGS
@given(quat=values((4,)), scalar_first=FLAG)
def test_fuzz_quaternion_to_matrix(quat: Any, scalar_first: Any) -> None:
    out = _call(eulerlab.quaternion_to_matrix, {"quat": quat, "scalar_first": scalar_first},
                ("quaternion", "scalar_first"))
    if out is not None:
        _rotations_ok(out)


@NUMPY_SETTINGS
@given(seq=st.one_of(SEQ, st.text(max_size=4), st.sampled_from(list(eulerlab.PRESETS))))
def test_fuzz_convention(seq: Any) -> None:
    out = _call(eulerlab.convention, {"seq": seq}, ("sequence", "seq", "preset"))
    if out is not None:
        assert 1 <= out.n_axes <= 3


# --- so3 ---------------------------------------------------------------------------------------


@NUMPY_SETTINGS
@given(w=values((3,)))
def test_fuzz_hat_vee_exp(w: Any) -> None:
    k = _call(so3.hat, {"w": w}, ("w",))
    if k is not None:
        back = _call(so3.vee, {"m": k}, ("matrix",))
        np.testing.assert_array_equal(back, np.asarray(w, dtype=back.dtype))
    r = _call(so3.exp, {"w": w}, ("w",))
    if r is not None:
        _rotations_ok(r)


@NUMPY_SETTINGS
@given(m=values((3, 3)))
def test_fuzz_vee_project(m: Any) -> None:
    _call(so3.vee, {"m": m}, ("matrix",))
    out = _call(so3.project, {"m": m}, ("matrix",))
    if out is not None:
        _rotations_ok(out)


@NUMPY_SETTINGS
@given(r=values((3, 3)), tol=arg(st.sampled_from([1e-2, 1e-9])), invalid=arg(st.sampled_from(["raise", "nan"])))
def test_fuzz_log(r: Any, tol: Any, invalid: Any) -> None:
    out = _call(so3.log, {"r": r, "tol": tol, "invalid": invalid}, ("matrix", "tol", "invalid"))
    if out is not None:
        t = np.linalg.norm(np.asarray(out), axis=-1)
        assert np.all(np.isnan(t) | (t <= math.pi + 1e-6)), f"log angles beyond pi: {t}"


@NUMPY_SETTINGS
@given(r1=values((3, 3)), r2=values((3, 3)), tol=arg(st.just(1e-2)), invalid=arg(st.sampled_from(["raise", "nan"])))
def test_fuzz_geodesic_distance(r1: Any, r2: Any, tol: Any, invalid: Any) -> None:
    out = _call(so3.geodesic_distance, {"r1": r1, "r2": r2, "tol": tol, "invalid": invalid},
                ("r1", "r2", "tol", "invalid"))
    if out is not None:
        d = np.asarray(out)
        assert np.all(np.isnan(d) | ((d >= 0) & (d <= math.pi + 1e-6))), f"distances outside [0, pi]: {d}"


@NUMPY_SETTINGS
@given(n=arg(st.one_of(st.integers(0, 5), st.tuples(st.integers(0, 3), st.integers(0, 2)))),
       seed=arg(st.integers(0, 99)), dtype=arg(st.sampled_from([np.float32, np.float64])))
def test_fuzz_random_rotations(n: Any, seed: Any, dtype: Any) -> None:
    out = _call(so3.random_rotations, {"n": n, "seed": seed, "dtype": dtype}, ("n", "seed", "dtype"))
    if out is not None:
        _rotations_ok(out)


@NUMPY_SETTINGS
@given(angles=values((3,)), seq=SEQ, degrees=FLAG)
def test_fuzz_haar_density(angles: Any, seq: Any, degrees: Any) -> None:
    out = _call(so3.haar_density, {"angles": angles, "seq": seq, "degrees": degrees},
                ("angles", "seq", "Euler sequence", "three-axis", "degrees"))
    if out is not None:
        d = np.asarray(out)
        assert np.all(np.isnan(d) | (d >= 0)), f"negative density {d}"


# --- ambiguity --------------------------------------------------------------------------------

ANGLE_FUNCS = ["alternate", "canonicalize", "equivalent", "lock_distance"]
NAMES = ("angles", "seq", "Euler sequence", "three-axis", "degrees")


@NUMPY_SETTINGS
@given(name=st.sampled_from(ANGLE_FUNCS), angles=values((3,)), seq=SEQ, degrees=FLAG)
def test_fuzz_ambiguity_of_angles(name: str, angles: Any, seq: Any, degrees: Any) -> None:
    fn = getattr(ambiguity, name)
    _call(fn, {"angles": angles, "seq": seq, "degrees": degrees}, NAMES)


@NUMPY_SETTINGS
@given(angles=values((3,)), seq=SEQ, degrees=FLAG)
def test_fuzz_lock_family(angles: Any, seq: Any, degrees: Any) -> None:
    fam = _call(ambiguity.lock_family, {"angles": angles, "seq": seq, "degrees": degrees},
                (*NAMES, "lock", "shape"))
    if fam is not None:
        _call(fam.member, {"a3": angles}, ("a3",))


@NUMPY_SETTINGS
@given(middle=values(()), seq=SEQ, degrees=FLAG)
def test_fuzz_identifiable_sign(middle: Any, seq: Any, degrees: Any) -> None:
    out = _call(ambiguity.identifiable_sign, {"middle": middle, "seq": seq, "degrees": degrees},
                ("middle", "seq", "Euler sequence", "three-axis", "degrees"))
    if out is not None:
        assert np.all(np.isin(out, [-1.0, 1.0])), f"kappa must be +-1, got {out}"


@NUMPY_SETTINGS
@given(matrix=values((3, 3)), seq=SEQ, degrees=FLAG, tol=arg(st.just(1e-2)),
       invalid=arg(st.sampled_from(["raise", "nan"])))
def test_fuzz_lock_distance_matrix(matrix: Any, seq: Any, degrees: Any, tol: Any, invalid: Any) -> None:
    out = _call(ambiguity.lock_distance_matrix, {"matrix": matrix, "seq": seq, "degrees": degrees, "tol": tol,
                                                 "invalid": invalid},
                ("matrix", "seq", "Euler sequence", "three-axis", "degrees", "tol", "invalid"))
    if out is not None:
        d = np.asarray(out)
        assert np.all(np.isnan(d) | (d >= 0)), f"negative lock distance {d}"


@NUMPY_SETTINGS
@given(angles=values((3,)), reference=values((3,)), seq=SEQ, degrees=FLAG,
       lock_tol=arg(st.sampled_from([0.0, 1e-3, math.inf])))
def test_fuzz_nearest(angles: Any, reference: Any, seq: Any, degrees: Any, lock_tol: Any) -> None:
    _call(ambiguity.nearest, {"angles": angles, "seq": seq, "reference": reference, "degrees": degrees,
                              "lock_tol": lock_tol}, (*NAMES, "reference", "lock_tol"))


@NUMPY_SETTINGS
@given(angles=values((3,)), seq=SEQ, degrees=FLAG, lock_tol=arg(st.sampled_from([0.0, 1e-3])))
def test_fuzz_unwrap(angles: Any, seq: Any, degrees: Any, lock_tol: Any) -> None:
    _call(ambiguity.unwrap, {"angles": angles, "seq": seq, "degrees": degrees, "lock_tol": lock_tol},
          (*NAMES, "trajectory", "lock_tol"))


@NUMPY_SETTINGS
@given(x=values(()))
def test_fuzz_wrap(x: Any) -> None:
    out = _call(ambiguity.wrap, {"x": x}, ("x",))
    if out is not None:
        y = np.asarray(out)
        assert np.all(np.isnan(y) | ((y > -math.pi) & (y <= math.pi))), f"wrap left (-pi, pi]: {y}"


# --- fitting ----------------------------------------------------------------------------------


@SLOW_SETTINGS
@given(matrices=values((3, 3)), seq=arg(st.sampled_from(["ZYX", "ZXZ", "XZ"])),
       sigma=arg(st.sampled_from([None, 0.01])), weights=arg(st.none()),
       max_steps=arg(st.just(64)), tol=arg(st.just(1e-13)))
def test_fuzz_fit(matrices: Any, seq: Any, sigma: Any, weights: Any, max_steps: Any, tol: Any) -> None:
    res = _call(fitting_pkg.fit, {"matrices": matrices, "seq": seq, "sigma": sigma, "weights": weights,
                                  "max_steps": max_steps, "tol": tol},
                ("matrices", "seq", "Euler sequence", "sigma", "weights", "max_steps", "tol"))
    if res is not None:
        ok = np.atleast_1d(res.status) == "ok"
        assert np.isfinite(np.atleast_2d(res.angles)[ok]).all(), "rows with status ok must have finite angles"
        assert np.isnan(np.atleast_2d(res.angles)[~ok]).all(), "rows not fitted must have NaN angles"


@SLOW_SETTINGS
@given(matrices=values((3, 3)), seq=arg(st.sampled_from(["ZYX", "XZ"])), sigma=arg(st.sampled_from([None, 0.01])),
       loss=arg(st.sampled_from(["huber", "cauchy"])), scale=arg(st.sampled_from([None, 0.01])))
def test_fuzz_fit_robust(matrices: Any, seq: Any, sigma: Any, loss: Any, scale: Any) -> None:
    res = _call(fitting_pkg.fit, {"matrices": matrices, "seq": seq, "sigma": sigma, "loss": loss, "scale": scale},
                ("matrices", "seq", "Euler sequence", "three-axis", "sigma", "loss", "scale"))
    if res is not None:
        ok = np.atleast_1d(res.status) == "ok"
        lw = res.loss_weights.reshape(-1, 3, 3)
        assert np.isfinite(np.atleast_2d(res.angles)[ok]).all(), "rows with status ok must have finite angles"
        assert np.isnan(np.atleast_2d(res.angles)[~ok]).all(), "rows not fitted must have NaN angles"
        assert ((lw[ok] > 0) & (lw[ok] <= 1)).all(), f"loss weights must lie in (0, 1]: {lw[ok].min()}"


@SLOW_SETTINGS
@given(body=values((3,)), reference=values((3,)), smooth=arg(st.sampled_from([None, 1, 3])),
       sigma=arg(st.sampled_from([None, 0.01])), loss=arg(st.sampled_from(["l2", "huber"])),
       timestamps=_weighted([st.none(), values(())], [3, 1]))
def test_fuzz_fit_series_vectors(body: Any, reference: Any, smooth: Any, sigma: Any, loss: Any,
                                 timestamps: Any) -> None:
    res = _call(fitting_pkg.fit_series_vectors,
                {"body": body, "reference": reference, "seq": "ZYX", "smooth": smooth, "sigma": sigma, "loss": loss,
                 "timestamps": timestamps},
                ("body", "reference", "smooth", "sigma", "loss", "timestamps", "series needs", "direction"))
    if res is not None:
        fitted = np.isfinite(res.fit.residual)
        assert np.isnan(res.angles[~fitted]).all(), "frames not fitted must have NaN angles"
        assert np.isfinite(res.angles[fitted]).all(), f"fitted frames must have finite angles: {res.fit.status}"


@SLOW_SETTINGS
@given(matrices=values((3, 3)), smooth=arg(st.sampled_from([None, 1, 3])),
       timestamps=_weighted([st.none(), values(())], [3, 1]), sigma=arg(st.sampled_from([None, 0.01])))
def test_fuzz_fit_series(matrices: Any, smooth: Any, timestamps: Any, sigma: Any) -> None:
    res = _call(fitting_pkg.fit_series, {"matrices": matrices, "seq": "ZYX", "smooth": smooth,
                                         "timestamps": timestamps, "sigma": sigma},
                ("matrices", "smooth", "timestamps", "sigma"))
    if res is not None:
        bad = res.fit.status != "ok"
        assert np.isnan(res.angles[bad]).all(), "flagged samples must have NaN angles"


@NUMPY_SETTINGS
@given(quats=values((4,)), seq=SEQ, layout=arg(st.sampled_from(["wxyz", "xyzw"])),
       sigma=arg(st.sampled_from([None, 1e-3])), weights=_weighted([st.none(), values(())], [3, 1]))
def test_fuzz_fit_quaternions(quats: Any, seq: Any, layout: Any, sigma: Any, weights: Any) -> None:
    res = _call(fitting_pkg.fit_quaternions, {"quats": quats, "seq": seq, "layout": layout, "sigma": sigma,
                                              "weights": weights},
                ("quats", "seq", "Euler sequence", "axes", "layout", "sigma", "weights", "unit"))
    if res is not None:
        status = np.atleast_1d(res.status)
        angles = np.atleast_2d(res.angles)
        assert np.isfinite(angles[status == "ok"]).all(), f"fitted rows must have finite angles: {status}"
        assert np.isnan(angles[status != "ok"]).all(), f"rows not fitted must have NaN angles: {status}"


@SLOW_SETTINGS
@given(quats=values((4,)), sigma=arg(st.sampled_from([1e-3, 0.05])), layout=arg(st.sampled_from(["wxyz", "xyzw"])))
def test_fuzz_posterior_quaternions(quats: Any, sigma: Any, layout: Any) -> None:
    res = _call(fitting_pkg.posterior_quaternions, {"quats": quats, "seq": "ZYX", "sigma": sigma, "layout": layout,
                                                    "method": "exact", "n_samples": 64, "seed": 0},
                ("quats", "sigma", "layout", "far from", "matrix", "rotation"))
    if res is not None:
        assert res.samples.shape[1] == 3 and np.isfinite(res.samples).all()


@SLOW_SETTINGS
@given(quats=values((4,)), smooth=arg(st.sampled_from([None, 1, 3])),
       timestamps=_weighted([st.none(), values(())], [3, 1]), sigma=arg(st.sampled_from([None, 1e-3])))
def test_fuzz_fit_series_quaternions(quats: Any, smooth: Any, timestamps: Any, sigma: Any) -> None:
    res = _call(fitting_pkg.fit_series_quaternions, {"quats": quats, "seq": "ZYX", "smooth": smooth,
                                                     "timestamps": timestamps, "sigma": sigma},
                ("quats", "smooth", "timestamps", "sigma", "unit"))
    if res is not None:
        bad = res.fit.status != "ok"
        assert np.isnan(res.angles[bad]).all(), "flagged samples must have NaN angles"


@SLOW_SETTINGS
@given(matrix=values((3, 3), single=True), seq=arg(st.sampled_from(["ZYX", "XZ"])),
       bounds=arg(st.sampled_from([None, [(-1.0, 1.0), (-0.5, 0.5), (-1.0, 1.0)], [(-1.0, 1.0), (-1.0, 1.0)],
                                  [(-1.0, 1.0), (-math.inf, 1.0)]])),
       constraints=arg(st.just(())), tol=arg(st.just(1e-10)))
def test_fuzz_search(matrix: Any, seq: Any, bounds: Any, constraints: Any, tol: Any) -> None:
    _call(fitting_pkg.search, {"matrix": matrix, "seq": seq, "bounds": bounds, "constraints": constraints, "tol": tol},
          ("matrix", "seq", "Euler sequence", "bounds", "constraints", "tol"))


@SLOW_SETTINGS
@given(matrix=values((3, 3), single=True), n_starts=arg(st.integers(1, 2)), seed=arg(st.just(0)))
def test_fuzz_global_search(matrix: Any, n_starts: Any, seed: Any) -> None:
    res = _call(fitting_pkg.global_search, {"matrix": matrix, "seq": "ZYX", "n_starts": n_starts, "seed": seed},
                ("matrix", "n_starts", "seed"))
    if res is not None:
        assert len(res.members) >= 1


@SLOW_SETTINGS
@given(matrix=values((3, 3), single=True), sigma=arg(st.just(0.05)), n_samples=arg(st.integers(1, 64)),
       n_walkers=arg(st.just(8)), burn=arg(st.integers(0, 5)), seed=arg(st.just(1)),
       target_ess=arg(st.sampled_from([0.0, 20.0])), max_seconds=arg(st.just(2.0)),
       method=arg(st.sampled_from(["emcee", "exact"])))
def test_fuzz_posterior(matrix: Any, sigma: Any, n_samples: Any, n_walkers: Any, burn: Any, seed: Any,
                        target_ess: Any, max_seconds: Any, method: Any) -> None:
    if isinstance(n_samples, int | np.integer) and not isinstance(n_samples, bool) and n_samples > 64:
        n_samples = 64  # keep each example cheap: junk ints reach 70
    if isinstance(max_seconds, int | float) and not isinstance(max_seconds, bool) and max_seconds > 2:
        max_seconds = 2.0
    kwargs = {"matrix": matrix, "seq": "ZYX", "sigma": sigma, "n_samples": n_samples, "n_walkers": n_walkers,
              "burn": burn, "seed": seed, "target_ess": target_ess, "max_seconds": max_seconds, "method": method}
    # a short time limit, on purpose: its warning is allowed (_call's own filters decide: an outer filter
    # here was overridden by them, and the test failed whenever a loaded machine ran out of the 2 s)
    res = _call(fitting_pkg.posterior, kwargs, ("matrix", "sigma", "n_samples", "n_walkers", "burn", "seed",
                                                "target_ess", "max_seconds", "method"),
                allow=("posterior: max_seconds",))
    if res is not None:
        assert res.samples.shape[1] == 3 and np.isfinite(res.samples).all()


@NUMPY_SETTINGS
@given(body=values((3,)), reference=values((3,)), seq=SEQ, sigma=arg(st.sampled_from([None, 0.01])),
       weights=_weighted([st.none(), values(())], [3, 1]), loss=arg(st.sampled_from(["l2", "huber", "cauchy"])),
       degrees=FLAG)
def test_fuzz_fit_vectors(body: Any, reference: Any, seq: Any, sigma: Any, weights: Any, loss: Any,
                          degrees: Any) -> None:
    res = _call(fitting_pkg.fit_vectors, {"body": body, "reference": reference, "seq": seq, "sigma": sigma,
                                          "weights": weights, "loss": loss, "degrees": degrees},
                ("body", "reference", "seq", "Euler sequence", "three-axis", "sigma", "weights", "loss", "degrees"))
    if res is not None:
        status = np.atleast_1d(res.status)
        fitted = np.array([s == "ok" or s.startswith("underdetermined") for s in status])
        angles = np.atleast_2d(res.angles)
        assert np.isfinite(angles[fitted]).all(), f"fitted rows must have finite angles: {status}"
        assert np.isnan(angles[~fitted]).all(), f"rows not fitted must have NaN angles: {status}"


@SLOW_SETTINGS
@given(body=values((3,)), reference=values((3,)), sigma=arg(st.just(0.05)), weights=_weighted(
       [st.none(), values(())], [3, 1]), method=arg(st.sampled_from(["emcee", "exact"])))
def test_fuzz_posterior_vectors(body: Any, reference: Any, sigma: Any, weights: Any, method: Any) -> None:
    res = _call(fitting_pkg.posterior_vectors,
                {"body": body, "reference": reference, "seq": "ZYX", "sigma": sigma, "weights": weights,
                 "method": method, "n_samples": 64, "n_walkers": 8, "burn": 2, "seed": 0, "target_ess": 0.0},
                ("body", "reference", "sigma", "weights", "method", "direction", "parallel", "one set"))
    if res is not None:
        assert res.samples.shape[1] == 3 and np.isfinite(res.samples).all()


def test_every_public_function_is_fuzzed() -> None:
    """A new public function must get a fuzz test here (or be named as not needing one)."""
    source = open(__file__, encoding="utf-8").read()
    not_functions = {"LOCK_POLICIES", "ORTHOGONALITY_TOL", "PRESETS", "SEQUENCES", "Convention", "__version__",
                     "ambiguity", "conventions", "oracle", "so3", "LockFamily", "FitResult", "Minimum",
                     "PosteriorResult", "SearchResult", "SeriesResult",
                     "read_matrices",  # takes a file: tested in tests/test_fit_io.py
                     # write PNG figures of results eulerlab made: tested through `explore --plot`,
                     # `posterior --plot` and the HTML report (test_faults_outputs, test_posterior, test_report)
                     "corner_plot", "series_plot", "swing_plot"}
    names = {*eulerlab.__all__, *so3.__all__, *ambiguity.__all__, *fitting_pkg.__all__} - not_functions
    missing = sorted(n for n in names if f".{n}" not in source and f'"{n}"' not in source)
    assert not missing, f"public functions without a fuzz test: {missing}"



@NUMPY_SETTINGS
@given(angles=values((3,)), matrices=_weighted([values((3, 3)), st.none()], [4, 1]),
       quaternions=_weighted([st.none(), values((4,))], [3, 1]), tol=arg(st.sampled_from([1e-6, 1e-3, 0.0, -1.0])))
def test_fuzz_identify(angles: Any, matrices: Any, quaternions: Any, tol: Any) -> None:
    kw = {"angles": angles, "matrices": matrices, "quaternions": quaternions, "tol": tol}
    out = _call(eulerlab.identify, kw, ("angles", "matrices", "quaternions", "tol", "rows"))
    if out is not None:
        for c in out.candidates:  # every candidate names a real convention and fits at least one row
            assert eulerlab.convention(c.seq).seq == c.seq and c.n_fitted > 0 and c.worst_residual <= tol, (
                f"a candidate must be a convention fitting some rows within tol={tol}: {c}")
