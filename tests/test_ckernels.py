"""The compiled kernels (src/eulerlab/_ckernels): their arctangent, sine and cosine against the
correctly rounded values (mpmath), and compose / decompose against the numpy kernels, for every
sequence, lock policy and unit, including locks, signed zeros, NaN rows and far angles.

Skipped (with the reason) only where no C compiler built the library, never in CI
(``EULERLAB_REQUIRE_TOOLCHAINS=1``).
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

import mpmath
import numpy as np
import pytest

import eulerlab
from eulerlab import _ckernels
from eulerlab.conventions import SEQUENCES, convention

from .cases import CASES

if not _ckernels.available():
    if os.environ.get("EULERLAB_REQUIRE_TOOLCHAINS") == "1":
        raise RuntimeError(f"EULERLAB_REQUIRE_TOOLCHAINS=1 but {_ckernels.describe()}")
    pytest.skip(_ckernels.describe(), allow_module_level=True)

ROOT = Path(__file__).resolve().parents[1]
EPS = np.finfo(np.float64).eps
ALL_SEQUENCES = [*SEQUENCES, "XZ", "zy", "YX", "x", "Z"]


def ulps(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    """Distance in units in the last place (0 for equal values, including -0 vs +0 is 1 step)."""
    a, b = (np.asarray(v, dtype=np.float64).view(np.int64) for v in (got, want))
    low = np.iinfo(np.int64).min
    a, b = np.where(a < 0, low - a, a), np.where(b < 0, low - b, b)
    return np.abs(a - b)


def correctly_rounded(fn: Callable[..., mpmath.mpf], *args: np.ndarray) -> np.ndarray:
    with mpmath.workprec(200):
        return np.array([float(fn(*(mpmath.mpf(float(v)) for v in vals))) for vals in zip(*args)])


def _atan2_inputs(kind: str, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    x = rng.uniform(-1, 1, n)
    if kind == "uniform":
        return rng.uniform(-1, 1, n), x
    if kind == "tiny-ratio":
        return x * 10.0 ** rng.uniform(-300, -5, n), x
    if kind == "huge-ratio":
        return x, x * 10.0 ** rng.uniform(-300, -5, n)
    if kind == "interval-edges":  # |y/x| at fdlibm's reduction boundaries, within a few ulps
        edge = rng.choice([7 / 16, 11 / 16, 19 / 16, 39 / 16, 0.5, 1.0, 1.5], n)
        return x * edge * (1 + rng.integers(-4, 5, n) * EPS), x
    if kind == "subnormal":
        return rng.choice([-1, 1], n) * rng.integers(1, 1000, n) * 5e-324, x
    raise ValueError(kind)


@pytest.mark.parametrize("kind", ["uniform", "tiny-ratio", "huge-ratio", "interval-edges", "subnormal"])
def test_atan2_is_within_one_ulp_of_the_correctly_rounded_value(kind: str) -> None:
    rng = np.random.default_rng(len(kind))
    y, x = _atan2_inputs(kind, rng, 3000)
    got, want = _ckernels.atan2(y, x), correctly_rounded(mpmath.atan2, y, x)
    worst = int(ulps(got, want).argmax())
    assert ulps(got, want).max() <= 1, (
        f"atan2({y[worst]!r}, {x[worst]!r}) = {got[worst]!r}, correctly rounded {want[worst]!r}: "
        f"{ulps(got, want)[worst]} ulps, expected <= 1 [{kind}]")


SPECIAL_ATAN2 = [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0), (1.0, 0.0), (-1.0, -0.0), (0.0, -1.0),
                 (-0.0, -1.0), (5e-324, -1.0), (1.0, 5e-324), (3.0, -3.0), (-2.0, 2.0), (1e300, 1e-300)]


@pytest.mark.parametrize(("y", "x"), SPECIAL_ATAN2, ids=[f"{y!r},{x!r}" for y, x in SPECIAL_ATAN2])
def test_atan2_of_signed_zeros_and_edges_is_c99s(y: float, x: float) -> None:
    got, want = float(_ckernels.atan2(np.array([y]), np.array([x]))[0]), math.atan2(y, x)
    assert got == want and math.copysign(1, got) == math.copysign(1, want), (
        f"atan2({y!r}, {x!r}) = {got!r}, expected {want!r} (C99, with the sign of zero)")


def _angles(kind: str, rng: np.random.Generator, n: int) -> np.ndarray:
    if kind == "quarter":
        return rng.uniform(-np.pi / 4, np.pi / 4, n)
    if kind == "turns":
        return rng.uniform(-4 * np.pi, 4 * np.pi, n)
    if kind == "large":
        return rng.uniform(-8e5, 8e5, n)
    if kind == "tiny":
        return rng.choice([-1, 1], n) * 10.0 ** rng.uniform(-320, -3, n)
    if kind == "near-multiples-of-pi/2":  # where the reduction cancels most
        with mpmath.workprec(200):
            k = rng.integers(-500_000, 500_000, n)
            x = np.array([float(int(v) * mpmath.pi / 2) for v in k])
        return x + np.spacing(x) * rng.integers(-3, 4, n)
    raise ValueError(kind)


@pytest.mark.parametrize("kind", ["quarter", "turns", "large", "tiny", "near-multiples-of-pi/2"])
def test_sin_and_cos_are_within_one_ulp_of_the_correctly_rounded_values(kind: str) -> None:
    x = _angles(kind, np.random.default_rng(len(kind)), 2000)
    s, c = _ckernels.sincos(x)
    for name, got, fn in (("sin", s, mpmath.sin), ("cos", c, mpmath.cos)):
        want = correctly_rounded(fn, x)
        worst = int(ulps(got, want).argmax())
        assert ulps(got, want).max() <= 1, (
            f"{name}({x[worst]!r}) = {got[worst]!r}, correctly rounded {want[worst]!r}: "
            f"{ulps(got, want)[worst]} ulps, expected <= 1 [{kind}]")


def test_sin_and_cos_in_degrees_keep_the_exact_quadrants() -> None:
    deg = np.concatenate([np.arange(-720.0, 721.0, 90.0), np.random.default_rng(0).uniform(-720, 720, 2000)])
    s, c = _ckernels.sincos(deg, degrees=True)
    on_axis = deg % 90 == 0
    assert np.all(np.abs(s[on_axis]) + np.abs(c[on_axis]) == 1), "sin/cos of multiples of 90 deg must be exact"
    with mpmath.workprec(200):
        want_s = np.array([float(mpmath.sin(mpmath.mpf(float(d)) * mpmath.pi / 180)) for d in deg])
        want_c = np.array([float(mpmath.cos(mpmath.mpf(float(d)) * mpmath.pi / 180)) for d in deg])
    # one rounding of the reduced argument r * pi / 180 (as the numpy path) plus the kernel's ulp
    assert np.max(np.abs(s - want_s)) <= 2 * EPS and np.max(np.abs(c - want_c)) <= 2 * EPS, (
        f"sin/cos in degrees off by {np.max(np.abs(s - want_s)):.3g} / {np.max(np.abs(c - want_c)):.3g}, "
        f"expected <= {2 * EPS:.3g}")


@pytest.fixture
def numpy_kernels(monkeypatch: pytest.MonkeyPatch) -> Callable[[Callable[[], np.ndarray]], np.ndarray]:
    """Run a callable with eulerlab's numpy kernels."""

    def run(fn: Callable[[], np.ndarray]) -> np.ndarray:
        with monkeypatch.context() as m:
            m.setenv(_ckernels.KERNELS_ENV, "numpy")
            return fn()

    return run


def _angle_rows(seq: str, rng: np.random.Generator, n: int) -> np.ndarray:
    conv = convention(seq)
    a = rng.uniform(-np.pi, np.pi, (n, conv.n_axes))
    if conv.n_axes == 3:  # a third at the lock, a third near it
        lock = 0.0 if conv.is_proper else np.pi / 2
        a[::3, 1] = lock
        a[1::3, 1] = lock - rng.choice([1e-17, 1e-9, 1e-3], len(a[1::3]))
    return a


@pytest.mark.parametrize("degrees", [False, True], ids=["rad", "deg"])
@pytest.mark.parametrize("seq", ALL_SEQUENCES)
def test_compose_agrees_with_the_numpy_kernels(seq: str, degrees: bool, numpy_kernels: Callable) -> None:
    a = _angle_rows(seq, np.random.default_rng(1), 3000)
    if degrees:
        a = np.degrees(a)
        a[::7] = np.round(a[::7] / 90) * 90  # exact multiples of 90: exact zeros both ways
    got = eulerlab.compose(a, seq, degrees=degrees)
    want = numpy_kernels(lambda: eulerlab.compose(a, seq, degrees=degrees))
    diff = float(np.max(np.abs(got - want)))
    # each entry is a product of two or three sines and cosines, each within one ulp
    assert diff <= 2 * EPS, f"compiled compose differs from numpy by {diff:.3g} > {2 * EPS:.3g} [{seq}]"
    if degrees:
        assert np.array_equal(got[::7] == 0, want[::7] == 0), f"exact zeros differ at multiples of 90 deg [{seq}]"


def test_compose_of_huge_degree_angles_is_libms(numpy_kernels: Callable) -> None:
    """Past ~1e16 deg, a / 90 is no longer exact and the remainder leaves [-45, 45] deg: those rows
    go through libm as in the numpy path (they used to give entries of 1e162)."""
    rng = np.random.default_rng(14)
    a = np.column_stack([10.0 ** rng.uniform(10, 300, 5000) * rng.choice([-1, 1], 5000), rng.uniform(-90, 90, 5000),
                         10.0 ** rng.uniform(0, 30, 5000)])
    got = eulerlab.compose(a, "ZYX", degrees=True)
    want = numpy_kernels(lambda: eulerlab.compose(a, "ZYX", degrees=True))
    diff = float(np.max(np.abs(got - want)))
    assert diff <= 2 * EPS, f"huge degree angles: compiled compose differs from numpy by {diff:.3g}"


def test_compose_beyond_the_fast_reduction_is_libms(numpy_kernels: Callable) -> None:
    """Angles past 2^19 pi/2 go through libm's sin and cos (Payne-Hanek), as the numpy path does:
    rows of only such angles are bit for bit the numpy path's; inf and NaN give NaN."""
    far = np.array([[1e7, -3e9, 2.5e15], [1e6, -9e5, 8.3e5], [-1e300, 7e18, 1e22]])
    got = eulerlab.compose(far, "ZYX")
    assert np.array_equal(got, numpy_kernels(lambda: eulerlab.compose(far, "ZYX"))), "far angles differ from libm's"
    bad = np.array([[np.inf, 1.0, 2.0], [0.5, np.nan, 1e7], [-np.inf, 0.0, 0.0]])
    assert np.isnan(eulerlab.compose(bad, "ZYX")).any(axis=(1, 2)).all(), "inf/NaN angles must give NaN entries"


@pytest.mark.parametrize("lock", ["third", "first", "split"])
@pytest.mark.parametrize("seq", SEQUENCES)
def test_decompose_agrees_with_the_numpy_kernels(seq: str, lock: str, numpy_kernels: Callable) -> None:
    conv = convention(seq)
    rng = np.random.default_rng(2)
    m = np.concatenate([eulerlab.compose(_angle_rows(seq, rng, 2000), seq)]
                       + [CASES[c](conv, rng, 500) for c in CASES])
    got = eulerlab.decompose(m, seq, lock=lock)
    want = numpy_kernels(lambda: eulerlab.decompose(m, seq, lock=lock))
    diff = float(np.max(np.abs(got - want)))
    # the arctangents differ by at most one ulp each; angles are O(pi)
    assert diff <= 2 * np.spacing(np.pi), f"compiled decompose differs from numpy by {diff:.3g} [{seq}, {lock}]"


@pytest.mark.parametrize("seq", ["ZYX", "zxz"])
def test_decompose_rejects_and_nans_the_same_rows(seq: str, numpy_kernels: Callable) -> None:
    m = eulerlab.compose(np.random.default_rng(3).uniform(-3, 3, (40, 3)), seq)
    m[3] = -m[3]  # a reflection
    m[7, 0, 0] += 1e-3  # accepted, with the exact check
    m[11] = 0.0
    m[13, 1, 2] = np.nan
    m[17, 2, 2] = np.inf
    with pytest.warns(UserWarning, match="not orthogonal"):
        got = eulerlab.decompose(m, seq, invalid="nan")
    with pytest.warns(UserWarning, match="not orthogonal"):
        want = numpy_kernels(lambda: eulerlab.decompose(m, seq, invalid="nan"))
    assert np.array_equal(np.isnan(got), np.isnan(want)), f"NaN rows differ: {np.isnan(got).any(1)} vs numpy"
    assert np.isnan(got[[3, 11, 13, 17]]).all() and not np.isnan(got[7]).any(), got
    with pytest.raises(ValueError, match=r"matrix\[3\]"):
        eulerlab.decompose(m, seq)


def test_the_result_does_not_depend_on_chunks_threads_or_memory_layout() -> None:
    m = eulerlab.compose(np.random.default_rng(4).uniform(-3, 3, (100_003, 3)), "XYZ")
    whole = np.empty((m.shape[0], 3))
    screened = np.empty(m.shape[0], dtype=bool)
    _ckernels.decompose(_ckernels.library(), m, convention("XYZ"), "third", 1e-6, whole, screened)
    assert screened.all(), "every composed matrix passes the screen"
    fortran = np.asfortranarray(m)
    before = fortran.copy()
    for name, given in (("C order", m), ("Fortran order", fortran), ("a strided view", np.repeat(m, 2, 0)[::2])):
        got = eulerlab.decompose(given, "XYZ")
        assert np.array_equal(got, whole), f"decompose of {name} differs from one whole-batch call"
    assert np.array_equal(fortran, before), "decompose changed its input"


@pytest.mark.parametrize("value", ["fast", "NUMPY", "1"])
def test_a_bad_kernels_setting_names_the_choices(value: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(_ckernels.KERNELS_ENV, value)
    with pytest.raises(ValueError, match=rf"EULERLAB_KERNELS must be one of auto, numpy, compiled, got '{value}'"):
        eulerlab.decompose(np.eye(3), "ZYX")


def test_numpy_setting_is_honoured(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(_ckernels.KERNELS_ENV, "numpy")
    assert not _ckernels.available() and "numpy" in _ckernels.describe(), _ckernels.describe()


def test_a_stale_or_missing_library_is_refused_with_the_way_out(tmp_path: Path) -> None:
    """The project's CMakeLists.txt (the wheel's build, by hand the same) builds the source's hash into
    the library, and the loader refuses a library built from another kernels.c."""
    if shutil.which("cmake") is None:
        pytest.skip("no cmake on PATH (the install's build fetches one from PyPI; this test runs CMake itself)")
    project = tmp_path / "project"
    kernels = project / "src" / "eulerlab" / "_ckernels"
    kernels.mkdir(parents=True)
    shutil.copy(ROOT / "CMakeLists.txt", project)
    source = kernels / "kernels.c"
    shutil.copy(_ckernels.SOURCE, source)
    # Debug (-O0): what is tested is the hash built in and checked on load, not the optimiser (the
    # Release build is the install's, and the other tests here run its kernels): 1 s, not 40
    for step in (["-S", str(project), "-B", str(tmp_path / "build"), "-DCMAKE_BUILD_TYPE=Debug"],
                 ["--build", str(tmp_path / "build")]):
        done = subprocess.run(["cmake", *step], capture_output=True, text=True, timeout=300, check=False)
        assert done.returncode == 0, f"cmake {' '.join(step)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    library = kernels / _ckernels.LIBRARY.name
    lib, why = _ckernels.open_library(library, source)
    assert lib is not None, why
    source.write_text(source.read_text() + "\n/* edited */\n")
    lib, why = _ckernels.open_library(library, source)
    assert lib is None and "built from another kernels.c" in why and _ckernels.REBUILD in why, why
    lib, why = _ckernels.open_library(tmp_path / "absent.so", source)
    assert lib is None and "no compiled kernels" in why, why
