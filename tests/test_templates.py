"""``eulerlab adapters template LANG``: each template builds with its own build file and speaks the
line protocol (or, for C, the C ABI); ``eulerlab check`` passes a correct ZYX body (tests/templates/
<lang>/correct.*, with the optional quaternion region filled by correct_quaternion.*) in every family,
catches a buggy one in the family its bug belongs to, and fails the template as shipped (which offers
no quaternion function). The buggy body is the correct one with the substitutions of tests/templates/
<lang>/bug.toml applied (see ``plant``), so it follows the correct body as that changes.

A language whose toolchain is missing skips with the reason, unless ``EULERLAB_REQUIRE_TOOLCHAINS``
is set (CI sets it: there a missing toolchain is a failure). Each build is made once per session.
"""

from __future__ import annotations

import io
import json
import shlex
import subprocess
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

import eulerlab
from eulerlab.adapters import templates
from eulerlab.cli import main
from eulerlab.properties._catalogue import FAMILIES
from tests._runs import made_once, run_build, settle, shared_folder, toolchain

BODIES = Path(__file__).parent / "templates"
EXTENSIONS = {"c": "c", "cpp": "cpp", "rust": "rs", "javascript": "js", "typescript": "ts", "java": "java", "go": "go"}
# a generous timeout (the machine may be busy); 4,000 samples a case (not the 20,000 sweep of a batched target):
# the corpus's sweep (tests/_reports.py), within which every template's bug is caught too
CHECK_OPTIONS = ("--budget", "2", "--samples", "4000", "--timeout", "20")
#: the component order of each language's correct_quaternion.* (both orders are covered); a C library
#: cannot declare it, so its check is told (--quaternion-layout)
LAYOUTS = {"c": "wxyz", "cpp": "xyzw", "rust": "wxyz", "javascript": "xyzw", "typescript": "wxyz", "java": "xyzw",
           "go": "wxyz"}
#: the variants of a template the tests build: as shipped, the correct bodies (both regions), the buggy
#: body (its implementation region only) and the correct bodies offering quaternion functions only
VARIANTS = ("shipped", "correct", "buggy", "quaternion-only")


@dataclass(frozen=True, kw_only=True)
class Bug:
    """A bug planted on purpose in a correct body, as tests/templates/<lang>/bug.toml describes it."""

    lang: str
    id: str  #: the end of the test id, e.g. "lock-threshold"
    summary: str  #: a few words for assertion messages
    family: str  #: the property family (one of FAMILIES) that must catch it
    comment: tuple[str, ...]  #: the lines of the BUG comment, without comment markers
    substitutions: tuple[tuple[str, str], ...]  #: (find, replace) pairs, applied in order


def _load_bug(lang: str) -> Bug:
    """Read and check tests/templates/``lang``/bug.toml; ValueError naming the file if it is malformed."""
    path = BODIES / lang / "bug.toml"
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from exc
    keys = {"id", "summary", "family", "comment", "substitutions"}
    if set(data) != keys:
        raise ValueError(f"{path}: has the keys {sorted(data)}, expected {sorted(keys)}")
    if data["family"] not in FAMILIES:
        raise ValueError(f"{path}: family {data['family']!r}, expected one of {sorted(FAMILIES)}")
    subs = data["substitutions"]
    if not subs or any(set(sub) != {"find", "replace"} or not sub["find"] or not isinstance(sub["replace"], str)
                       for sub in subs):
        raise ValueError(f"{path}: expected [[substitutions]] tables, each with a non-empty `find` and a `replace` "
                         f"string, got {subs!r}")
    comment = tuple(data["comment"].splitlines())
    if not comment:
        raise ValueError(f"{path}: the comment is empty, expected the BUG comment's lines")
    return Bug(lang=lang, id=data["id"], summary=data["summary"], family=data["family"], comment=comment,
               substitutions=tuple((sub["find"], sub["replace"]) for sub in subs))


def _bug_comment(bug: Bug, first_line: str) -> str:
    """``bug.comment`` as source lines, in the comment style and indentation of ``first_line`` (// or /* */)."""
    indent = first_line[: len(first_line) - len(first_line.lstrip())]
    text = first_line.strip()
    if text.startswith("//"):
        return "".join(f"{indent}// {line}\n" for line in bug.comment)
    if text.startswith("/*") and text.endswith("*/"):
        lines = [f"{indent}/* {bug.comment[0]}", *(f"{indent} * {line}" for line in bug.comment[1:])]
        return "\n".join(lines) + " */\n"
    raise AssertionError(f"{bug.lang}: the first line of correct.{EXTENSIONS[bug.lang]} should be a // or /* */ "
                         f"comment, for the BUG comment to replace; got {first_line!r}")


def plant(bug: Bug, correct: str) -> str:
    """The buggy body: ``correct`` with its first line (a comment) replaced by ``bug.comment`` and
    ``bug.substitutions`` applied, in order, to the lines below it.

    Each ``find`` must occur exactly once in the text as it stands when it is applied, so that an edit of
    the correct body that the bug no longer fits fails here, loudly, instead of testing a correct body.
    """
    first, newline, rest = correct.partition("\n")
    assert newline, f"{bug.lang}: correct.{EXTENSIONS[bug.lang]} is one line, expected a comment and a body"
    planted = rest
    for i, (find, replace) in enumerate(bug.substitutions, 1):
        count = planted.count(find)
        assert count == 1, (
            f"{bug.lang}: substitution {i} of tests/templates/{bug.lang}/bug.toml expects its `find` text exactly once "
            f"in correct.{EXTENSIONS[bug.lang]} (below the first line), found it {count} times: {find!r}")
        planted = planted.replace(find, replace)
    assert planted != rest, f"{bug.lang}: the substitutions of bug.toml leave correct.{EXTENSIONS[bug.lang]} unchanged"
    return _bug_comment(bug, first) + planted


#: language -> its bug (tests/templates/<lang>/bug.toml); test_every_language_has_bodies_and_a_bug checks that
#: every language has one
BUGS = {lang: _load_bug(lang) for lang in EXTENSIONS if (BODIES / lang / "bug.toml").is_file()}


def test_every_language_has_bodies_and_a_bug() -> None:
    assert set(EXTENSIONS) == set(templates.LANGUAGES) == set(BUGS), (
        f"test tables cover {sorted(EXTENSIONS)} and bug.toml files {sorted(BUGS)}, but templates.LANGUAGES is "
        f"{sorted(templates.LANGUAGES)}")
    missing = [f"tests/templates/{lang}/correct.{ext}" for lang, ext in EXTENSIONS.items()
               if not (BODIES / lang / f"correct.{ext}").is_file()]
    assert not missing, f"expected a correct body for every language, missing: {missing}"


def _body(lang: str, variant: str) -> str:
    """The ZYX body for ``lang``: ``variant`` "correct" is tests/templates/<lang>/correct.*, "buggy" is
    that with the bug of bug.toml planted."""
    correct = (BODIES / lang / f"correct.{EXTENSIONS[lang]}").read_text(encoding="utf-8")
    if variant == "correct":
        return correct
    if variant == "buggy":
        return plant(BUGS[lang], correct)
    raise ValueError(f"variant {variant!r}, expected 'correct' or 'buggy'")


#: the line of each language's quaternion region that offers compose and decompose, and the same line
#: offering quaternion functions only
_MATRICES_ON = {"c": "#define EULERLAB_MATRICES 1", "cpp": "constexpr bool kMatrices = true;",
                "rust": "const MATRICES: bool = true;", "javascript": "const MATRICES = true;",
                "typescript": "const MATRICES: boolean = true;", "java": "static final boolean MATRICES = true;",
                "go": "const matrices = true"}
_MATRICES_OFF = {lang: line.replace("true", "false").replace(" 1", " 0") for lang, line in _MATRICES_ON.items()}


def _quaternion_body(lang: str, variant: str) -> str:
    """The quaternion region for ``variant`` "correct" (tests/templates/<lang>/correct_quaternion.*) or
    "quaternion-only" (the same, not offering compose and decompose)."""
    body = (BODIES / lang / f"correct_quaternion.{EXTENSIONS[lang]}").read_text(encoding="utf-8")
    assert body.count(_MATRICES_ON[lang]) == 1, (
        f"{lang}: expected correct_quaternion.{EXTENSIONS[lang]} to hold {_MATRICES_ON[lang]!r} once")
    assert f'"{LAYOUTS[lang]}"' in body or lang == "c", (
        f"{lang}: expected correct_quaternion.{EXTENSIONS[lang]} to declare the layout {LAYOUTS[lang]!r}")
    return body if variant == "correct" else body.replace(_MATRICES_ON[lang], _MATRICES_OFF[lang])


@pytest.mark.parametrize("lang", templates.LANGUAGES)
def test_the_bug_plants_into_the_correct_body(lang: str) -> None:
    """Toolchain-free, so a bug.toml that no longer fits correct.* fails even where the build would skip."""
    bug, ext = BUGS[lang], EXTENSIONS[lang]
    correct, buggy = _body(lang, "correct"), _body(lang, "buggy")
    head = buggy.splitlines()[: len(bug.comment)]
    assert len(head) == len(bug.comment) and all(line in got for line, got in zip(bug.comment, head)), (
        f"{lang}: expected the buggy body to open with the BUG comment {bug.comment}, got {head}")
    assert buggy.split("\n", len(bug.comment))[-1] != correct.split("\n", 1)[1], (
        f"{lang}: the buggy body below its comment is correct.{ext} unchanged")
    absent = [replace for _, replace in bug.substitutions if replace not in buggy]
    assert not absent, f"{lang}: the replacement texts {absent} are not in the buggy body"


_TOY = "/* the correct body */\nx = 1;\ny = 1;\ny = 1;\n"


@pytest.mark.parametrize("find, count", [("z = 1;", 0), ("y = 1;", 2)], ids=["absent", "twice"])
def test_plant_fails_loudly_when_a_find_text_is_not_there_once(find: str, count: int) -> None:
    bug = Bug(lang="c", id="toy", summary="a toy", family="round-trip", comment=("BUG",),
              substitutions=(("x = 1;", "x = 2;"), (find, "")))
    with pytest.raises(AssertionError) as caught:
        plant(bug, _TOY)
    message = str(caught.value)
    expected = ["c: substitution 2 of tests/templates/c/bug.toml", f"found it {count} times: {find!r}"]
    assert all(part in message for part in expected), f"expected a message with {expected}, got {message!r}"


@pytest.mark.parametrize("first, expected", [
    ("/* one */", "/* BUG: a\n * b */\n"),
    ("    // one", "    // BUG: a\n    // b\n"),
], ids=["block-comment", "indented-line-comment"])
def test_plant_writes_the_comment_in_the_body_s_style(first: str, expected: str) -> None:
    bug = Bug(lang="c", id="toy", summary="a toy", family="round-trip", comment=("BUG: a", "b"),
              substitutions=(("x = 1;", "x = 2;"),))
    got = plant(bug, f"{first}\nx = 1;\n")
    assert got == expected + "x = 2;\n", f"expected {expected + 'x = 2;'!r}, got {got!r}"


class Workshop:
    """Renders, splices and builds each (language, variant) once per test session: the builds live in
    a folder shared by the xdist workers, made once (:func:`tests._runs.made_once`)."""

    def __init__(self, root: Path):
        self.root = root
        root.mkdir(parents=True, exist_ok=True)

    def build(self, lang: str, variant: str) -> templates.Template:
        """The built template for ``lang`` with the ``variant`` body ("shipped", "correct", "buggy");
        skips (or, with EULERLAB_REQUIRE_TOOLCHAINS, fails) where the toolchain is missing."""
        folder = self.root / f"{lang}-{variant}"
        record = self.root / f"{lang}-{variant}.outcome.json"
        settle(json.loads(made_once(record, lambda: json.dumps(self._build(lang, variant, folder)).encode())))
        return templates.describe(lang, "ZYX", folder)

    @staticmethod
    def _build(lang: str, variant: str, folder: Path) -> dict[str, str]:
        """Render and build; ``{}`` when built, else ``{"skip": reason}`` or ``{"fail": reason}``."""
        info = templates.render(lang, "ZYX", folder)
        missing = toolchain(lang, info.missing_tools())
        if missing:
            return missing
        if variant in ("correct", "buggy", "quaternion-only"):
            templates.fill(info.source, _body(lang, "buggy" if variant == "buggy" else "correct"))
        if variant in ("correct", "quaternion-only"):
            templates.fill(info.source, _quaternion_body(lang, variant), region="quaternion")
        return run_build(info.build_steps, info.path, f"the {lang} template ({variant})")


@pytest.fixture(scope="module")
def workshop(tmp_path_factory: pytest.TempPathFactory) -> Workshop:
    return Workshop(shared_folder(tmp_path_factory, "eulerlab-templates"))


def _check(info: templates.Template, tmp_path: Path, *options: str) -> tuple[int, dict[str, Any], str]:
    """``eulerlab check`` of a built template (with ``options``): exit status, JSON report, printed output."""
    report = tmp_path / "report.json"
    out = io.StringIO()
    code = main([*info.check_args, *CHECK_OPTIONS, *options, "--json", str(report)],
                console=Console(file=out, width=200))
    assert report.exists(), f"eulerlab check {info.target} exited {code} without a report:\n{out.getvalue()[-3000:]}"
    return code, json.loads(report.read_text()), out.getvalue()


#: `make test` builds and checks every language's buggy body (each language has its own bug) but the
#: correct and shipped bodies, and the protocol probes, only where the build is quick (C) or none
#: (JavaScript); the other languages' (10-20 s a build) are left to `make test-all`
QUICK_LANGUAGES = ("c", "javascript")


def _langs(langs: tuple[str, ...] | list[str]) -> list[Any]:
    return [pytest.param(lang, marks=() if lang in QUICK_LANGUAGES else pytest.mark.slow) for lang in langs]


def _failures(data: dict[str, Any]) -> list[dict[str, Any]]:
    return [p for p in data["properties"] if p["status"] == "fail"]


def _summary(failures: list[dict[str, Any]]) -> str:
    return "; ".join(f"{p['name']} ({p['family']}): {p['detail'][:160]}" for p in failures) or "none"


def _layout_options(lang: str, layout: str | None = None) -> tuple[str, ...]:
    """What the check of a template with quaternion functions is told: for C, their layout."""
    return ("--quaternion-layout", layout or LAYOUTS[lang]) if lang == "c" else ()


def _quaternion_properties(data: dict[str, Any]) -> list[str]:
    return [p["name"] for p in data["properties"] if "quaternion" in p["name"]]


@pytest.mark.parametrize("lang", _langs(templates.LANGUAGES))
def test_correct_body_passes_every_family(lang: str, workshop: Workshop, tmp_path: Path) -> None:
    """Both regions filled: the matrix pair and the quaternion pair pass every property."""
    info = workshop.build(lang, "correct")
    code, data, out = _check(info, tmp_path, *_layout_options(lang))
    failures = _failures(data)
    assert not failures and code == 0, (
        f"{lang}: the correct ZYX bodies should pass every property; exit {code}, failed: {_summary(failures)}")
    passed = {p["family"] for p in data["properties"] if p["status"] == "pass"}
    assert passed == set(FAMILIES), f"{lang}: families with a passing property: {sorted(passed)}, expected all of " \
                                    f"{sorted(FAMILIES)}"
    ran = {p["name"].partition("[")[0] for p in data["properties"] if p["status"] == "pass"}
    expected = {"round-trip", "quaternion-round-trip", "to-quaternion-round-trip", "quaternion-sign"}
    assert expected <= ran, f"{lang}: expected the matrix and quaternion properties {sorted(expected - ran)} to run"


@pytest.mark.parametrize("lang", _langs(templates.LANGUAGES))
def test_a_template_with_quaternion_functions_only_is_a_complete_target(lang: str, workshop: Workshop,
                                                                       tmp_path: Path) -> None:
    info = workshop.build(lang, "quaternion-only")
    code, data, out = _check(info, tmp_path, *_layout_options(lang))
    failures = _failures(data)
    assert not failures and code == 0, (
        f"{lang}: the quaternion functions alone should pass; exit {code}, failed: {_summary(failures)}")
    matrix_ones = [p["name"] for p in data["properties"] if "quaternion" not in p["name"] and p["status"] != "skip"]
    assert _quaternion_properties(data) and not matrix_ones, (
        f"{lang}: expected quaternion properties only, got also {matrix_ones}")


def test_a_template_checked_in_the_wrong_layout_is_told_the_right_one(workshop: Workshop, tmp_path: Path) -> None:
    """The C library's (w, x, y, z) functions checked as (x, y, z, w): the root cause says what they read."""
    info = workshop.build("c", "correct")
    code, data, out = _check(info, tmp_path, *_layout_options("c", "xyzw"))
    causes = [(c["kind"], c["detail"]) for c in data["root_causes"]]
    assert code == 1 and [kind for kind, _ in causes] == ["layout"], f"exit {code}, root causes {causes}"
    assert "declare --quaternion-layout wxyz" in causes[0][1], causes


@pytest.mark.parametrize("bug", [
    pytest.param(BUGS[lang], id=f"{lang}-{BUGS[lang].id}") for lang in templates.LANGUAGES if lang in BUGS])
def test_buggy_body_is_caught(bug: Bug, workshop: Workshop, tmp_path: Path) -> None:
    lang = bug.lang
    info = workshop.build(lang, "buggy")
    code, data, out = _check(info, tmp_path)
    families = {p["family"] for p in _failures(data)}
    assert code == 1, f"{lang} with {bug.summary}: eulerlab check exited {code}, expected 1 (a property fails)"
    assert bug.family in families, (
        f"{lang} with {bug.summary}: expected a failure in the {bug.family!r} family, got failures in "
        f"{sorted(families)}: {_summary(_failures(data))}")


@pytest.mark.parametrize("lang", _langs(templates.LANGUAGES))
def test_shipped_template_builds_and_fails_honestly(lang: str, workshop: Workshop, tmp_path: Path) -> None:
    info = workshop.build(lang, "shipped")
    code, data, out = _check(info, tmp_path)
    failures = _failures(data)
    assert code == 1 and failures, f"{lang}: the template as shipped should fail the check; exit {code}"
    assert not _quaternion_properties(data), (
        f"{lang}: the template as shipped offers no quaternion function, yet {_quaternion_properties(data)} ran")
    round_trip = [p for p in failures if p["name"].startswith("round-trip[")]
    assert round_trip, f"{lang}: expected round-trip failures, got: {_summary(failures)}"
    if lang == "c":  # a C function refuses by writing NaN: it cannot say why
        for p in round_trip:
            cx = p["counterexample"]
            assert cx["output_nonfinite"] == {"nan": [[0], [1], [2]]}, (
                f"{lang}: {p['name']}: expected the refusal's three NaN angles, got {cx['output']} ({cx})")
    else:
        details = " ".join(p["detail"] for p in round_trip)
        assert "not implemented" in details, f"{lang}: expected 'not implemented' in the failures, got: " \
                                             f"{_summary(round_trip)}"


_PROBES = {  # name -> (request line, the first tokens of the response, its number of tokens or None)
    "other-sequence-refused": ("decompose XYZ 1 1 0 0 0 1 0 0 0 1",
                               ["ok", "1", "!this_program_implements_ZYX,_not_XYZ"], 3),
    "one-row-of-a-batch-refused": ("compose ZYX 2 NaN 0 0 0.5 -0.25 1", ["ok", "2", "!angles_must_be_finite"], 12),
    "malformed-request": ("compose ZYX 2 0.1", ["error"], None),
    "from-quaternion": ("from_quaternion ZYX 1 0.5 0.5 0.5 0.5", ["ok", "1"], 5),
    "to-quaternion": ("to_quaternion ZYX 1 0.5 -0.25 1", ["ok", "1"], 6),
    "other-sequence-refused-for-quaternions": ("to_quaternion XYZ 1 0 0 0",
                                               ["ok", "1", "!this_program_implements_ZYX,_not_XYZ"], 3),
}


@pytest.mark.parametrize("probe", list(_PROBES))
@pytest.mark.parametrize("lang", _langs([lang for lang in templates.LANGUAGES if lang != "c"]))
def test_the_program_speaks_the_protocol(lang: str, probe: str, workshop: Workshop) -> None:
    info = workshop.build(lang, "correct")
    line, head, count = _PROBES[probe]
    command = shlex.split(info.target.removeprefix("exec:"))
    proc = subprocess.run(command, input=line + "\n", capture_output=True, text=True, timeout=60)
    hello, *answers = proc.stdout.splitlines() or [""]
    declared = ["conventions=ZYX", "ops=compose,decompose,from_quaternion,to_quaternion",
                f"quaternion_layout={LAYOUTS[lang]}"]
    assert hello.startswith("hello eulerlab-protocol 2 ") and set(declared) <= set(hello.split()), (
        f"{lang}: expected a hello line declaring {declared} first, got {hello!r}")
    toks = answers[0].split() if len(answers) == 1 else []
    assert toks[: len(head)] == head and (count is None or len(toks) == count), (
        f"{lang}, {probe}: sent {line!r}, got {answers!r}; expected one line starting {' '.join(head)!r}"
        + (f" with {count} tokens" if count else ""))
    if count == 12:  # the row after the refusal: the rotation, to a few ulps
        got = np.array([float(t) for t in toks[3:]]).reshape(3, 3)
        err = float(np.max(np.abs(got - eulerlab.compose([0.5, -0.25, 1.0], "ZYX"))))
        assert err <= 1e-15, f"{lang}: compose(0.5, -0.25, 1) is off by {err:.3g} from eulerlab.compose"
    if probe == "to-quaternion":  # the rotation of (0.5, -0.25, 1), either sign, in the declared layout
        got = np.array([float(t) for t in toks[2:]])
        err = float(np.max(np.abs(eulerlab.quaternion_to_matrix(got, scalar_first=LAYOUTS[lang] == "wxyz")
                                  - eulerlab.compose([0.5, -0.25, 1.0], "ZYX"))))
        assert err <= 1e-15, f"{lang}: to_quaternion(0.5, -0.25, 1) = {got} is off by {err:.3g} as a rotation"


# --- rendering and the command line (no toolchain needed) ---------------------------------------

@pytest.mark.parametrize("lang", templates.LANGUAGES)
def test_render_substitutes_the_sequence(lang: str, tmp_path: Path) -> None:
    info = templates.render(lang, "zxz", tmp_path / "t")
    assert info.path == (tmp_path / "t").absolute() and info.source in info.files, info
    left = [str(f) for f in info.files if "{{" in f.read_text(encoding="utf-8")]
    assert not left, f"{lang}: placeholders left in {left}"
    text = info.source.read_text(encoding="utf-8")
    counts = {marker: text.count(marker) for pair in templates.REGIONS.values() for marker in pair}
    assert set(counts.values()) == {1}, f"{lang}: expected each marker once in {info.source.name}, got {counts}"
    quaternions = text.index(templates.QUATERNION_BEGIN_MARKER)
    assert text.index(templates.END_MARKER) < quaternions < text.index(templates.QUATERNION_END_MARKER), (
        f"{lang}: expected the quaternion region after the implementation's in {info.source.name}")
    assert "zxz" in text and "extrinsic proper Euler" in text and "a2 in [0, pi]" in text, (
        f"{lang}: the sequence, its kind and its ranges should be in {info.source.name}")
    assert (info.path / "README.md").is_file(), f"{lang}: no README.md in the template"
    assert info.check_args[-2:] == ("--seq", "zxz") and info.target.startswith("lib:" if lang == "c" else "exec:")


def _run(argv: list[str]) -> tuple[int, str]:
    out = io.StringIO()
    code = main(argv, console=Console(file=out, width=300))
    return code, out.getvalue()


def test_cli_writes_the_template_and_prints_its_commands(tmp_path: Path) -> None:
    dest = tmp_path / "mine"
    code, out = _run(["adapters", "template", "go", "--seq", "XYZ", "-o", str(dest)])
    info_path = dest.absolute()
    assert code == 0, f"exit {code}, expected 0: {out}"
    assert (info_path / "main.go").is_file() and 'seqImplemented = "XYZ"' in (info_path / "main.go").read_text()
    assert f"cd {info_path} && go build -o eulerlab-adapter ." in out, out
    assert f"eulerlab check exec:{info_path}/eulerlab-adapter --seq XYZ" in out, out


def test_cli_default_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    code, out = _run(["adapters", "template", "c"])
    assert code == 0 and (tmp_path / "eulerlab-c-ZYX" / "euler.c").is_file(), f"exit {code}: {out}"
    assert f"lib:{tmp_path}/eulerlab-c-ZYX/libeuler.so --seq ZYX" in out, out


@pytest.mark.parametrize("argv, message", [
    (["adapters", "template", "fortran"], "expected one of c, cpp, rust, javascript, typescript, java, go"),
    (["adapters", "template", "rust", "--seq", "XZ"], "expected one of XYZ, XZY"),
    (["adapters", "template", "rust", "--seq", "ZYY"], "expected one of XYZ, XZY"),
    (["adapters", "template"], "takes one language"),
    (["adapters", "template", "go", "rust"], "takes one language"),
    (["adapters", "list", "--seq", "ZYX"], "belong to `eulerlab adapters template LANG`"),
], ids=["unknown-language", "two-axis-seq", "bad-seq", "no-language", "two-languages", "seq-without-template"])
def test_cli_usage_errors(argv: list[str], message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                          capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    code = main(argv, console=Console(file=io.StringIO()))
    err = capsys.readouterr().err
    assert code == 2 and message in " ".join(err.split()), f"{argv}: exit {code}, stderr {err!r}; expected 2 and " \
                                                           f"{message!r}"
    assert not list(tmp_path.iterdir()), f"{argv}: a usage error wrote {list(tmp_path.iterdir())}"


@pytest.mark.parametrize("existing", ["non-empty folder", "file"])
def test_cli_refuses_to_overwrite(existing: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    dest = tmp_path / "taken"
    if existing == "file":
        dest.write_text("keep me")
    else:
        dest.mkdir()
        (dest / "main.go").write_text("keep me")
    code = main(["adapters", "template", "go", "-o", str(dest)], console=Console(file=io.StringIO()))
    err = " ".join(capsys.readouterr().err.split())
    assert code == 2 and ("not empty" in err if existing != "file" else "is a file" in err), (
        f"exit {code}, stderr {err!r}; expected 2 and a message that the {existing} is there")
    kept = dest.read_text() if existing == "file" else (dest / "main.go").read_text()
    assert kept == "keep me", f"the {existing} was overwritten: {kept[:80]!r}"


def test_fill_names_the_regions_it_knows(tmp_path: Path) -> None:
    info = templates.render("javascript", "ZYX", tmp_path / "t")
    before = info.source.read_text(encoding="utf-8")
    with pytest.raises(ValueError, match="unknown template region 'quaternions'; expected one of implementation, "
                                         "quaternion"):
        templates.fill(info.source, "x\n", region="quaternions")
    assert info.source.read_text(encoding="utf-8") == before, "a refused fill changed the file"
    templates.fill(info.source, "const QUATERNION_LAYOUT = \"wxyz\";\n", region="quaternion")
    after = info.source.read_text(encoding="utf-8")
    begin, end = (after.index(marker) for marker in templates.REGIONS["quaternion"])
    assert after[begin:end].splitlines()[1:] == ['const QUATERNION_LAYOUT = "wxyz";', "// "], after[begin:end]
    assert after.split(templates.QUATERNION_BEGIN_MARKER)[0] == before.split(templates.QUATERNION_BEGIN_MARKER)[0], (
        "filling the quaternion region changed the text before it")


def test_render_into_an_empty_folder(tmp_path: Path) -> None:
    info = templates.render("javascript", "ZYX", tmp_path)
    assert (tmp_path / "adapter.js").is_file() and info.build_steps == (), info


def test_the_readme_c_example_is_the_template_with_the_correct_body(tmp_path: Path) -> None:
    info = templates.render("c", "ZYX", tmp_path / "c")
    templates.fill(info.source, (BODIES / "c" / "correct.c").read_text(encoding="utf-8"))
    example = (Path(__file__).parents[1] / "examples" / "zyx.c").read_text(encoding="utf-8")
    body = example.split("\n", 2)[2]  # below its two-line note
    assert body == info.source.read_text(encoding="utf-8"), (
        "examples/zyx.c drifted from `eulerlab adapters template c` + tests/templates/c/correct.c: regenerate it")
