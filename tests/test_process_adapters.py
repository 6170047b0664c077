"""The subprocess protocol: isolation of crashes, hangs, garbage and per-row errors, and the
native adapters' mappings (each skips with a reason where its toolchain or build is missing)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import eulerlab
from eulerlab.adapters import _native
from eulerlab.properties import CheckOptions, check, load_target
from eulerlab.targets._exec import ProcessAdapter, format_numbers, parse_response

from ._runs import WAITS
from .cases import MISLABELLED, angles_with_locks

FAKE = str(Path(__file__).parent / "fake_adapter.py")


def _fake(mode: str) -> ProcessAdapter:
    return ProcessAdapter(convention="ZYX", conventions=("ZYX",), name=f"fake-{mode}", language="python",
                          argv=(sys.executable, FAKE, mode), timeout=1.0)


_TINY = np.finfo(np.float64).smallest_subnormal
_NUMBERS = {
    "random-magnitudes": np.random.default_rng(3).normal(size=(2000, 9)) * np.logspace(-300, 300, 9),
    "edges": np.array([0.0, -0.0, _TINY, -_TINY, np.finfo(np.float64).tiny, np.finfo(np.float64).max,
                       -np.finfo(np.float64).max, 0.1, 1e-5, 1e16, 1.5707963267948966, 1 / 3]),
    "integers": np.array([[1, -2, 3]], dtype=np.int64),
    "float32": np.array([0.1, 1e-30], dtype=np.float32),
}


@pytest.mark.parametrize("name", list(_NUMBERS))
def test_the_numbers_sent_read_back_as_the_same_doubles(name: str) -> None:
    values = _NUMBERS[name]
    text = format_numbers(values)
    tokens = text.split(" ")
    back = np.array([float(t) for t in tokens])
    expected = np.asarray(values, dtype=np.float64).ravel()
    assert len(tokens) == expected.size, f"expected {expected.size} space-separated numbers, got {len(tokens)}"
    same = (back == expected) & (np.signbit(back) == np.signbit(expected))
    wrong = np.flatnonzero(~same)[:5].tolist()
    assert not wrong, f"{name}: entries {wrong} read back as other doubles: {[tokens[i] for i in wrong]}"
    assert all(len(t) <= len(repr(float(x))) + 4 for t, x in zip(tokens, expected)), (
        f"{name}: expected the shortest digits, got {max(tokens, key=len)!r}")


def test_non_finite_numbers_are_sent_as_their_protocol_words() -> None:
    text = format_numbers(np.array([[np.nan, np.inf], [-np.inf, 0.5]]))
    assert text == "NaN Infinity -Infinity 0.5", f"expected 'NaN Infinity -Infinity 0.5', got {text!r}"


@pytest.mark.parametrize("mode, message", [("crash", "crashed"), pytest.param("hang", "did not answer", marks=WAITS),
                                           ("garbage", "expected 'ok"), ("raise", "refused")])
def test_misbehaviour_is_a_row_failure_and_the_rest_survives(mode: str, message: str) -> None:
    target = load_target(_fake(mode))
    angles = np.array([[0.1, 0.2, 0.3], [0.5, 0.1, 0.1], [-0.4, 0.3, 1.0]])
    res = target.compose(angles)
    assert res.errors[1] is not None and message in res.errors[1], res.errors
    assert res.errors[0] is None and res.errors[2] is None
    np.testing.assert_allclose(res.values[[0, 2]], eulerlab.compose(angles[[0, 2]], "ZYX"), atol=1e-15)
    again = target.compose(angles[[0]])  # a fresh process after a crash or a hang
    assert again.errors == [None]


def test_a_check_of_a_misbehaving_adapter_reports_and_finishes() -> None:
    report = check(_fake("raise-zero"), options=CheckOptions(sweep=400, budget=2, shrink_examples=30))
    assert report.exit_code == 1, "rows the library refuses are failures"
    [row] = [r for r in report.failed if r.name == "round-trip-angles[boundary]"]
    assert "zero refused" in row.detail and row.counterexample["input"][0] == 0.0, row.detail
    assert row.repro, "the refused row comes with its reproduction"
    # the run went on: every family was evaluated
    assert {r.family for r in report.results} == {"convention", "validity", "round-trip", "range", "uniqueness",
                                                  "continuity", "robustness", "precision"}


def test_parse_response() -> None:
    values, errors = parse_response("ok 2 1 2 NaN !boom_here", 2, 3)
    assert np.isnan(values[0, 2]) and errors == [None, "boom here"]
    for bad in ("ko 2", "ok 3 1 2 3", "ok 1 1 2 3 4"):
        with pytest.raises(RuntimeError):
            parse_response(bad, 1, 3)


#: the adapters with compose (a quaternion path's adapter has to_quaternion instead: tests/test_js_libraries.py)
NATIVE_CASES = [(name, seq) for name, a in _native.NATIVE.items() if "compose" in a.ops for seq in a.conventions]


@pytest.mark.parametrize("name, seq", NATIVE_CASES, ids=[f"{n}-{s}" for n, s in NATIVE_CASES])
def test_native_compose_matches_the_reference(name: str, seq: str) -> None:
    state = _native.status(name)
    if state != "available":
        pytest.skip(f"{name}: {state}")
    target = load_target(name, seq=seq)
    a = np.random.default_rng(0).uniform(-1.4, 1.4, (20, 3))
    res = target.compose(a)
    assert not any(res.errors), res.errors[:2]
    tol = 1e-6 if name == "gl-matrix" else 1e-12  # gl-matrix stores Float32Array by default
    computes = MISLABELLED.get((name, seq), seq)  # a documented convention the library does not compute
    err = float(np.max(np.abs(res.values - eulerlab.compose(a, computes))))
    assert err < tol, f"{name} compose differs from eulerlab.compose(a, {computes!r}) by {err:.3g}"


#: the adapters of a library's quaternion path (from_quaternion and to_quaternion, no compose)
QUATERNION_CASES = [(name, seq) for name, a in _native.NATIVE.items() if "to_quaternion" in a.ops
                    for seq in a.conventions]


@pytest.mark.parametrize("name, seq", QUATERNION_CASES, ids=[f"{n}-{s}" for n, s in QUATERNION_CASES])
def test_native_to_quaternion_matches_the_reference(name: str, seq: str) -> None:
    state = _native.status(name)
    if state != "available":
        pytest.skip(f"{name}: {state}")
    a = angles_with_locks(seq)
    res = load_target(name, seq=seq).call("to_quaternion", a)
    assert not any(res.errors), f"{name} {seq}: expected no row errors, got {res.errors[:2]}"
    computes = MISLABELLED.get((name, seq), seq)
    ref = eulerlab.compose_quaternion(a, computes)  # (x, y, z, w), the layout of every such adapter
    # either sign, row by row (one sign for the whole quaternion)
    err = float(np.max(np.minimum(np.abs(res.values - ref).max(axis=1), np.abs(res.values + ref).max(axis=1))))
    assert err < 1e-12, f"{name} to_quaternion differs from compose_quaternion(a, {computes!r}) by {err:.3g}"


@pytest.mark.parametrize("name, seq, normalises", [
    ("three-quaternion", "ZYX", False),
    ("glam-quaternion", "ZYX", False),
    ("nalgebra-quaternion", "xyz", True),  # UnitQuaternion::from_quaternion normalises
    ("eigen-quaternion", "ZYX", False),
    pytest.param("cannon-es-quaternion", "YZX", False, marks=pytest.mark.slow),
    pytest.param("cgmath-quaternion", "XYZ", False, marks=pytest.mark.slow),
    pytest.param("joml-quaternion", "ZYX", False, marks=pytest.mark.slow),
])
def test_a_quaternion_path_normalises_as_the_libraries_page_says(name: str, seq: str, normalises: bool) -> None:
    """docs/LIBRARIES.md: most quaternion -> Euler functions assume a unit quaternion (their matrix
    paths are handed one), so a scaled quaternion silently gives another rotation; nalgebra's
    UnitQuaternion normalises on the way in."""
    state = _native.status(name)
    if state != "available":
        pytest.skip(f"{name}: {state}")
    report = check(name, seqs=[seq], options=CheckOptions(sweep=2000, budget=1.0, shrink_examples=20))
    row = next(r for r in report.results if r.name == "quaternion-norm[scaled]")
    if normalises:
        assert row.status == "pass", f"{name}: expected quaternion-norm[scaled] to pass, got {row.status}: {row.detail}"
    else:
        assert row.status == "fail" and row.severity == "wrong", (
            f"{name}: expected quaternion-norm[scaled] wrong, got {row.status} ({row.severity}): {row.detail}")


def test_glm_s_quaternion_path_is_wrong_at_the_lock_where_its_matrix_path_is_right() -> None:
    """docs/LIBRARIES.md: glm::eulerAngles of R_y(pi/2) (xyz's lock, w**2 - y**2 = -2.2e-16 in
    doubles) reads roll as atan2(+0, -2.2e-16) = pi: another rotation; extractEulerAngleZYX of the
    same rotation's matrix (ZYX = xyz reversed) gives it back to the last bits."""
    for name in ("glm-quaternion", "glm"):
        state = _native.status(name)
        if state != "available":
            pytest.skip(f"{name}: {state}")
    q = np.array([[0.0, 0.7071067811865476, 0.0, 0.7071067811865475]])  # (x, y, z, w)
    rot = eulerlab.quaternion_to_matrix(q)
    via_q = load_target("glm-quaternion", seq="xyz").call("from_quaternion", q).values
    err_q = float(np.max(np.abs(eulerlab.compose(via_q, "xyz") - rot)))
    via_m = load_target("glm", seq="ZYX").call("decompose", rot).values
    err_m = float(np.max(np.abs(eulerlab.compose(via_m, "ZYX") - rot)))
    assert err_q > 1 and err_m < 1e-15, (f"expected glm's quaternion path off by about 2 and its matrix path "
                                         f"exact; got {err_q:.3g} ({via_q}) and {err_m:.3g} ({via_m})")


def test_matrix_markdown_links_each_failure() -> None:
    from eulerlab.conformance._matrix import run_matrix

    # the Markdown is built from the reports the same way however many processes ran the cells
    # (tests/test_matrix_parallel.py compares the two), so one process, without a pool's start-ups;
    # a small sweep finds pyglm's round-trip failure as surely as a large one (a third of its near-lock
    # inputs fail: about 60 of the 200 samples a scalar adapter gets at the least)
    m = run_matrix(["eulerlab", "pyglm"], options=CheckOptions(sweep=300, budget=0.3, shrink_examples=5), workers=1)
    md = m.to_markdown()
    assert "| eulerlab | 24 |" in md and "FAIL" not in md.split("| eulerlab |")[1].split("\n")[0]
    pyglm_row = md.split("| pyglm |")[1].split("\n")[0]
    assert "[**FAIL**" in pyglm_row and "(#pyglm-round-trip)" in pyglm_row, pyglm_row
    assert '<a id="pyglm-round-trip"></a>' in md and "reproduce:" in md


def test_adapters_cli(capsys: pytest.CaptureFixture[str]) -> None:
    from eulerlab.cli import main

    assert main(["adapters", "list"]) == 0
    out = capsys.readouterr().out
    for name in ("scipy", "three", "glam", "eigen", "joml"):
        assert name in out
    assert main(["adapters", "build", "no-such-adapter"]) == 2
    assert "unknown native adapter" in capsys.readouterr().err
