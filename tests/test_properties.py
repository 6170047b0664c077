"""The property suites against the corpus: every buggy implementation is caught in its family,
every correct one passes everything."""

from __future__ import annotations

import importlib
import json
from pathlib import Path

import numpy as np
import pytest

from eulerlab.cli import main
from eulerlab.properties import CheckOptions, check, load_target
from eulerlab.properties.target import TargetError

CORPUS = Path(__file__).parent / "corpus"
BUGS = sorted(p.stem for p in CORPUS.glob("bug_*.py"))
CORRECT = sorted(p.stem for p in CORPUS.glob("correct_*.py"))
FAST = CheckOptions(sweep=4000, budget=3.0, shrink_examples=80)


def test_the_corpus_is_big_enough() -> None:
    assert len(BUGS) >= 12, f"the corpus has {len(BUGS)} buggy implementations, expected at least 12"
    kinds = {importlib.import_module(f"tests.corpus.{b}").convention for b in BUGS}
    assert any(k.upper()[0] == k.upper()[2] for k in kinds if len(k) == 3), "no proper Euler member"
    assert any(len(set(k.upper())) == 3 for k in kinds), "no Tait–Bryan member"


@pytest.mark.parametrize("name", BUGS)
def test_bug_is_caught_in_its_family(name: str) -> None:
    module = importlib.import_module(f"tests.corpus.{name}")
    report = check(str(CORPUS / f"{name}.py"), options=FAST)
    families = report.failed_families()
    assert report.exit_code == 1, f"{name}: no property failed, expected a {module.EXPECTED_FAMILY} failure"
    assert module.EXPECTED_FAMILY in families, (
        f"{name}: failed in {sorted(families)}, but should fail in {module.EXPECTED_FAMILY!r}")
    for r in report.failed:
        assert r.counterexample is not None and r.repro, f"{name}: {r.name} has no counterexample/repro"


@pytest.mark.parametrize("name", CORRECT)
def test_correct_implementation_passes_everything(name: str) -> None:
    report = check(str(CORPUS / f"{name}.py"), options=FAST)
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
    report = check(str(CORPUS / "bug_declared_wrong.py"), options=FAST)
    [conv] = [r for r in report.failed if r.name.startswith("compose-convention")]
    assert "implements intrinsic XYZ, not extrinsic xyz" in conv.detail, conv.detail


@pytest.mark.parametrize("name, fragment", [("bug_degrees_compose", "scaled pi/180"),
                                             ("bug_transposed", "transposed")])
def test_convention_search_names_units_and_transposes(name: str, fragment: str) -> None:
    report = check(str(CORPUS / f"{name}.py"), options=FAST)
    details = " ".join(r.detail for r in report.failed if r.family == "convention")
    assert fragment in details, details


def test_counterexample_is_minimal_and_reproducible() -> None:
    report = check(str(CORPUS / "bug_notes_formula.py"), options=FAST)
    [r] = [r for r in report.failed if r.name == "round-trip[exact-lock]"]
    x = np.array([[float.fromhex(v) for v in row] for row in r.counterexample["input_hex"]])
    assert np.array_equal(x, np.array(r.counterexample["input"])), "hex and decimal inputs disagree"
    assert x[2, 0] == 1.0, f"the shrunk exact-lock example should be at theta = -pi/2, got {x.tolist()}"
    namespace: dict[str, object] = {}
    exec(r.repro.replace("print(", "result = ("), namespace)  # the one-line snippet runs as printed
    assert np.allclose(np.asarray(namespace["result"]), r.counterexample["output"], equal_nan=True)


def test_scalar_and_batched_targets_and_skips() -> None:
    compose_only = load_target(str(CORPUS / "bug_degrees_compose.py"))
    assert compose_only.decompose_fn is None and compose_only.batched
    report = check(compose_only, options=FAST)
    skipped = {r.name.split("[")[0] for r in report.results if r.status == "skip"}
    assert {"round-trip", "range", "precision"} <= skipped, f"decompose properties should skip: {skipped}"


@pytest.mark.parametrize("spec, fragment", [("no_such_module_xyz", "unknown target"),
                                             ("tests/corpus/missing.py", "no such file"),
                                             ("math", "neither compose")],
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
    assert main(["check", str(CORPUS / "correct_zyx_scalar.py"), "--budget", "2"]) == 0
    assert main(["check", "no_such_module_xyz"]) == 2
    assert main(["check", "scipy", "--seq", "XXY"]) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.out + captured.err
    assert "counterexample" in captured.out and "reproduce" in captured.out
    assert "no_such_module_xyz" in captured.err and "XXY" in captured.err, captured.err


def test_max_error_is_json_safe() -> None:
    report = check(str(CORPUS / "bug_asin_unclamped.py"), options=FAST)
    data = json.loads(json.dumps(report.to_json(), allow_nan=False))  # strict JSON, or this raises
    assert any(p["max_error"] is None and p.get("max_error_nonfinite") == "inf" for p in data["properties"]), \
        "NaN outputs should report max_error null with max_error_nonfinite 'inf'"


def test_seq_override_reaches_multi_convention_adapters() -> None:
    t = load_target("eulerlab", seq="zxz")
    got = np.asarray(t.compose_fn(np.array([[0.0, np.pi, 0.0]])))
    np.testing.assert_allclose(got[0], np.diag([1.0, -1.0, -1.0]), atol=1e-15)  # Rx(pi), not Ry(pi)
    with pytest.raises(TargetError, match="does not offer"):
        load_target("scipy", seq="XZ")
