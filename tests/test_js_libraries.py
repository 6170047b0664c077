"""Babylon.js, PlayCanvas and cannon-es through the js line-protocol adapters: compose agrees with
the reference on every declared convention (whole box, locks, boundaries), and the suite finds in
each library what docs/LIBRARIES.md describes, while the families that should pass do pass. Every
test skips with the reason when the js adapters are not built (`eulerlab adapters build babylonjs`)."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache

import numpy as np
import pytest

import eulerlab
from eulerlab.adapters import _native
from eulerlab.properties import CheckOptions, CheckReport, PropertyResult, check, load_target

from .cases import MISLABELLED, angles_with_locks

JS_LIBRARIES = ("babylonjs", "playcanvas", "cannon-es", "cannon-es-compose")
CASES = [(name, seq) for name in JS_LIBRARIES for seq in _native.NATIVE[name].conventions]
OPTIONS = CheckOptions(sweep=2000, budget=1.0, shrink_examples=20)
HALF_PI = math.pi / 2


def _require(name: str) -> None:
    state = _native.status(name)
    if state != "available":
        pytest.skip(f"{name}: {state}")


def _answers(name: str, seq: str, which: str) -> tuple[np.ndarray, np.ndarray, str]:
    """(the angles of :func:`~tests.cases.angles_with_locks`, the library's ``which`` of them, the sequence it computes:
    the declared one, or the one a documented convention really is)."""
    _require(name)
    a = angles_with_locks(seq)
    res = load_target(name, seq=seq).call(which, a)
    assert not any(res.errors), f"{name} {seq}: expected no row errors, got {res.errors[:2]}"
    return a, res.values, MISLABELLED.get((name, seq), seq)


@pytest.mark.parametrize("name, seq", CASES, ids=[f"{n}-{s}" for n, s in CASES])
def test_compose_matches_the_reference(name: str, seq: str) -> None:
    a, got, computes = _answers(name, seq, "compose")
    err = float(np.max(np.abs(got - eulerlab.compose(a, computes))))
    assert err < 1e-12, (f"{name} compose differs from eulerlab.compose(a, {computes!r}) by {err:.3g} "
                         "(expected < 1e-12)")


@cache
def _report(name: str, declared: str | None = None) -> CheckReport:
    adapter = _native.NATIVE[name]
    if declared is not None:  # the library declared as its documentation words it
        adapter = replace(adapter, convention=declared, conventions=(declared,))
    target = load_target(adapter)  # type: ignore[arg-type]  # frozen adapters have a read-only `convention`
    return check(target, options=OPTIONS)


def _row(report: CheckReport, name: str, seq: str) -> PropertyResult:
    rows = [r for r in report.results if r.name == name and r.seq == seq]
    assert len(rows) == 1, f"expected one {name!r} row for {seq}, got {len(rows)}"
    return rows[0]


def _output(row: PropertyResult) -> list[float]:
    """The failing row's counterexample output (angles in radians)."""
    assert row.status == "fail" and row.counterexample is not None, (
        f"expected {row.name} on {row.seq} to fail with a counterexample, got {row.status}: {row.detail[:200]}")
    return list(row.counterexample["output"])


def _family_status(report: CheckReport, seq: str) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for r in report.results:
        if r.seq == seq:
            out.setdefault(r.family, set()).add(r.status)
    return out


def _assert_pass(report: CheckReport, seq: str, families: tuple[str, ...]) -> None:
    """Each family ran on ``seq`` and passed (its rows pass, or skip where a direction is missing)."""
    status = _family_status(report, seq)
    for family in families:
        failed = [f"{r.name}: {r.detail[:120]}" for r in report.failed if r.seq == seq and r.family == family]
        got = status.get(family, set())
        assert "pass" in got and got <= {"pass", "skip"}, (
            f"{seq}: expected {family} to pass, got statuses {sorted(got)}; failures {failed}")


def test_babylon_to_euler_angles_snaps_inside_a_band_around_the_lock() -> None:
    _require("babylonjs")
    report = _report("babylonjs")
    row = _row(report, "round-trip[near-lock]", "YXZ")  # toEulerAngles' 0.4999999 threshold
    _, pitch, roll = _output(row)
    assert abs(pitch) == HALF_PI and roll == 0.0, (
        f"expected the counterexample's pitch snapped to exactly ±pi/2 and roll to 0, got {row.counterexample}")
    assert 1e-5 < (row.max_error or 0.0) < 1.3e-3, (
        f"expected the error to be bounded by the band |sin(pitch)| > 0.9999998 (cos < 6.3e-4): "
        f"errors of its width, not a wrong formula; got {row.max_error}")
    yaw = _output(_row(report, "range[exact-lock]", "YXZ"))[0]
    assert abs(yaw) > math.pi, f"expected the lock branch's yaw = 2 atan2(qy, qw) beyond ±pi, got {yaw}"
    _assert_pass(report, "YXZ", ("convention", "validity", "uniqueness"))


def test_babylon_alpha_beta_gamma_is_accurate_but_leaves_the_box_and_splits_by_signed_zeros() -> None:
    _require("babylonjs")
    report = _report("babylonjs")
    _assert_pass(report, "zxz", ("convention", "validity", "round-trip", "continuity", "precision"))
    out_of_box = _row(report, "range[haar]", "zxz")
    assert out_of_box.status == "fail" and (out_of_box.max_error or 0.0) > 1.0, (
        f"expected alpha, gamma = (sum ± difference) / 2 of two 2 atan2 terms to leave (-pi, pi], "
        f"got {out_of_box.status} {out_of_box.max_error}")
    # an inconsistent split at beta = 0: atan2(qy, qx) of signed zeros is 0 or ±pi
    a, beta, g = _output(_row(report, "lock-split[exact-lock]", "zxz"))
    assert beta == 0.0 and abs(abs(a - g) - 2 * math.pi) < 1e-9, (
        f"expected alpha and gamma 2 pi apart at beta = 0 (the same rotation, another split), got {(a, beta, g)}")


def test_playcanvas_get_euler_angles_snaps_inside_a_quarter_degree_band() -> None:
    _require("playcanvas")
    report = _report("playcanvas", declared="xyz")  # read as what its code computes
    row = _row(report, "round-trip[near-lock]", "xyz")  # getEulerAngles' 0.99999 threshold
    _, y, z = _output(row)
    assert 1e-4 < (row.max_error or 0.0) < 9e-3, (
        f"expected errors bounded by the band |sin(ey)| >= 0.99999 (cos <= 4.5e-3), got {row.max_error}")
    assert abs(y) == HALF_PI and z == 0.0, (
        f"expected the counterexample's ey snapped to exactly ±90 degrees and ez to 0, got {row.counterexample}")
    ex = _output(_row(report, "range[near-lock]", "xyz"))[0]
    assert abs(ex) > math.pi, f"expected the lock branch's ex = 2 atan2(qx, qw) beyond ±180 degrees, got {ex} rad"
    _assert_pass(report, "xyz", ("convention", "validity", "uniqueness"))


def test_playcanvas_documented_intrinsic_xyz_is_extrinsic_xyz() -> None:
    _require("playcanvas")
    report = _report("playcanvas")  # registered as documented
    causes = [(c.kind, c.convention) for c in report.root_causes]
    assert causes == [("convention", "xyz")], f"expected one root cause, convention xyz; got {causes}"
    still = {r.name for r in report.as_identified if r.status == "fail"}
    assert "round-trip[near-lock]" in still, f"read as xyz, the 0.99999 lock band must still fail; failing: {still}"
    for name in ("compose-convention[random]", "decompose-convention[haar]"):
        row = _row(report, name, "XYZ")
        assert row.status == "fail" and "implements extrinsic xyz, not intrinsic XYZ" in row.detail, (
            f"expected {name} to name extrinsic xyz for the documented 'intrinsic XYZ' (the code is q = qz qy qx), "
            f"got {row.status}: {row.detail[:200]}")


def test_cannon_to_euler_snaps_inside_a_wide_band() -> None:
    _require("cannon-es")
    report = _report("cannon-es")
    row = _row(report, "round-trip[haar]", "YZX")  # even Haar-random rotations: the 0.499 band is 3.6 degrees wide
    _, attitude, bank = _output(row)
    assert 1e-3 < (row.max_error or 0.0) < 0.13, (
        f"expected errors bounded by the band |sin(attitude)| > 0.998 (cos < 0.063), got {row.max_error}")
    assert abs(attitude) == HALF_PI and bank == 0.0, (
        f"expected the counterexample's attitude snapped to exactly ±pi/2 and bank to 0, got {row.counterexample}")
    _assert_pass(report, "YZX", ("convention", "validity", "uniqueness"))


def test_cannon_set_from_euler_is_right_in_all_six_orders() -> None:
    _require("cannon-es-compose")
    report = _report("cannon-es-compose")
    assert report.exit_code == 0, f"expected no failures, got {[(r.seq, r.name) for r in report.failed]}"
    for seq in _native.NATIVE["cannon-es-compose"].conventions:
        _assert_pass(report, seq, ("convention", "validity", "precision"))


