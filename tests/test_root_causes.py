"""Root causes: one misreading of the convention (another sequence, the angles permuted, a passive
rotation, degrees) is reported first, with the families it explains, and the catalogue re-run
under the identified reading shows what is still wrong."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import eulerlab
from eulerlab.properties import CheckOptions, CheckReport, Reading, TargetReading, check, load_target, relabel
from eulerlab.properties._catalogue import FAMILIES
from eulerlab.properties._root_causes import choose_reading, declared_reading
from eulerlab.targets._load import TargetError

from ._reports import CORPUS, CORPUS_OPTIONS, PLANTED, corpus_report

FAST = CheckOptions(sweep=3000, budget=2.0, shrink_examples=min(60, CORPUS_OPTIONS.shrink_examples))
ROOT_CAUSE_KEYS = {"kind", "detail", "convention", "families", "seq", "direction", "reading"}


def _json(report: CheckReport) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(json.dumps(report.to_json(), allow_nan=False))  # strict JSON, or this raises
    return data




@pytest.mark.parametrize("name", PLANTED, ids=[n.removeprefix("bug_") for n in PLANTED])
def test_planted_misreading_is_the_root_cause(name: str) -> None:
    kinds, identified, direction = PLANTED[name]
    report = corpus_report(name)
    got = {c.kind for c in report.root_causes}
    assert got == kinds, f"{name}: root causes {sorted(got)}, expected {sorted(kinds)}: {report.root_causes}"
    for c in report.root_causes:
        if c.kind == "disagree":
            assert c.convention is None and c.direction == "both", c
            continue
        assert (c.convention, c.direction) == (identified, direction), \
            f"{name}: {c.kind} names ({c.convention}, {c.direction}), expected ({identified}, {direction})"


@pytest.mark.parametrize("name", PLANTED, ids=[n.removeprefix("bug_") for n in PLANTED])
def test_root_cause_json_schema_and_families(name: str) -> None:
    report = corpus_report(name)
    data = _json(report)
    assert data["root_causes"], f"{name}: no root_causes in the JSON"
    for c in data["root_causes"]:
        assert set(c) == ROOT_CAUSE_KEYS, f"{name}: root cause keys {sorted(c)}, expected {sorted(ROOT_CAUSE_KEYS)}"
        assert isinstance(c["detail"], str) and c["detail"], c
        assert c["seq"] == data["seq"] and c["direction"] in ("compose", "decompose", "both"), c
    assert {tuple(c["families"]) for c in data["root_causes"]} == {tuple(report.root_causes[0].families)}, \
        "the causes found on one convention share the families they explain"
    families = data["root_causes"][0]["families"]
    assert families and set(families) <= set(FAMILIES), families
    declared = {p["family"] for p in data["properties"] if p["status"] == "fail"}
    rerun = {p["family"] for p in data["as_identified"] if p["status"] == "fail"}
    assert set(families) == declared - rerun, (
        f"{name}: families {families}, but failing as declared {sorted(declared)} and still failing "
        f"{sorted(rerun)}")
    assert data["as_identified"] and {p["seq"] for p in data["as_identified"]} == {PLANTED[name][1]}
    assert set(data["as_identified"][0]) == set(data["properties"][0]), "as_identified rows use the row schema"


@pytest.mark.parametrize("name", [n for n in PLANTED if n != "bug_extrinsic_lock_band"],
                         ids=[n.removeprefix("bug_") for n in PLANTED if n != "bug_extrinsic_lock_band"])
def test_a_pure_misreading_passes_everything_as_identified(name: str) -> None:
    still = [(r.name, r.detail[:120]) for r in corpus_report(name).as_identified if r.status == "fail"]
    assert not still, f"{name}: read as identified it should pass everything, but fails {still}"


def test_as_identified_shows_what_is_still_wrong() -> None:
    report = corpus_report("bug_extrinsic_lock_band")
    [cause] = report.root_causes
    assert cause.detail == "implements extrinsic zyx, not intrinsic ZYX", cause.detail
    assert "round-trip" not in cause.families and "convention" in cause.families, cause.families
    still = {r.name: r for r in report.as_identified if r.status == "fail"}
    row = still.get("round-trip[near-lock]")
    assert row is not None, f"read as zyx, the lock band should still fail round-trip[near-lock]; fails {list(still)}"
    assert row.severity == "wrong" and row.max_error is not None and 1e-4 < row.max_error < 1e-2, \
        f"the 1e-3 band gives errors of about 1e-3, got {row.max_error} ({row.severity})"
    assert row.seq == "zyx" and all(r.status != "fail" for r in report.as_identified if r.family == "convention")
    assert report.exit_code_for("wrong") == 1


def test_as_identified_reproduction_runs() -> None:
    report = corpus_report("bug_extrinsic_lock_band")
    row = next(r for r in report.as_identified if r.status == "fail" and r.name.startswith("round-trip["))
    assert row.repro is not None and "relabel(" in row.repro, row.repro
    imports = re.findall(r"(?:^|; )(?:from (\S+) )?import ([^;]+)", row.repro)
    private = [f"{module} -> {name.strip()}" for module, names in imports for name in names.split(",")
               if any(part.startswith("_") for part in f"{module}.{name.strip()}".split("."))]
    assert imports and not private, f"the snippet should import only public names, but imports {private}: {row.repro}"
    namespace: dict[str, object] = {}
    with pytest.raises(AssertionError, match=re.escape(f"{row.name} [{row.seq}] ({row.severity})")):
        exec(row.repro.replace("print(", "result = ("), namespace)  # the snippet runs as printed, and fails
    got = np.asarray(namespace["result"]).reshape(-1)
    cx = row.counterexample or {}
    assert np.allclose(got, np.asarray(cx["output"]).reshape(-1), equal_nan=True), \
        f"the reproduction gives {got}, the counterexample says {cx['output']}"


@pytest.mark.parametrize("spec", ["correct_zyx_scalar", "correct_zxz_batched", "eulerlab"])
def test_a_correct_implementation_has_no_root_cause(spec: str) -> None:
    report = check("eulerlab", seqs=["ZYX"], options=FAST) if spec == "eulerlab" else corpus_report(spec)
    data = _json(report)
    assert data["root_causes"] == [] and data["as_identified"] == [], \
        f"{spec}: expected no root cause, got {data['root_causes']} and {len(data['as_identified'])} re-run rows"


# --- the wrapper ---------------------------------------------------------------------------------

PASSIVE_DEGREES = TargetReading(seq="YZX", compose=Reading(seq="YZX", transposed=True, unit="degrees"),
                                decompose=Reading(seq="YZX", transposed=True, unit="degrees"))


@pytest.mark.parametrize("isolate", [False, True], ids=["in-process", "isolated"])
def test_relabel_maps_the_reading_without_changing_the_implementation(isolate: bool) -> None:
    inner = load_target(str(CORPUS / "bug_passive_degrees.py"), isolate=isolate)
    t = relabel(inner, PASSIVE_DEGREES)
    a = np.random.default_rng(3).uniform(-1.2, 1.2, (16, 3))
    ref = eulerlab.compose(a, "YZX")
    composed = t.compose(a)
    assert np.max(np.abs(composed.values - ref)) < 1e-12, "relabelled compose is not YZX in radians"
    back = t.decompose(ref)
    assert np.max(np.abs(eulerlab.compose(back.values, "YZX") - ref)) < 1e-12, "relabelled decompose is not YZX"
    raw = np.asarray(t.call_raw("compose", a[0].tolist() if not t.batched else a[:1].tolist()))
    assert np.max(np.abs(raw.reshape(3, 3) - ref[0])) < 1e-12, f"raw compose of a list gives {raw}"
    assert t.isolated == isolate and inner.conv.seq == "YZX" and t.inner is inner


def test_relabel_compose_only_target() -> None:
    inner = load_target(str(CORPUS / "bug_degrees_compose.py"), isolate=False)
    t = relabel(inner, TargetReading(seq="ZYX", compose=Reading(seq="ZYX", unit="degrees")))
    a = np.array([[0.3, -0.4, 1.0]])
    assert np.max(np.abs(t.compose(a).values - eulerlab.compose(a, "ZYX"))) < 1e-12
    assert t.decompose_fn is None
    with pytest.raises(TargetError, match="no decompose"):
        t.decompose(eulerlab.compose(a, "ZYX"))


class _DecomposeInDegrees:
    """Decompose only, answering in degrees where radians are declared."""

    convention = "XZY"
    batched = True

    def decompose(self, m: np.ndarray) -> np.ndarray:
        return eulerlab.decompose(m, "XZY", degrees=True)


class _MutatingDegrees:
    """Reads its angles as degrees and converts them in place: two findings, only one of them the
    convention's."""

    convention = "ZYX"
    batched = True

    def compose(self, a: np.ndarray) -> np.ndarray:
        if isinstance(a, np.ndarray) and a.flags.writeable and a.dtype == np.float64:
            np.radians(a, out=a)
            return eulerlab.compose(a, "ZYX")
        return np.asarray(eulerlab.compose(np.radians(np.asarray(a, dtype=float)), "ZYX"))


def test_decompose_only_target_in_degrees() -> None:
    report = check(load_target(_DecomposeInDegrees()), options=FAST)
    [cause] = report.root_causes
    assert (cause.kind, cause.direction) == ("degrees", "decompose"), cause
    assert "returns its angles in degrees" in cause.detail, cause.detail
    still = [r.name for r in report.as_identified if r.status == "fail"]
    assert not still, f"read in degrees the decompose-only target should pass, fails {still}"


def test_a_finding_the_reading_does_not_explain_stays() -> None:
    report = check(load_target(_MutatingDegrees()), options=FAST)
    assert [c.kind for c in report.root_causes] == ["degrees"], report.root_causes
    assert "robustness" not in report.root_causes[0].families, report.root_causes[0].families
    mutation = next(r for r in report.as_identified if r.name == "no-mutation")
    assert mutation.status == "fail" and mutation.severity == "fragile", \
        f"the in-place conversion is still a mutation when read in degrees: {mutation.status} {mutation.detail}"


class _Disagreeing:
    """compose is XYZ, decompose is XYX: no one reading explains both."""

    convention = "ZYX"
    batched = True

    def compose(self, a: np.ndarray) -> np.ndarray:
        return eulerlab.compose(a, "XYZ")

    def decompose(self, m: np.ndarray) -> np.ndarray:
        return eulerlab.decompose(m, "XYX")


def test_compose_and_decompose_disagreeing_is_a_finding() -> None:
    report = check(load_target(_Disagreeing()), options=FAST)
    kinds = {c.kind: c for c in report.root_causes}
    assert set(kinds) == {"convention", "disagree"}, report.root_causes
    assert kinds["convention"].direction == "decompose" and kinds["convention"].convention == "XYX"
    assert "intrinsic XYZ" in kinds["disagree"].detail, kinds["disagree"].detail
    assert "convention" not in kinds["convention"].families, "compose still fails its convention as XYX"


# --- choosing a reading ----------------------------------------------------------------------------

def _c(seq: str, order: tuple[int, ...] = (0, 1, 2), transposed: bool = False, unit: str = "radians") -> Reading:
    return Reading(seq=seq, order=order, transposed=transposed, unit=unit)


def _both(seq: str, compose: Reading | None, decompose: Reading | None) -> TargetReading:
    return TargetReading(seq=seq, compose=compose, decompose=decompose)


CHOICES = {
    "reversed-keeps-declared": ("ZYX", [_c("xyz"), _c("ZYX", (2, 1, 0))], [_c("xyz"), _c("ZYX", (2, 1, 0))],
                                _both("ZYX", _c("ZYX", (2, 1, 0)), _c("ZYX", (2, 1, 0)))),
    "fewest-corrections": ("ZYX", [_c("zyx"), _c("XYZ", (2, 1, 0))], [_c("zyx"), _c("XYZ", (2, 1, 0))],
                           _both("zyx", _c("zyx"), _c("zyx"))),
    "covers-both": ("zyz", [_c("zyz", transposed=True)], [_c("zyz"), _c("ZYZ", (2, 1, 0))],
                    _both("zyz", _c("zyz", transposed=True), _c("zyz"))),
    "compose-missing": ("ZYX", None, [_c("ZYX", unit="degrees")], _both("ZYX", None, _c("ZYX", unit="degrees"))),
}


@pytest.mark.parametrize("declared, compose, decompose, expected", CHOICES.values(), ids=CHOICES.keys())
def test_choose_reading(declared: str, compose: list[Reading] | None, decompose: list[Reading] | None,
                        expected: TargetReading) -> None:
    got = choose_reading(eulerlab.convention(declared), compose, decompose)
    assert got == expected, f"chose {got}, expected {expected}"


def test_the_declared_reading_corrects_nothing() -> None:
    conv = eulerlab.convention("ZYX")
    reading = _both("ZYX", declared_reading(conv), declared_reading(conv))
    assert not reading.corrects(conv) and _both("zyx", _c("zyx"), None).corrects(conv)


def test_relabel_refuses_a_candidate_of_another_sequence() -> None:
    inner = load_target(str(CORPUS / "bug_angles_reversed.py"), isolate=False)
    with pytest.raises(ValueError, match="does not belong to reading 'ZYX'"):
        relabel(inner, _both("ZYX", _c("xyz"), None))


def test_the_pytest_plugin_leads_failures_with_the_root_cause() -> None:
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    # -p no:...: third-party plugins this run does not use, half of a pytest start-up (tests/test_pytest_plugin.py)
    proc = subprocess.run([sys.executable, "-m", "pytest", "properties", "-q", "-p", "no:cacheprovider",
                           "-p", "no:zarr", "-p", "no:jaxtyping", "-p", "no:typeguard", "-k",
                           "round_trip or convention", "--impl", "tests/corpus/bug_extrinsic_lock_band.py",
                           "--impl-budget", "1", "--impl-sweep", "2000"], cwd=root, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 1, proc.stdout[-2000:]
    out = proc.stdout
    assert "round-trip/round-trip[haar] [ZYX] (wrong): root cause: convention: implements extrinsic zyx, not " \
           "intrinsic ZYX; read as zyx, the round-trip family still fails." in out, out[-3000:]
    assert "convention/compose-convention[random] [ZYX] (wrong): root cause: convention; read as zyx, the " \
           "convention family passes. implements extrinsic zyx" in out, out[-3000:]


def test_failures_a_root_cause_explains_count_as_wrong() -> None:
    report = corpus_report("bug_transposed")
    explained = [r for r in report.failed if report.explained_by(r) is not None]
    own = {r.severity for r in explained}
    assert "imprecise" in own, f"the transposed compose is within 1e-6 near the lock: a precision row fails {own}"
    assert report.severity_counts() == {"wrong": len(report.failed), "imprecise": 0, "non-canonical": 0,
                                        "fragile": 0}, report.severity_counts()
    assert report.exit_code_for("imprecise") == 0 and report.exit_code_for("wrong") == 1, \
        "read as declared the compose is wrong; read as identified nothing is imprecise"
