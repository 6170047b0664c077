"""Non-uniqueness classes, lock families, lock policies, canonical form and continuity."""

from __future__ import annotations

import math

import numpy as np
import pytest

import eulerlab
from eulerlab import ambiguity
from eulerlab.conventions import SEQUENCES, convention

RNG = np.random.default_rng(11)


def _random_triples(seq: str, n: int = 500) -> np.ndarray:
    return ambiguity.canonicalize(RNG.uniform(-4, 4, (n, 3)), seq)


def _in_box(a: np.ndarray, seq: str) -> np.ndarray:
    lo, hi = convention(seq).ranges[1]
    return (a[..., 1] >= lo) & (a[..., 1] <= hi)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_both_triples_give_the_same_rotation_and_one_is_canonical(seq: str) -> None:
    a = _random_triples(seq)
    both = ambiguity.equivalent(a, seq)
    m = eulerlab.compose(both, seq)
    assert np.max(np.abs(m[:, 0] - m[:, 1])) < 4e-15, f"the two triples differ as rotations [seq={seq!r}]"
    assert _in_box(both[:, 0], seq).all() and not _in_box(both[:, 1], seq).any(), (
        f"exactly one triple of each class should be in the canonical box [seq={seq!r}]")


@pytest.mark.parametrize("seq", SEQUENCES)
def test_canonicalize_is_idempotent_and_keeps_the_rotation(seq: str) -> None:
    a = RNG.uniform(-10, 10, (500, 3))
    can = ambiguity.canonicalize(a, seq)
    np.testing.assert_allclose(ambiguity.canonicalize(can, seq), can, atol=0)
    np.testing.assert_allclose(eulerlab.compose(can, seq), eulerlab.compose(a, seq), atol=1e-14)
    assert _in_box(can, seq).all()


@pytest.mark.parametrize("lock_index", [0, 1], ids=["lower-lock", "upper-lock"])
@pytest.mark.parametrize("seq", SEQUENCES)
def test_lock_family_members_are_one_rotation(seq: str, lock_index: int) -> None:
    conv = convention(seq)
    a = np.array([0.7, conv.lock_values[lock_index], -0.4])
    fam = ambiguity.lock_family(a, seq)
    members = fam.member(np.linspace(-3, 3, 25))
    m = eulerlab.compose(members, seq)
    spread = np.max(np.abs(m - eulerlab.compose(a, seq)))
    assert spread < 1e-15 * 8, f"family members ({fam.fixed} = {fam.value}) are not one rotation: {spread:.3g}"
    # the free combination really is free: changing it along the family does not move R, and
    # changing the fixed one does
    moved = a + np.array([0.1, 0.0, fam.kappa * 0.1])
    assert np.max(np.abs(eulerlab.compose(moved, seq) - eulerlab.compose(a, seq))) > 0.05


def test_identifiable_combination_of_the_notes() -> None:
    """euler(alpha, theta, beta): alpha - beta at theta = +pi/2, alpha + beta at -pi/2."""
    assert ambiguity.lock_family([0.5, math.pi / 2, 0.2], "notes").fixed == "a1 - a3"
    assert ambiguity.lock_family([0.5, -math.pi / 2, 0.2], "notes").fixed == "a1 + a3"


def test_lock_family_rejects_unlocked() -> None:
    with pytest.raises(ValueError, match="not at a lock"):
        ambiguity.lock_family([0.1, 0.3, 0.2], "ZYX")
    with pytest.raises(ValueError, match="three-axis"):
        ambiguity.lock_family([0.1, 0.3], "XZ")


@pytest.mark.parametrize("policy", ["third", "first", "split"])
@pytest.mark.parametrize("seq", SEQUENCES)
def test_lock_policies(seq: str, policy: str) -> None:
    conv = convention(seq)
    a = RNG.uniform(-3, 3, (200, 3))
    a[:, 1] = RNG.choice(np.degrees(conv.lock_values), 200)
    m = eulerlab.compose(np.degrees(a[:, [0]]).repeat(3, 1) * [1, 0, 1] + a * [0, 1, 0], seq, degrees=True)
    out = eulerlab.decompose(m, seq, lock=policy)  # type: ignore[arg-type]
    assert np.max(np.abs(eulerlab.compose(out, seq) - m)) < 1.5e-15
    if policy == "third":
        assert np.all(out[:, 2] == 0), f"lock='third' should zero the last angle, got {out[:3]}"
    elif policy == "first":
        assert np.all(out[:, 0] == 0), f"lock='first' should zero the first angle, got {out[:3]}"
    else:
        assert np.allclose(np.abs(out[:, 0]), np.abs(out[:, 2]), atol=1e-15), f"split not equal: {out[:3]}"


@pytest.mark.parametrize("seq", SEQUENCES)
def test_lock_distance_from_angles_and_from_matrices_agree(seq: str) -> None:
    conv = convention(seq)
    a = _random_triples(seq)
    d = 10 ** RNG.uniform(-15, -1, 500)
    lock = RNG.choice(np.array(conv.lock_values), 500)
    a[:, 1] = lock - np.sign(lock - np.mean(conv.lock_values)) * d
    from_angles = ambiguity.lock_distance(a, seq)
    from_matrix = ambiguity.lock_distance_matrix(eulerlab.compose(a, seq), seq)
    # d itself is known to the rounding of lock -+ d and of the float lock value: ulp(pi)
    np.testing.assert_allclose(from_angles, d, rtol=1e-6, atol=np.spacing(np.pi))
    np.testing.assert_allclose(from_matrix, d, rtol=1e-6, atol=np.spacing(np.pi))


@pytest.mark.parametrize("seq", SEQUENCES)
def test_reference_picks_the_nearest_member(seq: str) -> None:
    a = _random_triples(seq, 300)
    alt = ambiguity.alternate(a, seq) + 2 * np.pi * RNG.integers(-2, 3, (300, 3))
    ref = alt + RNG.uniform(-0.2, 0.2, alt.shape)
    got = eulerlab.decompose(eulerlab.compose(a, seq), seq, reference=ref)
    np.testing.assert_allclose(got, alt, atol=1e-9)


def test_reference_at_the_lock_projects_onto_the_family() -> None:
    m = eulerlab.compose([0.0, 90.0, 30.0], "ZYX", degrees=True)  # a1 - a3 = -30 deg fixed
    got = eulerlab.decompose(m, "ZYX", degrees=True, reference=[50.0, 80.0, 70.0])
    # the point of the line a1 - a3 = -30 nearest (50, 70) is (45, 75)
    np.testing.assert_allclose(got, [45.0, 90.0, 75.0], atol=1e-12)


def test_unwrap_makes_a_trajectory_continuous() -> None:
    t = np.linspace(0, 1, 2001)
    truth = np.stack([4 * np.pi * t, 0.5 * np.pi * np.sin(2 * np.pi * t) * 1.2, -3 * np.pi * t], -1)
    seq = "ZYX"
    raw = eulerlab.decompose(eulerlab.compose(truth, seq), seq)
    assert np.max(np.abs(np.diff(raw, axis=0))) > 3, "the raw decomposition should jump"
    smooth = ambiguity.unwrap(raw, seq)
    steps = np.max(np.abs(np.diff(smooth, axis=0)))
    assert steps < 0.1, f"unwrapped trajectory still jumps by {steps:.3g}"
    np.testing.assert_allclose(eulerlab.compose(smooth, seq), eulerlab.compose(truth, seq), atol=1e-14)


def test_unwrap_through_an_exact_lock() -> None:
    seq = "xyz"
    deg = np.array([[10.0, 80.0, 5.0], [12.0, 90.0, 7.0], [14.0, 80.0, 9.0]])
    raw = eulerlab.decompose(eulerlab.compose(deg, seq, degrees=True), seq, degrees=True)
    smooth = ambiguity.unwrap(raw, seq, degrees=True)
    assert np.max(np.abs(np.diff(smooth, axis=0))) < 15, f"jump through the lock: {smooth}"


def _one_by_one(a: np.ndarray, seq: str, lock_tol: float, locked: np.ndarray,
                start: np.ndarray | None) -> np.ndarray:
    """unwrap's definition, sample by sample: each finite sample the member of its class nearest the
    previous finite output (locked samples: the free combination carried over)."""
    out, prev = a.copy(), start
    for t in range(len(a)):
        if not np.isfinite(a[t]).all():
            continue
        if prev is not None:
            out[t] = (ambiguity.nearest(a[t], seq, prev, lock_tol=math.inf if locked[t] else lock_tol)
                      if len(seq) == 3 else prev + ambiguity.wrap(a[t] - prev))
        prev = out[t]
    return out


def _trajectory(seq: str, n: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """Canonical triples along a path that turns several times and passes the lock (one sample at
    it, some within 1e-3 of it), with a NaN sample, an inf one and two flagged as locked."""
    conv = convention(seq)
    t = np.linspace(0, 1, n)
    if conv.n_axes < 3:
        a = np.stack([9 * np.pi * t, -7 * np.pi * t], -1)[:, :conv.n_axes]
    else:
        lock = conv.lock_values[1]
        a = np.stack([6 * np.pi * t, lock - 0.6 * np.abs(np.cos(5 * np.pi * t)), -4 * np.pi * t], -1)
        a[n // 2, 1] = lock
    raw = eulerlab.decompose(eulerlab.compose(a, seq), seq)
    raw[50], raw[51, 0] = np.nan, np.inf
    flagged = np.zeros(n, dtype=bool)
    flagged[[120, 121]] = True
    return raw, flagged


@pytest.mark.parametrize("lock_tol", [0.0, 1e-3], ids=["exact-lock", "lock-tol"])
@pytest.mark.parametrize("seq", ["ZYX", "xzx", "YXY", "zxy", "XZ"])
def test_unwrap_equals_its_sample_by_sample_definition(seq: str, lock_tol: float) -> None:
    """The vectorised pass (a running parity of branch flips, whole turns by cumulative sums) gives
    what the definition gives sample by sample, also across a NaN, an inf and locked samples."""
    raw, flagged = _trajectory(seq)
    got = ambiguity.unwrap(raw, seq, lock_tol=lock_tol, locked=flagged)
    want = _one_by_one(raw, seq, lock_tol, flagged if len(seq) == 3 else np.zeros(len(raw), bool), None)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, equal_nan=True,
                               err_msg=f"unwrap differs from its definition [seq={seq!r}, lock_tol={lock_tol}]")
    assert np.array_equal(got[[50, 51]], raw[[50, 51]], equal_nan=True), (
        f"the NaN and inf samples should come back as given, got {got[[50, 51]]}")
    steps = np.max(np.abs(np.diff(np.delete(got, [50, 51], axis=0), axis=0)))
    assert steps < 1.0, f"the unwrapped trajectory still jumps by {steps:.3g} rad [seq={seq!r}]"


@pytest.mark.parametrize("lock_tol", [0.0, 1e-3], ids=["exact-lock", "lock-tol"])
@pytest.mark.parametrize("seq", ["ZYX", "yzy"])
def test_unwrap_in_degrees_is_unwrap_in_radians(seq: str, lock_tol: float) -> None:
    """degrees=True converts the angles, start and lock_tol alike (lock_tol was once compared in
    degrees with a distance in radians)."""
    raw, flagged = _trajectory(seq)
    rad = ambiguity.unwrap(raw[1:], seq, lock_tol=lock_tol, locked=flagged[1:], start=raw[0])
    deg = ambiguity.unwrap(np.rad2deg(raw[1:]), seq, degrees=True, lock_tol=math.degrees(lock_tol),
                           locked=flagged[1:], start=np.rad2deg(raw[0]))
    np.testing.assert_allclose(deg, np.rad2deg(rad), rtol=0, atol=1e-9, equal_nan=True,
                               err_msg=f"unwrap in degrees differs from unwrap in radians [seq={seq!r}]")


@pytest.mark.parametrize("seq", ["ZYX", "zxz", "XZ"])
def test_unwrap_chunk_by_chunk_equals_the_whole(seq: str) -> None:
    """``start`` continues a trajectory: chunks that each start from the last output sample of the
    one before give the whole trajectory's result (as fit_series does with dask chunks)."""
    raw, flagged = _trajectory(seq)
    locked = flagged if len(seq) == 3 else None
    whole = ambiguity.unwrap(raw, seq, locked=locked)
    parts, start = [], None
    for lo, hi in [(0, 1), (1, 51), (51, 52), (52, 200), (200, 400)]:  # chunks ending on the NaN and on the inf
        part = ambiguity.unwrap(raw[lo:hi], seq, start=start, locked=None if locked is None else locked[lo:hi])
        parts.append(part)
        finite = part[np.isfinite(part).all(axis=1)]
        start = finite[-1] if len(finite) else start
    np.testing.assert_allclose(np.concatenate(parts), whole, rtol=0, atol=0, equal_nan=True,
                               err_msg=f"chunk by chunk differs from the whole trajectory [seq={seq!r}]")


def test_one_nan_sample_does_not_spoil_the_rest_of_the_trajectory() -> None:
    """A NaN angle once made every later sample's first angle NaN."""
    path = np.array([[0.3, 1.3, 0.1], [np.nan, 1.3, 0.2], [0.5, 1.3, 0.1], [-3.1, 0.2, 0.0]])
    got = ambiguity.unwrap(path, "ZYX")
    assert np.isfinite(got[[0, 2, 3]]).all(), f"the finite samples should stay finite, got {got.tolist()}"
    np.testing.assert_allclose(got[3], ambiguity.nearest(path[3], "ZYX", path[2]), atol=0,
                               err_msg="the sample after the NaN should follow the last finite one")


def test_unwrap_treats_samples_within_lock_tol_as_locked() -> None:
    """lock_tol once only chose which samples were handled one by one, and those were then not
    treated as locked: the free combination came from the sample, not from the previous one."""
    path = np.array([[0.3, 1.3, 0.1], [2.0, np.pi / 2 - 0.05, -1.0]])
    got = ambiguity.unwrap(path, "ZYX", lock_tol=0.1)
    np.testing.assert_allclose(got[1], ambiguity.nearest(path[1], "ZYX", path[0], lock_tol=0.1), atol=1e-15)
    np.testing.assert_allclose(got[1], [1.7, np.pi / 2, -1.3], atol=1e-15,
                               err_msg="a1 - a3 = 3 kept, a1 + a3 = 0.4 carried over from the sample before")


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"start": [0.1, 0.2]}, r"start must have shape \(\.\.\., 3\), got shape \(2,\)"),
    ({"start": np.zeros((2, 3))}, r"start must be one finite sample of shape \(3,\), got an array of shape \(2, 3\)"),
    ({"start": [0.1, np.nan, 0.2]}, r"start must be one finite sample of shape \(3,\), got .* = \[0.1, nan, 0.2\]"),
    ({"locked": [True]}, r"locked must be \(2,\) booleans, one per sample, got \[True\]"),
    ({"locked": np.array([0, 1])}, r"locked must be \(2,\) booleans, one per sample, got an array of shape \(2,\)"),
], ids=["start-length", "start-batch", "start-nan", "locked-length", "locked-ints"])
def test_unwrap_refuses_a_bad_start_or_locked(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ambiguity.unwrap(np.zeros((2, 3)), "ZYX", **kwargs)


@pytest.mark.parametrize("name", ["alternate", "equivalent", "identifiable_sign", "lock_distance", "lock_family"])
def test_a_sequence_with_fewer_axes_is_refused_by_the_function_called(name: str) -> None:
    """The error names the function the user called (equivalent said "alternate needs ...")."""
    fn = getattr(ambiguity, name)
    arg = 0.1 if name == "identifiable_sign" else [0.1, 0.2]
    with pytest.raises(ValueError, match=rf"^{name} needs a three-axis sequence, got 'XZ' \(2 axes\)"):
        fn(arg, "XZ")
