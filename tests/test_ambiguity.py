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


@pytest.mark.parametrize("name", ["alternate", "equivalent", "identifiable_sign", "lock_distance", "lock_family"])
def test_a_sequence_with_fewer_axes_is_refused_by_the_function_called(name: str) -> None:
    """The error names the function the user called (equivalent said "alternate needs ...")."""
    fn = getattr(ambiguity, name)
    arg = 0.1 if name == "identifiable_sign" else [0.1, 0.2]
    with pytest.raises(ValueError, match=rf"^{name} needs a three-axis sequence, got 'XZ' \(2 axes\)"):
        fn(arg, "XZ")
