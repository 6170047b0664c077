"""Accuracy of compose(decompose(R)) over every three-axis convention and every case family."""

from __future__ import annotations

import functools
import zlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import eulerlab
from eulerlab import _ckernels, ambiguity, oracle
from eulerlab.conventions import SEQUENCES, convention

from .cases import CASES

N = 20_000
BUDGET = {np.float64: 1.5e-15, np.float32: 1e-6}


@pytest.fixture(params=["compiled", "numpy"])
def kernels(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Each accuracy test twice: with the compiled kernels (the default) and the numpy fallback."""
    if request.param == "compiled" and not _ckernels.available():
        pytest.skip(_ckernels.describe())
    monkeypatch.setenv(_ckernels.KERNELS_ENV, request.param)
    return str(request.param)


def _recon_error(matrices: np.ndarray, seq: str) -> tuple[float, int]:
    angles = eulerlab.decompose(matrices, seq)
    err = np.max(np.abs(eulerlab.compose(angles, seq).astype(np.float64) - matrices), axis=(-2, -1))
    return float(err.max()), int(err.argmax())


@pytest.mark.parametrize("dtype", [np.float64, np.float32], ids=["f64", "f32"])
@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("seq", SEQUENCES)
def test_round_trip_accuracy(seq: str, case: str, dtype: type, kernels: str) -> None:
    rng = np.random.default_rng(zlib.crc32(f"{seq}-{case}".encode()))
    matrices = CASES[case](convention(seq), rng, N).astype(dtype)
    worst, at = _recon_error(matrices, seq)
    assert worst <= BUDGET[dtype], (
        f"max |compose(decompose(R)) - R| = {worst:.3g}, but should be <= {BUDGET[dtype]:g} "
        f"[decompose(seq={seq!r}), case {case}, {np.dtype(dtype).name}, {kernels} kernels, "
        f"R = {matrices[at].astype(float).tolist()!r}]"
    )


@pytest.mark.parametrize("seq", SEQUENCES)
def test_output_dtype_and_range(seq: str) -> None:
    conv = convention(seq)
    rng = np.random.default_rng(1)
    for dtype in (np.float32, np.float64):
        m = np.concatenate([CASES[c](conv, rng, 500) for c in CASES]).astype(dtype)
        a = eulerlab.decompose(m, seq)
        assert a.dtype == dtype, f"decompose returned {a.dtype}, but should keep {np.dtype(dtype)}"
        for k, (lo, hi) in enumerate(conv.ranges):
            slack = 4 * np.finfo(dtype).eps * np.pi
            bad = (a[:, k] < lo - slack) | (a[:, k] > hi + slack)
            assert not bad.any(), f"angle {k} = {a[bad, k][:3]} outside [{lo}, {hi}] [seq={seq!r}]"


@pytest.mark.parametrize("seq", SEQUENCES)
def test_compose_matches_scipy_and_oracle(seq: str, kernels: str) -> None:
    rng = np.random.default_rng(2)
    a = rng.uniform(-np.pi, np.pi, (2000, 3))
    ours = eulerlab.compose(a, seq)
    theirs = Rotation.from_euler(seq, a).as_matrix()
    assert np.max(np.abs(ours - theirs)) < 4e-15, f"compose differs from scipy [seq={seq!r}]"
    for row in a[:20]:
        ulps = oracle.matrix_error_ulps(eulerlab.compose(row, seq), oracle.compose_exact(row, seq))
        assert ulps <= 4, f"compose({row.tolist()}, {seq!r}) is {ulps:.2f} ulps from the mpmath oracle, should be <= 4"


@functools.cache
def _decompose_exact(matrix: bytes, seq: str) -> tuple[float, ...]:
    """The oracle's angles of a matrix (its float64 bytes), computed once: the two kernels' composed
    inputs are mostly the same bits, and the mpmath oracle is most of the test's time."""
    return tuple(float(v) for v in oracle.decompose_exact(np.frombuffer(matrix).reshape(3, 3), seq))


@pytest.mark.parametrize("seq", SEQUENCES)
def test_decompose_matches_oracle_in_ulps(seq: str, kernels: str) -> None:
    """Away from the lock (where the angles are well conditioned) the angles are within a few
    ulps of the exact angles of the (exactly orthonormalised) input matrix."""
    rng = np.random.default_rng(3)
    conv = convention(seq)
    a = rng.uniform(-3.0, 3.0, (30, 3))
    a[:, 1] = rng.uniform(-1.2, 1.2, 30) if conv.is_tait_bryan else rng.uniform(0.4, 2.7, 30)
    for row in eulerlab.compose(a, seq):
        ours = eulerlab.decompose(row, seq)
        exact = _decompose_exact(row.tobytes(), seq)
        # absolute error in ulps of pi (angles are O(1); relative ulps explode near 0)
        err = max(abs(float(o) - float(e)) for o, e in zip(ours, exact)) / np.spacing(np.pi)
        assert err <= 8, f"decompose is {err:.1f} ulps(pi) from the oracle [seq={seq!r}, R={row.tolist()}]"


@pytest.mark.parametrize("seq", SEQUENCES)
def test_decompose_of_compose_is_in_the_class(seq: str) -> None:
    rng = np.random.default_rng(4)
    a = rng.uniform(-4, 4, (5000, 3))
    back = eulerlab.decompose(eulerlab.compose(a, seq), seq)
    can = ambiguity.canonicalize(a, seq)
    err = np.max(np.abs(ambiguity.wrap(back - can)))
    assert err < 1e-9, f"decompose(compose(a)) is {err:.3g} from the canonical triple of a [seq={seq!r}]"


lock_draws = st.tuples(
    st.floats(-np.pi, np.pi), st.sampled_from([-1.0, 1.0]),
    st.floats(0, 1e-2) | st.sampled_from([0.0, 1e-17, 1e-12, 1e-8]),
    st.floats(-np.pi, np.pi),
)


@given(seq=st.sampled_from(SEQUENCES), draw=lock_draws)
def test_round_trip_near_lock_property(seq: str, draw: tuple[float, float, float, float]) -> None:
    """Hypothesis drives the distance to the lock (shrinking to exactly 0) and the outer angles."""
    conv = convention(seq)
    a1, side, dist, a3 = draw
    lock = conv.lock_values[1] if side > 0 else conv.lock_values[0]
    mid = lock - dist if lock > 0 else lock + dist
    m = eulerlab.compose([a1, mid, a3], seq)
    err = float(np.max(np.abs(eulerlab.compose(eulerlab.decompose(m, seq), seq) - m)))
    assert err <= 1.5e-15, f"recon err {err:.3g} > 1.5e-15 at angles {(a1, mid, a3)} [seq={seq!r}]"


@pytest.mark.parametrize("seq", ["XZ", "xz", "ZY", "yx", "X", "z"])
def test_fewer_axes_round_trip(seq: str, kernels: str) -> None:
    conv = convention(seq)
    a = np.random.default_rng(5).uniform(-np.pi, np.pi, (1000, conv.n_axes))
    back = eulerlab.decompose(eulerlab.compose(a, seq), seq)
    assert np.max(np.abs(ambiguity.wrap(back - a))) < 2e-15, f"two/one-axis round trip failed [seq={seq!r}]"
    ref = Rotation.from_euler(seq, a).as_matrix()
    assert np.max(np.abs(eulerlab.compose(a, seq) - ref)) < 4e-15, f"compose differs from scipy [seq={seq!r}]"


@pytest.mark.parametrize("seq", SEQUENCES)
def test_subnormal_small_entries_at_the_lock(seq: str, kernels: str) -> None:
    """Locked matrices whose vanishing entries are subnormal (5e-324) and whose locked combination
    is tiny: the cos-scaled pair must not underflow in the products that recover the combination."""
    conv = convention(seq)
    rng = np.random.default_rng(6)
    for lock in np.degrees(conv.lock_values):
        m = eulerlab.compose([1e-13, lock, 0.0], seq, degrees=True)
        zeros = m == 0
        m = np.where(zeros, rng.choice([-5e-324, 5e-324, 0.0], m.shape), m)
        err = float(np.max(np.abs(eulerlab.compose(eulerlab.decompose(m, seq), seq) - m)))
        assert err <= 1.5e-15, f"recon err {err:.3g} for R = {m.tolist()} [seq={seq!r}]"
