"""The one reading model (:class:`eulerlab._readings.Reading`): sequence x argument order x unit x
transpose x quaternion layout, shared by data identification and the engine's root causes."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import eulerlab
from eulerlab._readings import UNIT_SCALES, Reading, readings
from eulerlab.properties import load_target
from eulerlab.properties._probe import probe_compose, probe_decompose


def _angles(k: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.3, 1.3, (7, k))


@pytest.mark.parametrize("kwargs, fragment", [
    ({"seq": "XXY"}, "XXY"),
    ({"seq": "ZYX", "order": (0, 1)}, r"permutation of \(0, 1, 2\).*got \(0, 1\)"),
    ({"seq": "ZYX", "order": (0, 1, 1)}, r"got \(0, 1, 1\)"),
    ({"seq": "XZ", "order": ("a", "b")}, r"permutation of \(0, 1\), got \('a', 'b'\)"),
    ({"seq": "XZ", "order": (1.0, 0.0)}, r"permutation of \(0, 1\), got \(1.0, 0.0\)"),
    ({"seq": "ZYX", "unit": "grad"}, "unknown angle unit 'grad'"),
    ({"seq": "ZYX", "layout": "wzyx"}, "unknown quaternion layout 'wzyx'"),
], ids=["bad-seq", "short-order", "repeated-order", "text-order", "float-order", "bad-unit", "bad-layout"])
def test_a_bad_reading_names_the_value(kwargs: dict[str, Any], fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        Reading(**kwargs)


def test_defaults_are_the_plain_convention() -> None:
    r = Reading(seq="ZYX")
    assert (r.order, r.unit, r.transposed, r.layout) == ((0, 1, 2), "radians", False, None), repr(r)
    assert r.plain and r.in_order and r.corrections == 0 and r.scale == 1.0, repr(r)
    r = Reading(seq="zyx", order=tuple(np.argsort([2, 1, 0])))
    assert r == Reading(seq="zyx", order=(2, 1, 0)) and all(type(i) is int for i in r.order), \
        f"an order of numpy integers should become plain ints, got {r.order!r}"


@pytest.mark.parametrize("reading, corrections, phrase, label", [
    (Reading(seq="ZYX"), 0, "intrinsic ZYX", "ZYX"),
    (Reading(seq="zyx", order=(2, 1, 0)), 1, "extrinsic zyx with the angles in the order (a3, a2, a1)",
     "zyx, angles (a3, a2, a1)"),
    (Reading(seq="YZX", transposed=True, unit="degrees"), 2,
     "intrinsic YZX with the matrix transposed (a passive rotation) and the angles in degrees",
     "YZX, transposed, in degrees"),
    (Reading(seq="XZ", order=(1, 0), transposed=True, unit="radians read as degrees"), 3,
     "intrinsic XZ with the angles in the order (a2, a1), the matrix transposed (a passive rotation) and the "
     "angles in radians where degrees are declared",
     "XZ, angles (a2, a1), transposed, radians where degrees are declared"),
], ids=["plain", "reordered", "passive-degrees", "everything"])
def test_phrase_label_and_corrections(reading: Reading, corrections: int, phrase: str, label: str) -> None:
    assert reading.corrections == corrections, f"{reading!r}: {reading.corrections} corrections, expected {corrections}"
    assert reading.phrase == phrase, f"phrase {reading.phrase!r}, expected {phrase!r}"
    assert reading.label == label, f"label {reading.label!r}, expected {label!r}"
    assert reading.describe(eulerlab.convention("XYZ")) == f"implements {phrase}, not intrinsic XYZ"


@pytest.mark.parametrize("reading, sentence", [
    (Reading(seq="ZYX", unit="degrees"), "follows the declared intrinsic ZYX, but with the angles in degrees"),
    (Reading(seq="ZYX", transposed=True), "follows the declared intrinsic ZYX, but with the matrix transposed "
                                          "(a passive rotation)"),
    (Reading(seq="ZYX"), "follows the declared intrinsic ZYX"),
], ids=["degrees", "transposed", "nothing-changed"])
def test_a_reading_of_the_declared_sequence_says_what_differs(reading: Reading, sentence: str) -> None:
    """The degrees root cause in plain words: not "implements intrinsic ZYX (angles scaled pi/180), not
    intrinsic ZYX"."""
    got = reading.describe(eulerlab.convention("ZYX"))
    assert got == sentence, f"expected {sentence!r}, got {got!r}"


@pytest.mark.parametrize("reading", [
    Reading(seq="ZYX"),
    Reading(seq="yzy", order=(1, 2, 0), unit="degrees", transposed=True),
    Reading(seq="XZ", order=(1, 0), unit="radians read as degrees"),
    Reading(seq="y", transposed=True),
], ids=lambda r: r.phrase)
def test_compose_follows_the_reading_and_the_counterpart_gives_the_same_rotations(reading: Reading) -> None:
    k = len(reading.order)
    a = _angles(k)
    want = eulerlab.compose(a[:, list(reading.order)] * UNIT_SCALES[reading.unit], reading.seq)
    want = np.swapaxes(want, -1, -2) if reading.transposed else want
    err = float(np.max(np.abs(reading.compose(a) - want)))
    assert err <= 1e-15, f"{reading!r}.compose is off the convention it names by {err:.3g}"
    twin = reading.counterpart()
    assert twin.seq != reading.seq and twin.counterpart() == reading, \
        f"{reading!r} -> {twin!r} -> {twin.counterpart()!r}: the counterpart's counterpart should be the reading"
    err = float(np.max(np.abs(twin.compose(a) - reading.compose(a))))
    assert err <= 1e-14, f"{twin!r} should make the same rotations as {reading!r}, off by {err:.3g}"


def test_compose_refuses_the_wrong_number_of_angles() -> None:
    with pytest.raises(ValueError, match=r"angles must have shape \(n, 3\) for 'ZYX', got \(4, 2\)"):
        Reading(seq="ZYX").compose(np.zeros((4, 2)))


@pytest.mark.parametrize("n_axes, expected", [(1, 6 * 1 * 2 * 3), (2, 12 * 2 * 2 * 3), (3, 24 * 6 * 2 * 3)],
                         ids=["one-axis", "two-axis", "three-axis"])
def test_readings_span_the_search_space(n_axes: int, expected: int) -> None:
    got = readings(n_axes)
    assert len(got) == len(set(got)) == expected, f"{len(got)} readings ({len(set(got))} distinct), expected {expected}"
    assert all(len(r.order) == n_axes and r.layout is None for r in got)
    assert {r.unit for r in got} == set(UNIT_SCALES) and {r.transposed for r in got} == {False, True}


def test_readings_refuse_four_axes() -> None:
    with pytest.raises(ValueError, match="n_axes must be 1, 2 or 3, got 4"):
        readings(4)


class _PassiveDegrees:
    """compose and decompose in degrees, with transposed matrices, declared as radians."""

    convention = "YZX"
    batched = True

    def compose(self, a: np.ndarray) -> np.ndarray:
        return np.swapaxes(eulerlab.compose(a, "YZX", degrees=True), -1, -2)

    def decompose(self, m: np.ndarray) -> np.ndarray:
        return eulerlab.decompose(np.swapaxes(m, -1, -2), "YZX", degrees=True)


@pytest.mark.parametrize("probe", [probe_compose, probe_decompose], ids=["compose", "decompose"])
def test_probing_a_target_names_its_reading_first(probe: Any) -> None:
    found = probe(load_target(_PassiveDegrees()), np.random.default_rng(1))
    want = Reading(seq="YZX", transposed=True, unit="degrees")
    assert found and found[0] == want, f"expected {want!r} first, got {found[:3]}"
    assert Reading(seq="YZX") not in found, "the declared reading does not reproduce the target"


def test_probing_a_target_that_answers_nan_finds_nothing() -> None:
    class _Nan:
        convention = "ZYX"
        batched = True

        def compose(self, a: np.ndarray) -> np.ndarray:
            return np.full((len(a), 3, 3), math.nan)

    assert probe_compose(load_target(_Nan()), np.random.default_rng(2)) == []
