"""Quaternion targets (issue 24): an implementation may offer from_quaternion / to_quaternion with a
quaternion_layout, beside or instead of compose / decompose; the catalogue's quaternion group checks
them, each property able to fail (a target made to break it here), and layout and handedness are
named as root causes. The corpus members with quaternion bugs are in tests/corpus/ (bug_q_*)."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

import eulerlab
from eulerlab.properties import (
    QUATERNION_FIXED,
    QUATERNION_PROPERTIES,
    CheckOptions,
    CheckReport,
    QuaternionReading,
    TargetError,
    check,
    load_target,
    relabel_quaternions,
    replay,
)

from ._reports import CORPUS, corpus_report

#: in-process checks of the small targets below: every sample runs in this process
QUICK = CheckOptions(sweep=1500, budget=1.0, shrink_examples=40)
QUATERNION_ROWS = {p.name for p in QUATERNION_PROPERTIES} | {p.name for p in QUATERNION_FIXED}
#: the command-line checks of other processes' targets: 2,000 samples a case (not a batched target's
#: 20,000: a Python program parses every row) find what these tests look for
SAMPLES = ("--samples", "2000")


def _wxyz(q: np.ndarray) -> np.ndarray:
    """(x, y, z, w) -> (w, x, y, z) on the last axis."""
    return np.asarray(q, dtype=float)[..., [3, 0, 1, 2]]


def _target(layout: str = "wxyz", *, seq: str = "ZYX", from_q: Callable[..., Any] | None = None,
            to_q: Callable[..., Any] | None = None, **extra: Any) -> SimpleNamespace:
    """A batched quaternion target on eulerlab's own conversions (right unless ``from_q`` / ``to_q``
    replace them), in ``layout``."""
    first = layout == "wxyz"

    def from_quaternion(q: np.ndarray) -> np.ndarray:
        return eulerlab.decompose_quaternion(q, seq, scalar_first=first)

    def to_quaternion(a: np.ndarray) -> np.ndarray:
        return eulerlab.compose_quaternion(a, seq, scalar_first=first)

    return SimpleNamespace(convention=seq, quaternion_layout=layout, batched=True,
                           from_quaternion=from_q or from_quaternion, to_quaternion=to_q or to_quaternion, **extra)


def _failed(report: CheckReport) -> dict[str, str]:
    return {r.name.split("[")[0]: r.detail for r in report.failed}


@pytest.mark.parametrize("layout", ["wxyz", "xyzw"])
@pytest.mark.parametrize("seq", ["ZYX", "zxz", "XY"])
def test_a_right_quaternion_only_target_passes_every_quaternion_property(layout: str, seq: str) -> None:
    report = check(_target(layout, seq=seq), options=QUICK)
    names = {r.name.split("[")[0] for r in report.results}
    conv = eulerlab.convention(seq)
    expected = {p.name for p in QUATERNION_PROPERTIES if any(p.case_table()[c].applies_to(conv) for c in p.cases)} | \
        {p.name for p in QUATERNION_FIXED}
    assert names == expected, f"expected the quaternion group only, got {sorted(names ^ expected)} apart"
    bad = [(r.name, r.detail[:150]) for r in report.failed]
    assert report.exit_code == 0 and not bad, f"{seq} in {layout}: eulerlab's own conversions should pass, got {bad}"


def test_a_target_with_both_pairs_runs_both_groups() -> None:
    both = _target(compose=lambda a: eulerlab.compose(a, "ZYX"), decompose=lambda m: eulerlab.decompose(m, "ZYX"))
    names = {r.name.split("[")[0] for r in check(both, options=QUICK).results}
    assert QUATERNION_ROWS <= names and {"round-trip", "compose-convention", "continuity"} <= names, sorted(names)


def test_a_matrix_only_target_has_no_quaternion_rows() -> None:
    names = {r.name.split("[")[0] for r in check("eulerlab", ["ZYX"], options=QUICK).results}
    assert not names & QUATERNION_ROWS, f"a matrix-only target gained {sorted(names & QUATERNION_ROWS)}"


def test_the_worker_calls_a_file_s_quaternion_functions() -> None:
    with load_target(str(CORPUS / "correct_quaternion_zyx.py")) as target:
        assert target.isolated and target.quaternion_layout == "wxyz" and not target.offers_matrices
        q = eulerlab.compose_quaternion([[0.3, -0.2, 1.1]], "ZYX")  # (x, y, z, w): reordered for the target
        got = target.from_quaternion(q)
        assert np.allclose(got.values, [[0.3, -0.2, 1.1]]) and got.errors == [None], got
        back = target.to_quaternion(np.array([[0.3, -0.2, 1.1]]))
        assert np.allclose(back.values, q) or np.allclose(back.values, -q), f"expected ±{q}, got {back.values}"


@pytest.mark.parametrize("layout, expected", [
    (None, "quaternion_layout = None; expected one of 'wxyz', 'xyzw'"),
    ("wxzy", "quaternion_layout = 'wxzy'; expected one of 'wxyz', 'xyzw'"),
], ids=["missing", "misspelt"])
def test_a_quaternion_function_needs_a_layout(layout: str | None, expected: str) -> None:
    target = _target()
    target.quaternion_layout = layout
    with pytest.raises(TargetError, match=re.escape(expected)):
        load_target(target)


def _sign_blind(q: np.ndarray) -> np.ndarray:
    """Makes w >= 0 by flipping w alone (the vector part not negated): another rotation for w < 0."""
    q = np.array(q, dtype=float)
    q[:, 0] = np.abs(q[:, 0])
    return eulerlab.decompose_quaternion(q, "ZYX", scalar_first=True)


def _refusing(q: np.ndarray) -> np.ndarray:
    """Refuses every quaternion that is not unit to 1e-12 (a policy the report states)."""
    q = np.asarray(q, dtype=float)
    if np.any(np.abs(np.linalg.norm(q, axis=1) - 1) > 1e-12):
        raise ValueError("not a unit quaternion")
    return eulerlab.decompose_quaternion(q, "ZYX", scalar_first=True)


def _in_place(q: np.ndarray) -> np.ndarray:
    q /= np.linalg.norm(q, axis=-1, keepdims=True)  # the caller's array, normalised
    return eulerlab.decompose_quaternion(q, "ZYX", scalar_first=True)


# (id, the target's replacements, the property that must fail, the other properties allowed to fail)
BREAKERS: list[tuple[str, dict[str, Any], str, set[str]]] = [
    ("sign-blind", {"from_q": _sign_blind}, "quaternion-sign",
     {"quaternion-convention", "quaternion-round-trip", "quaternion-norm", "to-quaternion-round-trip",
      "quaternion-round-trip-angles", "quaternion-range"}),
    ("twice-as-long", {"to_q": lambda a: 2 * eulerlab.compose_quaternion(a, "ZYX", scalar_first=True)},
     "to-quaternion-unit", {"to-quaternion-round-trip"}),
    ("to-quaternion-of-xyz", {"to_q": lambda a: eulerlab.compose_quaternion(a, "XYZ", scalar_first=True)},
     "to-quaternion-convention", {"quaternion-round-trip-angles", "to-quaternion-round-trip"}),
    ("to-quaternion-in-float32", {"to_q": lambda a: eulerlab.compose_quaternion(
        np.asarray(a, dtype=np.float32), "ZYX", scalar_first=True).astype(float)},
     "to-quaternion-precision", {"to-quaternion-unit"}),
    ("normalises-in-place", {"from_q": _in_place}, "quaternion-no-mutation", set()),
]


@pytest.mark.parametrize("replace, prop, allowed", [b[1:] for b in BREAKERS], ids=[b[0] for b in BREAKERS])
def test_each_quaternion_property_can_fail(replace: dict[str, Any], prop: str, allowed: set[str]) -> None:
    failed = _failed(check(_target(**replace), options=QUICK))
    assert prop in failed, f"expected {prop} to fail, got failures in {sorted(failed)}"
    assert set(failed) <= allowed | {prop}, f"expected only {sorted(allowed | {prop})} to fail, got {sorted(failed)}"


def test_refusing_a_quaternion_that_is_not_unit_is_a_stated_policy() -> None:
    report = check(_target(from_q=_refusing), options=QUICK)
    rows = {r.name: r for r in report.results if r.name.startswith("quaternion-norm[")}
    assert rows and all(r.status == "pass" for r in rows.values()), {n: r.detail for n, r in rows.items()}
    assert "policy: refuses them" in rows["quaternion-norm[scaled]"].detail, rows["quaternion-norm[scaled]"].detail
    right = check(_target(), options=QUICK)
    detail = next(r.detail for r in right.results if r.name == "quaternion-norm[drifted]")
    assert detail.startswith("policy: normalises them (norms 0.9999998"), detail


@pytest.mark.parametrize("name, kind, label", [
    ("bug_q_layout", "layout", "(x, y, z, w)"),
    ("bug_q_jpl", "handedness", "(w, x, y, z), JPL"),
    ("bug_q_extrinsic", "convention", "(w, x, y, z), as xyz"),
], ids=["layout", "handedness", "convention"])
def test_the_misreading_is_named_and_the_rerun_passes(name: str, kind: str, label: str) -> None:
    report = corpus_report(name)
    [cause] = report.root_causes
    assert (cause.kind, cause.reading, cause.direction) == (kind, label, "both"), cause
    assert {"convention", "round-trip"} <= set(cause.families), cause.families
    assert report.as_identified and not [r.name for r in report.as_identified if r.status == "fail"], \
        "read as identified the member is right"


def test_a_misreading_s_target_is_public_and_reads_right() -> None:
    with load_target(str(CORPUS / "bug_q_layout.py")) as target:
        read = relabel_quaternions(target, QuaternionReading(layout="xyzw"))
        q = eulerlab.compose_quaternion([[0.3, -0.2, 1.1]], "ZYX")
        assert np.allclose(read.from_quaternion(q).values, [[0.3, -0.2, 1.1]])
        assert not np.allclose(target.from_quaternion(q).values, [[0.3, -0.2, 1.1]])


def test_a_quaternion_reproduction_takes_the_target_s_layout() -> None:
    report = corpus_report("bug_q_atan2_at_lock")
    row = next(r for r in report.failed if r.name == "quaternion-round-trip[exact-lock]")
    cx = row.counterexample or {}
    assert row.detail.endswith("; quaternions as (w, x, y, z)"), row.detail
    with load_target(str(CORPUS / "bug_q_atan2_at_lock.py")) as target:
        given = np.asarray(cx["input"])  # as the function was given it: (w, x, y, z)
        w, x, y, z = given
        pitch = float(np.arcsin(np.clip(2 * (w * y - x * z), -1, 1)))
        assert abs(abs(pitch) - np.pi / 2) < 1e-6, f"an exact-lock counterexample in (w, x, y, z), got {given}"
        with pytest.raises(AssertionError, match=re.escape(f"{row.name} [ZYX] (wrong)")):
            replay(target, row.name, given)
        with pytest.raises(AssertionError):  # the line the report prints, run as it is
            exec(row.repro or "", {})


def test_quaternion_cases_hold_what_their_names_say() -> None:
    from eulerlab.conventions import convention
    from eulerlab.properties._cases import QUATERNION_CASES

    conv, rng = convention("ZYX"), np.random.default_rng(3)

    def built(name: str) -> np.ndarray:
        case = QUATERNION_CASES[name]
        return case.build(conv, case.sample(conv, rng, 500))

    drift = np.abs(np.linalg.norm(built("drifted"), axis=1) - 1)
    assert 1e-11 < drift.min() and drift.max() < 3e-7, (drift.min(), drift.max())
    f32 = built("float32")
    assert np.array_equal(f32, f32.astype(np.float32)), "float32 quaternions hold float32 values"
    lock = eulerlab.decompose_quaternion(built("exact-lock"), "ZYX")[:, 1]
    assert np.allclose(np.abs(lock), np.pi / 2, atol=1e-7), "exact-lock quaternions are at the lock"
    scale = np.linalg.norm(built("scaled"), axis=1)
    assert scale.min() < 1e-2 and scale.max() > 1e2, (scale.min(), scale.max())


def test_corpus_quaternion_members_are_files() -> None:
    members = sorted(p.stem for p in Path(CORPUS).glob("bug_q_*.py"))
    assert len(members) >= 6, members


# -- lib: ---------------------------------------------------------------------------------------------

#: ZYX quaternion functions in C, (w, x, y, z): from_quaternion normalises (NaN for the zero or a
#: non-finite quaternion) and decomposes the matrix of q / |q| threshold-free (as
#: tests/corpus/correct_zyx_scalar.py); to_quaternion multiplies the half-angle quaternions;
#: textbook_from is the three textbook formulas, clamped, with no lock branch (kornia's)
QUATERNION_C = r"""
#include <math.h>
void from_quaternion(const double *q, double *a) {
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(n > 0) || !isfinite(n)) { a[0] = a[1] = a[2] = NAN; return; }
    double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    double r00 = 1 - 2 * (y * y + z * z), r01 = 2 * (x * y - w * z), r02 = 2 * (x * z + w * y);
    double r10 = 2 * (x * y + w * z), r11 = 1 - 2 * (x * x + z * z), r12 = 2 * (y * z - w * x);
    double r20 = 2 * (x * z - w * y), r21 = 2 * (y * z + w * x), r22 = 1 - 2 * (x * x + y * y);
    double h = sqrt(0.5 * (r00 * r00 + r10 * r10 + r21 * r21 + r22 * r22));
    a[1] = atan2(-r20, h);
    double c = r22, s = r21;
    if (c == 0 && s == 0) c = 1;
    double m = fmax(fabs(c), fabs(s)); c /= m; s /= m;
    a[2] = atan2(s, c);
    if (-r20 >= 0) { double yy = r12 - r01, xx = r11 + r02; a[0] = atan2(yy * c + xx * s, xx * c - yy * s); }
    else { double yy = -(r12 + r01), xx = r11 - r02; a[0] = atan2(yy * c - xx * s, xx * c + yy * s); }
}
void to_quaternion(const double *a, double *q) {
    double c1 = cos(a[0] / 2), s1 = sin(a[0] / 2), c2 = cos(a[1] / 2), s2 = sin(a[1] / 2);
    double c3 = cos(a[2] / 2), s3 = sin(a[2] / 2);
    q[0] = c1 * c2 * c3 + s1 * s2 * s3; q[1] = c1 * c2 * s3 - s1 * s2 * c3;
    q[2] = c1 * s2 * c3 + s1 * c2 * s3; q[3] = s1 * c2 * c3 - c1 * s2 * s3;
}
void textbook_from(const double *q, double *a) {
    double w = q[0], x = q[1], y = q[2], z = q[3], s = 2 * (w * y - x * z);
    a[0] = atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
    a[1] = asin(s > 1 ? 1 : s < -1 ? -1 : s);
    a[2] = atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
}
"""


@pytest.fixture(scope="module")
def quaternion_library(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from ._runs import build_library

    return build_library(tmp_path_factory.mktemp("qlib"), "q", QUATERNION_C)


def test_a_quaternion_library_is_checked_end_to_end(quaternion_library: Path, tmp_path: Path) -> None:
    from ._runs import check_report

    code, printed, data = check_report(f"lib:{quaternion_library}", tmp_path, "--seq", "ZYX",
                                       "--quaternion-layout", "wxyz", *SAMPLES, timeout=None)
    assert data is not None and code == 0, f"the careful C functions should pass (exit {code}):\n{printed[-2000:]}"
    names = {p["name"].split("[")[0] for p in data["properties"]}
    assert names == QUATERNION_ROWS, f"expected the quaternion group only, got {sorted(names ^ QUATERNION_ROWS)}"


@pytest.mark.parametrize("options, kind", [
    (["--from-quaternion", "textbook_from", "--to-quaternion", "to_quaternion", "--quaternion-layout", "wxyz"],
     None),
    (["--quaternion-layout", "xyzw"], "layout"),
], ids=["textbook-formulas", "declared-w-last"])
def test_a_quaternion_library_s_bugs_are_found(quaternion_library: Path, tmp_path: Path, options: list[str],
                                               kind: str | None) -> None:
    from ._runs import check_report

    code, printed, data = check_report(f"lib:{quaternion_library}", tmp_path, "--seq", "ZYX", *options, *SAMPLES,
                                       timeout=None)
    assert data is not None and code == 1, f"expected exit 1, got {code}:\n{printed[-2000:]}"
    failed = {p["name"] for p in data["properties"] if p["status"] == "fail"}
    assert "quaternion-round-trip[exact-lock]" in failed, sorted(failed)
    assert [c["kind"] for c in data["root_causes"]] == ([kind] if kind else []), data["root_causes"]
    if kind:
        assert data["root_causes"][0]["detail"].endswith("declare --quaternion-layout wxyz"), data["root_causes"][0]
    else:  # the reproduction loads the library with the symbols it was checked with
        repro = next(p["repro"] for p in data["properties"] if p["name"] == "quaternion-round-trip[exact-lock]")
        assert "from_quaternion='textbook_from'" in repro and "quaternion_layout='wxyz'" in repro, repro


@pytest.mark.parametrize("options, expected", [
    (["--from-quaternion", "from_quaternion"], "needs the order of its components: pass --quaternion-layout"),
    (["--quaternion-layout", "wxyz", "--to-quaternion", "nowhere"], "has no symbol 'nowhere' (--to-quaternion)"),
], ids=["no-layout", "missing-symbol"])
def test_a_quaternion_library_s_usage_errors_are_one_line(quaternion_library: Path, tmp_path: Path,
                                                          options: list[str], expected: str,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    from ._runs import check_report

    code, _, data = check_report(f"lib:{quaternion_library}", tmp_path, "--seq", "ZYX", *options)
    said = capsys.readouterr().err
    assert code == 2 and data is None and expected in said and said.count("\n") == 1, \
        f"exit {code}, expected one line with {expected!r}, got:\n{said}"


def test_quaternion_options_are_for_a_library_only(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ._runs import check_report

    code, _, _ = check_report(str(CORPUS / "correct_quaternion_zyx.py"), tmp_path, "--quaternion-layout", "wxyz")
    said = capsys.readouterr().err
    assert code == 2 and "name a shared library's functions" in said, said


# -- exec: (protocol version 2) --------------------------------------------------------------------------

PROGRAM = Path(__file__).parent / "quaternion_program.py"


@pytest.mark.parametrize("reads, cause", [("xyzw", None), ("wxyz", "layout")], ids=["as-declared", "reads-w-first"])
def test_a_quaternion_program_is_checked_end_to_end(tmp_path: Path, reads: str, cause: str | None) -> None:
    import sys

    from ._runs import check_report

    code, printed, data = check_report(f"exec:{sys.executable} {PROGRAM} {reads}", tmp_path, *SAMPLES, timeout=None)
    assert data is not None, printed[-2000:]
    assert code == (1 if cause else 0), f"exit {code}:\n{printed[-2000:]}"
    names = {p["name"].split("[")[0] for p in data["properties"]}
    assert names == QUATERNION_ROWS, f"expected the quaternion group only, got {sorted(names ^ QUATERNION_ROWS)}"
    assert [c["kind"] for c in data["root_causes"]] == ([cause] if cause else []), data["root_causes"]
    if cause:
        assert data["root_causes"][0]["detail"].endswith("declare quaternion_layout=wxyz in its hello"), \
            data["root_causes"][0]


@pytest.mark.parametrize("hello, expected", [
    ("hello eulerlab-protocol 1 conventions=ZYX ops=from_quaternion quaternion_layout=wxyz",
     "unexpected field 'quaternion_layout=wxyz'"),
    ("hello eulerlab-protocol 1 conventions=ZYX ops=from_quaternion",
     "expected some of compose,decompose (protocol version 1)"),
    ("hello eulerlab-protocol 2 conventions=ZYX ops=from_quaternion", "with quaternion_layout=None; expected"),
    ("hello eulerlab-protocol 2 conventions=ZYX ops=compose quaternion_layout=wxyz",
     "quaternion_layout=wxyz without from_quaternion or to_quaternion"),
    ("hello eulerlab-protocol 3 conventions=ZYX", "speaks protocol version '3'"),
], ids=["layout-in-version-1", "quaternion-op-in-version-1", "no-layout", "layout-without-op", "version-3"])
def test_a_bad_quaternion_hello_is_a_usage_error(tmp_path: Path, hello: str, expected: str) -> None:
    import sys

    from eulerlab.targets import executable

    program = tmp_path / "hello.py"
    program.write_text(f"import sys\nprint({hello!r}, flush=True)\nsys.stdin.read()\n")
    with pytest.raises(TargetError, match=re.escape(expected)):
        executable(f"{sys.executable} {program}", None, timeout=2.0)
