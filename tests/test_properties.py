"""The property suites against the corpus: every buggy implementation is caught in its family,
every correct one passes everything."""

from __future__ import annotations

import importlib
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import eulerlab
from eulerlab.cli import main
from eulerlab.properties import SEVERITIES, WORST_FIRST, CheckOptions, CheckReport, PropertyResult, check, load_target
from eulerlab.targets import Target
from eulerlab.targets._load import TargetError

from ._reports import CORPUS, CORPUS_OPTIONS, corpus_report

BUGS = sorted(p.stem for p in CORPUS.glob("bug_*.py"))
CORRECT = sorted(p.stem for p in CORPUS.glob("correct_*.py"))
#: the checks of targets that are not corpus members (or not as they are): the corpus's options
FAST = CheckOptions(sweep=4000, budget=3.0, shrink_examples=CORPUS_OPTIONS.shrink_examples)


def test_the_corpus_is_big_enough() -> None:
    assert len(BUGS) >= 12, f"the corpus has {len(BUGS)} buggy implementations, expected at least 12"
    kinds = {importlib.import_module(f"tests.corpus.{b}").convention for b in BUGS}
    assert any(k.upper()[0] == k.upper()[2] for k in kinds if len(k) == 3), "no proper Euler member"
    assert any(len(set(k.upper())) == 3 for k in kinds), "no Tait–Bryan member"


@pytest.mark.parametrize("name", BUGS)
def test_bug_is_caught_in_its_family(name: str) -> None:
    module = importlib.import_module(f"tests.corpus.{name}")
    report = corpus_report(name)
    families = report.failed_families()
    assert report.exit_code == 1, f"{name}: no property failed, expected a {module.EXPECTED_FAMILY} failure"
    assert module.EXPECTED_FAMILY in families, (
        f"{name}: failed in {sorted(families)}, but should fail in {module.EXPECTED_FAMILY!r}")
    for r in report.failed + [x for x in report.as_identified if x.status == "fail"]:
        if r.confirmation == "not reproduced":  # a non-deterministic target: both runs are shown instead
            assert r.not_reproduced and len(r.not_reproduced["runs"]) == 2, f"{name}: {r.name}: {r.not_reproduced}"
            continue
        assert r.counterexample is not None and r.repro, f"{name}: {r.name} has no counterexample/repro"
        worst, own = r.max_error, r.counterexample["error"]
        assert worst is not None and not worst < own, (
            f"{name}: {r.name} [{r.seq}] says its worst error is {worst}, below its own counterexample's {own}")
        assert r.severity in SEVERITIES, f"{name}: {r.name} has severity {r.severity!r}"


@pytest.mark.parametrize("name", CORRECT)
def test_correct_implementation_passes_everything(name: str) -> None:
    report = corpus_report(name)
    bad = [(r.name, r.detail[:160]) for r in report.failed]
    assert report.exit_code == 0 and not bad, f"{name} should pass every property, but failed {bad}"


@pytest.mark.parametrize("seq", ["ZYX", "xzx", "XZ", "y"])
def test_eulerlab_itself_passes(seq: str) -> None:
    report = check("eulerlab", seqs=[seq], options=FAST)
    bad = [(r.name, r.detail[:160]) for r in report.failed]
    assert not bad, f"eulerlab failed {bad} [seq={seq!r}]"


def test_scipy_is_flagged_only_for_precision_near_the_lock() -> None:
    report = check("scipy", seqs=["ZYX", "zxz"], options=FAST)
    failed = {(r.family, r.name) for r in report.failed}
    assert failed, "scipy loses up to 2e-7 inside its 1e-7 band: precision should fail"
    assert {f for f, _ in failed} == {"precision"}, f"scipy failed {sorted(failed)}; expected precision only"
    assert all("near-lock" in n for _, n in failed), f"precision failures away from the lock: {failed}"


def test_wrong_convention_is_named() -> None:
    report = corpus_report("bug_declared_wrong")
    [conv] = [r for r in report.failed if r.name.startswith("compose-convention")]
    assert "implements intrinsic XYZ, not extrinsic xyz" in conv.detail, conv.detail


@pytest.mark.parametrize("name, fragment", [("bug_degrees_compose", "in degrees"),
                                             ("bug_transposed", "transposed")])
def test_convention_search_names_units_and_transposes(name: str, fragment: str) -> None:
    report = corpus_report(name)
    details = " ".join(r.detail for r in report.failed if r.family == "convention")
    assert fragment in details, details


def test_counterexample_is_minimal_and_reproducible() -> None:
    report = corpus_report("bug_notes_formula")
    [r] = [r for r in report.failed if r.name == "round-trip[exact-lock]"]
    x = np.array([[float.fromhex(v) for v in row] for row in r.counterexample["input_hex"]])
    assert np.array_equal(x, np.array(r.counterexample["input"])), "hex and decimal inputs disagree"
    assert x[2, 0] == 1.0, f"the shrunk exact-lock example should be at theta = -pi/2, got {x.tolist()}"
    namespace: dict[str, object] = {}
    with pytest.raises(AssertionError, match=re.escape(f"{r.name} [{r.seq}] (wrong)")):
        exec(r.repro.replace("print(", "result = ("), namespace)  # the snippet runs as printed, and fails
    assert np.allclose(np.asarray(namespace["result"]), r.counterexample["output"], equal_nan=True)


def test_no_shrinking_reports_the_sweeps_worst_sample() -> None:
    """shrink_examples=0 turns shrinking off (it used to crash the check at the first failure: Hypothesis
    refuses max_examples=0); each failure's counterexample is then a sample of the sweep."""
    report = check(str(CORPUS / "bug_notes_formula.py"), options=CheckOptions(sweep=500, budget=1.0,
                                                                                shrink_examples=0))
    failed = [r for r in report.failed if r.counterexample is not None]
    assert failed, "bug_notes_formula should still fail, with counterexamples"
    for r in failed:
        error = r.counterexample["error"]
        assert error is None or error <= r.max_error, \
            f"{r.name}: the counterexample's error {error} is above the worst, {r.max_error}"


def test_scalar_and_batched_targets_and_skips() -> None:
    compose_only = load_target(str(CORPUS / "bug_degrees_compose.py"))
    assert compose_only.decompose_fn is None and compose_only.batched
    report = check(compose_only, options=FAST)
    skipped = {r.name.split("[")[0] for r in report.results if r.status == "skip"}
    assert {"round-trip", "range", "precision"} <= skipped, f"decompose properties should skip: {skipped}"


@pytest.mark.parametrize("spec, fragment", [("no_such_module_xyz", "unknown target"),
                                             ("tests/corpus/missing.py", "no such file"),
                                             ("math", "none of compose")],
                         ids=["unknown", "missing-file", "not-an-implementation"])
def test_bad_targets_are_usage_errors(spec: str, fragment: str) -> None:
    with pytest.raises(TargetError, match=fragment):
        load_target(spec)


def test_cli_exit_codes_and_outputs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_json, out_md = tmp_path / "r.json", tmp_path / "r.md"
    bug = str(CORPUS / "bug_no_lock_branch.py")
    assert main(["check", bug, "--budget", "2", "--json", str(out_json), "--markdown", str(out_md)]) == 1
    data = json.loads(out_json.read_text())
    assert data["target"] == bug and data["seq"] == "ZYX"
    row = next(p for p in data["properties"] if p["status"] == "fail")
    assert set(row) >= {"name", "family", "seq", "status", "max_error", "counterexample", "detail"}
    assert "| round-trip |" in out_md.read_text()
    assert main(["check", str(CORPUS / "correct_zyx_scalar.py"), "--budget", "1"]) == 0  # the corpus's quick budget
    assert main(["check", "no_such_module_xyz"]) == 2
    assert main(["check", "scipy", "--seq", "XXY"]) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.out + captured.err
    assert "counterexample" in captured.out and "reproduce" in captured.out
    assert "no_such_module_xyz" in captured.err and "XXY" in captured.err, captured.err


def test_max_error_is_json_safe() -> None:
    report = corpus_report("bug_asin_unclamped")
    data = json.loads(json.dumps(report.to_json(), allow_nan=False))  # strict JSON, or this raises
    assert any(p["max_error"] is None and p.get("max_error_nonfinite") == "inf" for p in data["properties"]), \
        "NaN outputs should report max_error null with max_error_nonfinite 'inf'"


def test_seq_override_reaches_multi_convention_adapters() -> None:
    t = load_target("eulerlab", seq="zxz")
    got = np.asarray(t.compose_fn(np.array([[0.0, np.pi, 0.0]])))
    np.testing.assert_allclose(got[0], np.diag([1.0, -1.0, -1.0]), atol=1e-15)  # Rx(pi), not Ry(pi)
    with pytest.raises(TargetError, match="does not offer"):
        load_target("scipy", seq="XZ")


# --- severity ---------------------------------------------------------------------------------------

# bug -> (the families looked at, the one severity all their failures must have)
SEVERITY_OF = {
    "bug_float32_inside": (None, "imprecise"),  # None: every failing row
    "bug_first_angle_range": (("range",), "non-canonical"),
    "bug_proper_negative_middle": (("range", "uniqueness"), "non-canonical"),
    "bug_random_split": (("uniqueness",), "non-canonical"),
    "bug_accepts_reflection": (None, "fragile"),
    "bug_copy_false": (("robustness",), "fragile"),
    "bug_mutates_input": (("robustness",), "fragile"),
    "bug_nan_to_zero": (("robustness",), "fragile"),
    "bug_acos_sign": (("round-trip",), "wrong"),
    "bug_no_lock_branch": (("round-trip",), "wrong"),
}


@pytest.mark.parametrize("name", SEVERITY_OF, ids=[n.removeprefix("bug_") for n in SEVERITY_OF])
def test_severity_says_what_kind_of_wrong(name: str) -> None:
    families, kind = SEVERITY_OF[name]
    report = corpus_report(name)
    rows = [r for r in report.failed if families is None or r.family in families]
    assert rows, f"{name}: no failures in {families}"
    got = {(r.name, r.severity) for r in rows if r.severity != kind}
    assert not got, f"{name}: expected every failure in {families or 'any family'} to be {kind!r}, got {sorted(got)}"
    assert all(p["severity"] in SEVERITIES for p in report.to_json()["properties"] if p["status"] == "fail")


def test_verdict_counts_failures_per_kind(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bug = str(CORPUS / "bug_acos_sign.py")
    report_path = tmp_path / "report.json"
    assert main(["check", bug, "--budget", "1", "--json", str(report_path)]) == 1
    out = " ".join(capsys.readouterr().out.split())
    # the same run's report (a scalar target's sample count follows the machine's load); no root cause here,
    # so each failure counts as its own severity; a check (a table row) is a property over its cases, and
    # takes the worst kind among them
    rows = json.loads(report_path.read_text())["properties"]
    kinds: dict[str, set[str]] = {}
    for r in rows:
        if r["status"] == "fail":
            kinds.setdefault(r["name"].split("[")[0], set()).add(r["severity"])
    worst = [next(k for k in WORST_FIRST if k in found) for found in kinds.values()]
    counts = {k: worst.count(k) for k in SEVERITIES}
    assert counts["wrong"] and counts["fragile"], f"acos-sign fails wrong and fragile: {counts}"
    expected = "FAIL: " + ", ".join(f"{n} {k}" for k, n in counts.items() if n)
    assert expected in out, f"expected the verdict {expected!r} in the output:\n{out[-600:]}"


FAIL_ON = {
    "float32-any": ("bug_float32_inside", None, 1),
    "float32-wrong": ("bug_float32_inside", "wrong", 0),
    "float32-imprecise": ("bug_float32_inside", "imprecise", 1),
    "range-wrong-imprecise": ("bug_first_angle_range", "wrong,imprecise", 0),
    "range-non-canonical": ("bug_first_angle_range", "fragile,non-canonical", 1),
    "reflection-fragile": ("bug_accepts_reflection", "fragile", 1),
    "reflection-not-fragile": ("bug_accepts_reflection", "wrong, imprecise ,non-canonical", 0),
    "correct-any": ("correct_zxz_batched", "any", 0),
}


#: the reports of the checks the CLI ran for test_fail_on_sets_the_exit_status, by target and options: the
#: variants of one member differ only in --fail-on, which reads the report, so they share one check of it
_CLI_CHECKS: dict[tuple[str, str, str], CheckReport] = {}


@pytest.fixture
def one_cli_check_per_target(monkeypatch: pytest.MonkeyPatch) -> None:
    import eulerlab.properties

    run = eulerlab.properties.check

    def shared(spec: str | Target, seqs: list[str] | None = None, options: CheckOptions | None = None,
               progress: Any = None) -> CheckReport:
        key = (spec.name if isinstance(spec, Target) else spec, repr(seqs), repr(options))
        if key not in _CLI_CHECKS:
            _CLI_CHECKS[key] = run(spec, seqs, options, progress)
        return _CLI_CHECKS[key]

    monkeypatch.setattr(eulerlab.properties, "check", shared)  # what `eulerlab check` calls


@pytest.mark.xdist_group("fail-on")  # one worker, so each member is checked once
@pytest.mark.parametrize("name, kinds, code", FAIL_ON.values(), ids=FAIL_ON.keys())
def test_fail_on_sets_the_exit_status(name: str, kinds: str | None, code: int, one_cli_check_per_target: None) -> None:
    argv = ["check", str(CORPUS / f"{name}.py"), "--budget", "1"] + ([] if kinds is None else ["--fail-on", kinds])
    assert main(argv) == code, f"eulerlab check {name} --fail-on {kinds}: expected exit {code}"


@pytest.mark.parametrize("kinds, bad", [("wrong,bogus", "'bogus'"), ("", "''"), ("wrong,,fragile", "'wrong,,fragile'")],
                         ids=["unknown", "empty", "empty-item"])
def test_fail_on_refuses_bad_kinds(kinds: str, bad: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "eulerlab", "--seq", "ZYX", "--fail-on", kinds]) == 2
    err = capsys.readouterr().err
    assert "--fail-on" in err and bad in err and "wrong, imprecise, non-canonical, fragile" in err, err
    with pytest.raises(ValueError, match="expected some of wrong, imprecise, non-canonical, fragile"):
        CheckReport("t", ["ZYX"]).exit_code_for(["wrong", "sloppy"])


# --- one finding, reported once ---------------------------------------------------------------------

def _rows(report: CheckReport, prefix: str) -> list[PropertyResult]:
    return [r for r in report.results if r.name.split("[")[0] == prefix]


class _ShrinkFindsWorse:
    """Off by 5e-14 everywhere, and by 2e-8 where the matrix has an exact zero: the sweep (Haar
    samples) never has one, the shrink (toward 0, 1/2, 1 quaternion components) does."""

    convention = "ZYX"
    batched = True

    def compose(self, a: np.ndarray) -> np.ndarray:
        return eulerlab.compose(a, "ZYX")

    def decompose(self, m: np.ndarray) -> np.ndarray:
        exact = (np.asarray(m) == 0).any(axis=(1, 2))
        return eulerlab.decompose(m, "ZYX") + np.where(exact, 2e-8, 5e-14)[:, None]


def test_worst_error_is_never_below_the_counterexample() -> None:
    report = check(load_target(_ShrinkFindsWorse()), options=FAST)
    [row] = [r for r in report.failed if r.name == "precision[haar]"]
    cx = (row.counterexample or {})["error"]
    assert cx > 1e-9, f"the shrink should find an input with an exact zero (error 2e-8), got {cx}"
    assert row.max_error >= cx, f"worst error {row.max_error} is below the counterexample's {cx}"


class _NanMiddle:
    """Right, except NaN in the middle angle near the lock (the same NaN every time)."""

    convention = "ZYX"
    batched = True

    def compose(self, a: np.ndarray) -> np.ndarray:
        return eulerlab.compose(a, "ZYX")

    def decompose(self, m: np.ndarray) -> np.ndarray:
        a = eulerlab.decompose(m, "ZYX")
        a[np.abs(np.asarray(m)[:, 2, 0]) > 1 - 1e-6, 1] = np.nan
        return a


class _FlakyNan:
    """Right the first time; NaN on a second call of the same batch (so not a function of R)."""

    convention = "ZYX"
    batched = True

    def __init__(self) -> None:
        self.seen: set[bytes] = set()

    def compose(self, a: np.ndarray) -> np.ndarray:
        return eulerlab.compose(a, "ZYX")

    def decompose(self, m: np.ndarray) -> np.ndarray:
        m = np.asarray(m, dtype=float)
        key = np.sort(m.reshape(len(m), -1), axis=0).tobytes()
        a = eulerlab.decompose(m, "ZYX")
        if key in self.seen and len(m) > 1:
            a[:, 1] = np.nan
        self.seen.add(key)
        return a


class _OutOfRange:
    """Adds ``shift`` to the first angle: 2 pi keeps the rotation (a range finding), 10 does not
    (a round-trip finding, not a range one)."""

    convention = "ZYX"
    batched = True

    def __init__(self, shift: float) -> None:
        self.shift = shift

    def compose(self, a: np.ndarray) -> np.ndarray:
        return eulerlab.compose(a, "ZYX")

    def decompose(self, m: np.ndarray) -> np.ndarray:
        return eulerlab.decompose(m, "ZYX") + np.array([self.shift, 0.0, 0.0])


def test_nan_is_not_non_determinism() -> None:
    report = check(load_target(_NanMiddle()), options=FAST)
    assert any(r.status == "fail" for r in _rows(report, "round-trip")), "NaN near the lock is round-trip's finding"
    bad = [(r.name, r.detail[:100]) for r in _rows(report, "deterministic") if r.status == "fail"]
    assert not bad, f"the same NaN twice is not non-determinism: {bad}"
    precision = [r for r in _rows(report, "precision") if r.status == "fail"]
    assert not precision, f"NaN is not imprecision: {[(r.name, r.max_error) for r in precision]}"


def test_an_answer_that_changes_to_nan_is_non_determinism() -> None:
    report = check(load_target(_FlakyNan()), options=FAST)
    bad = [r for r in _rows(report, "deterministic") if r.status == "fail"]
    got = [(r.name, r.severity) for r in bad]
    assert bad and all(r.severity == "wrong" for r in bad), \
        f"a right answer that comes back NaN the second time is not a function of R: {got}"


@pytest.mark.parametrize("shift, range_fails, round_trip_fails", [(2 * np.pi, True, False), (10.0, False, True)],
                         ids=["two-pi", "ten"])
def test_range_counts_only_right_rotations(shift: float, range_fails: bool, round_trip_fails: bool) -> None:
    report = check(load_target(_OutOfRange(shift)), options=FAST)
    got_range = any(r.status == "fail" for r in _rows(report, "range"))
    got_rt = any(r.status == "fail" for r in _rows(report, "round-trip"))
    assert (got_range, got_rt) == (range_fails, round_trip_fails), (
        f"shift {shift}: range fails {got_range}, round-trip fails {got_rt}; expected {range_fails}, "
        f"{round_trip_fails}")


@pytest.mark.parametrize("prop", ["continuity", "non-orthogonal", "input-kinds", "non-rotation", "deterministic"])
def test_a_wrong_decompose_is_reported_by_round_trip_only(prop: str) -> None:
    report = corpus_report("bug_declared_wrong")
    assert any(r.status == "fail" for r in _rows(report, "round-trip")), "declared-wrong fails round-trip"
    bad = [(r.name, r.detail[:120]) for r in _rows(report, prop) if r.status == "fail"]
    assert not bad, f"{prop} repeats round-trip's finding on answers that are wrong rotations: {bad}"


def test_behaviour_does_not_depend_on_property_names(monkeypatch: pytest.MonkeyPatch) -> None:
    """Renaming every property changes nothing but the names in the report."""
    from dataclasses import replace

    from eulerlab.properties import _catalogue, _fixed

    spec = str(CORPUS / "bug_first_angle_range.py")  # range, lock-split (a population property), precision

    def outcome(report: CheckReport) -> list[tuple[object, ...]]:
        return [(r.status, r.severity, r.max_error, r.detail, r.samples) for r in report.results]

    before = corpus_report("bug_first_angle_range")  # the session's check of it, with CORPUS_OPTIONS
    monkeypatch.setattr(_catalogue, "PROPERTIES",
                        tuple(replace(p, name=f"x{k}") for k, p in enumerate(_catalogue.PROPERTIES)))
    monkeypatch.setattr(_fixed, "FIXED_PROPERTIES", tuple(replace(p, name=f"y{k}")
                                                         for k, p in enumerate(_fixed.FIXED_PROPERTIES)))
    monkeypatch.setattr(_fixed, "CONTINUITY", replace(_fixed.CONTINUITY, name="z"))
    after = check(spec, options=CORPUS_OPTIONS)
    assert [r.name for r in after.results] != [r.name for r in before.results]
    assert outcome(after) == outcome(before), "renaming the properties changed the findings"
