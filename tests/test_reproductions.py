"""Reproductions that reproduce: every finding's line, run as a user would paste it, fails with the
finding's words.

Each corpus member is checked (the shared reports of tests/_reports.py); every confirmed failure's
reproduction (declared and as identified; ``make test``: each failing property once) is executed
in a fresh namespace. It must raise
AssertionError naming the finding, its convention and its kind, saying what the report says, with
the counterexample's own error; an ``input-kinds`` line must rebuild the kind of input that
failed (a list, float32, read-only, ...). A member whose answers are not a function of its input
(it fails ``deterministic``) reproduces by chance: its lines must fail at least once in 20 runs.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import eulerlab
from eulerlab.properties import CheckReport, PropertyResult, load_target, replay
from eulerlab.properties._fixed import input_kind

from ._reports import CORPUS, corpus_report

MEMBERS = sorted(p.stem for p in CORPUS.glob("bug_*.py"))
TRIES_WHEN_RANDOM = 20


def _findings(report: CheckReport) -> list[PropertyResult]:
    return [r for r in report.results + report.as_identified
            if r.status == "fail" and r.repro and r.confirmation == "confirmed"]


def _run(snippet: str) -> tuple[str | None, dict[str, object]]:
    """(the AssertionError's message, None where the line ran through; the line's namespace)."""
    namespace: dict[str, object] = {}
    try:
        exec(snippet, namespace)  # noqa: S102 - the report's own line, run as a user would
    except AssertionError as exc:
        return str(exc), namespace
    return None, namespace


def _one_per_property(findings: list[PropertyResult]) -> list[PropertyResult]:
    """The first finding of each (property, convention): its other cases reproduce the same way."""
    seen: dict[tuple[str, str], PropertyResult] = {}
    for r in findings:
        seen.setdefault((r.name.split("[")[0], r.seq), r)
    return list(seen.values())


#: ``make test``'s share: each property that fails in the corpus, reproduced once, on a member that
#: fails it in many of its samples (a scalar member's sweep is what its time budget allows: under
#: load a finding of 5 rows in 1,500 was not drawn at all); ``make test-all`` runs every finding of
#: every member
ONE_PER_PROPERTY = [
    ("bug_accepts_reflection", "non-finite"), ("bug_accepts_reflection", "non-rotation"),
    ("bug_acos_sign", "round-trip"), ("bug_acos_sign", "round-trip-angles"), ("bug_asin_unclamped", "precision"),
    ("bug_acos_sign", "input-kinds"), ("bug_angles_reversed", "compose-convention"),
    ("bug_angles_reversed", "decompose-convention"), ("bug_angles_reversed", "compose-precision"),
    ("bug_first_angle_range", "range"), ("bug_first_angle_range", "lock-split"),
    ("bug_float32_inside", "non-orthogonal"), ("bug_mutates_input", "no-mutation"),
    ("bug_random_split", "deterministic"),
    ("bug_q_asin_nan", "quaternion-round-trip"), ("bug_q_asin_nan", "quaternion-norm"),
    ("bug_q_asin_nan", "quaternion-precision"), ("bug_q_asin_nan", "quaternion-input"),
    ("bug_q_half_angle_range", "quaternion-range"), ("bug_q_jpl", "quaternion-convention"),
    ("bug_q_jpl", "to-quaternion-convention"),
]


@pytest.mark.parametrize("name, prop", ONE_PER_PROPERTY,
                         ids=[f"{m.removeprefix('bug_')}-{p}" for m, p in ONE_PER_PROPERTY])
def test_a_reproduction_per_property_fails_as_reported(name: str, prop: str) -> None:
    findings = [r for r in _one_per_property(_findings(corpus_report(name))) if r.name.split("[")[0] == prop]
    assert findings, f"{name}: expected a confirmed {prop} finding with a reproduction, got none"
    _assert_reproduce(name, findings[:1])


@pytest.mark.slow
@pytest.mark.parametrize("name", MEMBERS, ids=[m.removeprefix("bug_") for m in MEMBERS])
def test_every_reproduction_fails_as_reported(name: str) -> None:
    _assert_reproduce(name, _findings(corpus_report(name)))


def _assert_reproduce(name: str, findings: list[PropertyResult]) -> None:
    report = corpus_report(name)
    assert findings, f"{name}: a corpus bug should give confirmed findings with reproductions"
    random = any(r.name.startswith("deterministic[") for r in report.results if r.status == "fail")
    for r in findings:
        message, namespace = _run(r.repro)  # type: ignore[arg-type]
        for _ in range(TRIES_WHEN_RANDOM - 1 if random and message is None else 0):
            message, namespace = _run(r.repro)  # type: ignore[arg-type]
            if message is not None:
                break
        assert message is not None, f"{name}: the reproduction of {r.name} [{r.seq}] ran through: {r.repro}"
        prefix = f"{r.name} [{r.seq}] ({r.severity}): "
        assert message.startswith(prefix), f"{name}: expected the message to start {prefix!r}, got {message!r}"
        said = message.removeprefix(prefix).split(": error ")[0]
        assert said[:60] in r.detail, f"{name} {r.name}: the line says {said!r}; the report says {r.detail!r}"
        found = re.search(r": error (\S+) over the bound", message)
        error = (r.counterexample or {}).get("error")
        if found and isinstance(error, float) and np.isfinite(error) and not random:
            assert float(found.group(1)) == pytest.approx(error, rel=6e-3), \
                f"{name} {r.name}: the line measures {found.group(1)}, the report's counterexample {error:.3g}"
        if r.name == "input-kinds":
            kind = input_kind(namespace["x"])
            assert f"on a {kind} input" in message, f"{name}: the line rebuilt a {kind} input, but: {message}"


def test_the_input_kind_failure_names_the_others() -> None:
    """'(and 1 more)' used to hide which other kinds failed: they are named."""
    r = next(r for r in corpus_report("bug_copy_false").results if r.name == "input-kinds")
    assert r.status == "fail", r.detail
    assert re.search(r"\(and \d+ more.*: (compose|decompose) raised on a", r.detail), r.detail


@pytest.mark.parametrize("finding, x, direction", [
    ("round-trip[haar]", np.eye(3), None),
    ("round-trip-angles[near-lock]", [0.3, np.pi / 2 - 1e-9, -0.2], None),
    ("lock-split[exact-lock]", np.stack([np.eye(3)] * 3), None),
    ("input-kinds", np.eye(3).astype(np.float32), "decompose"),
    ("input-kinds", [[0.1, 0.2, 0.3]], "compose"),
    ("non-finite", np.full((1, 3, 3), np.nan), "decompose"),
    ("non-rotation", -np.eye(3), None),
    ("no-mutation", np.eye(3)[None].copy(), "decompose"),
    ("continuity", np.stack([np.eye(3), np.eye(3)]), None),
], ids=["round-trip", "round-trip-angles", "lock-split", "float32", "list", "non-finite", "reflection",
        "no-mutation", "continuity"])
def test_replay_passes_a_correct_implementation(finding: str, x: object, direction: str | None) -> None:
    with load_target("eulerlab", seq="ZYX", isolate=False) as target:
        assert target.batched, "this test passes batches"
        replay(target, finding, x, direction)  # raises AssertionError where the input fails


def test_replay_of_quaternion_continuity_reads_the_pair_in_the_target_s_layout() -> None:
    """Two neighbouring quaternions near the lock, w first as the target takes them: a correct
    target passes."""
    q = eulerlab.compose_quaternion([[0.3, 1.5707, -0.2], [0.3, 1.5708, -0.2]], "ZYX", scalar_first=True)
    with load_target(str(CORPUS / "correct_quaternion_zyx.py"), isolate=False) as target:
        assert target.quaternion_layout == "wxyz", target.quaternion_layout
        replay(target, "quaternion-continuity", q)  # raises AssertionError where the pair fails


@pytest.mark.parametrize("finding, direction, fragment", [
    ("nonsense", None, "unknown property 'nonsense'; expected one of"),
    ("round-trip", None, "expected 'round-trip[CASE]' with one of them"),
    ("round-trip[lock]", None, "round-trip runs on the cases haar, family"),
    ("input-kinds", None, "'input-kinds' needs the direction: 'compose' or 'decompose', got None"),
    ("no-mutation", "both", "got 'both'"),
], ids=["unknown", "no-case", "wrong-case", "no-direction", "bad-direction"])
def test_replay_names_what_it_cannot_run(finding: str, direction: str | None, fragment: str) -> None:
    with load_target("eulerlab", seq="ZYX", isolate=False) as target, pytest.raises(ValueError) as info:
        replay(target, finding, np.eye(3), direction)
    assert fragment in str(info.value), f"expected {fragment!r} in {str(info.value)!r}"
