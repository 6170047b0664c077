"""``eulerlab fix``: eulerlab's algorithm written out for a target's convention, in Python, C, C++,
Rust, Java, Go, JavaScript or TypeScript, in the target's calling convention, passes every family of
the catalogue.

Every one of the 24 conventions is written and checked in each form (``make test-all``; ``make
test`` checks each language in one or two of its forms, on an intrinsic Tait-Bryan or an extrinsic
proper Euler sequence), and the
command is run on the repository's own examples: ``examples/my_euler.py``, the C library built
from ``examples/zyx.c`` and the program ``examples/zyx.js`` (with ``--lang``, for the languages that
have no example program).

The checks build a template's fix with the compiler its recipe runs, called directly with every
warning an error (``c++ -Wall -Wextra -Werror``, ``rustc -D warnings``, ``go vet``, ``javac
-Xlint:all -Werror``, ``tsc --noUnusedLocals --noUnusedParameters``); the command's tests build with
the recipe itself (CMake, Cargo, Maven, npm and tsc, go build). In ``make test-all`` the 24
conventions of a Java or TypeScript form are compiled in one process (``tests/builders/``), once a
session: a JVM's or tsc's start costs 2-3 s, a compile in a warm one 0.1-0.3 s.
"""

from __future__ import annotations

import io
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from rich.console import Console

from eulerlab.adapters import templates
from eulerlab.adapters.fixes import TEMPLATE_LANGUAGES, plan, template_body, write_c, write_python
from eulerlab.cli import main
from eulerlab.cli._check import _language
from eulerlab.conventions import SEQUENCES
from eulerlab.properties import CheckOptions, check, load_target
from tests._runs import REQUIRE_TOOLCHAINS, made_once, run_build, settle, shared_folder, toolchain

ROOT = Path(__file__).resolve().parents[1]
OPTIONS = CheckOptions(samples=1500, shrink_examples=20)
THREE_AXES = [s for s in SEQUENCES if len(s) == 3]
SAMPLE = ["ZYX", "yxy"]  # intrinsic Tait-Bryan of odd parity, extrinsic proper Euler
#: the forms a fix is written in: (language, degrees, batched, compose symbol, decompose symbol)
FORMS = {
    "python-batched": ("python", False, True, "compose", "decompose"),
    "python-scalar-degrees": ("python", True, False, "compose", "decompose"),
    "c-one-row": ("c", False, False, "compose", "decompose"),
    "c-batched-degrees-symbols": ("c", True, True, "to_matrix", "from_matrix"),
    "javascript": ("javascript", False, False, "compose", "decompose"),
    "javascript-degrees": ("javascript", True, False, "compose", "decompose"),
    **{f"{lang}{unit}": (lang, bool(unit), False, "compose", "decompose")
       for lang in ("cpp", "rust", "java", "go", "typescript") for unit in ("", "-degrees")},
}
CC = shutil.which("cc")
BUILDERS = Path(__file__).parent / "builders"
#: the tools the tests build and run a template language's fix with
TOOLS = {"cpp": ("c++",), "rust": ("rustc",), "java": ("javac", "java"), "go": ("go",), "javascript": ("node",),
         "typescript": ("node", "npm")}
JAVAC_FLAGS = ("--release", "17", "-Xlint:all", "-Werror")
TSC_FLAGS = ("--noUnusedLocals", "--noUnusedParameters")
#: a template's fix built alone: the steps, run in its folder (a "-o PATH" folder made first; TypeScript's
#: node_modules linked in)
DIRECT_BUILDS: dict[str, tuple[tuple[str, ...], ...]] = {
    "cpp": (("c++", "-std=c++17", "-O2", "-Wall", "-Wextra", "-Werror", "-o", "build/eulerlab-adapter", "main.cpp"),),
    "rust": (("rustc", "--edition", "2021", "-O", "-D", "warnings", "-o", "target/release/eulerlab-adapter",
              "src/main.rs"),),
    "java": (("javac", *JAVAC_FLAGS, "-d", "target/classes", "src/main/java/EulerlabAdapter.java"),),
    "go": (("go", "build", "-o", "eulerlab-adapter", "."), ("go", "vet", ".")),
    "javascript": (),
    "typescript": (("node", "node_modules/typescript/bin/tsc", *TSC_FLAGS),),
}
#: the languages whose 24 conventions of a form are compiled in one process in ``make test-all``
#: (tests/builders/: the same compiler and flags, one start)
BATCHED = ("java", "typescript")


#: the forms left out of ``make test``: one of the two of each compiled template language (a build
#: and a run of a JVM or tsc cost 1-4 CPU-s), radians and degrees taking turns
LATER = ("cpp-degrees", "rust", "java-degrees", "go", "typescript")
#: ``make test``'s share: each form once but LATER, the two sample conventions taking turns (each
#: language meets both)
QUICK = [pytest.param(SAMPLE[k % 2], form, id=f"{SAMPLE[k % 2]}-{form}")
         for k, form in enumerate(f for f in FORMS if f not in LATER)]
#: the rest, in ``make test-all``
REST = [pytest.param(seq, form, id=f"{seq}-{form}", marks=[pytest.mark.slow])
        for seq in THREE_AXES for form in FORMS if (seq, form) not in {(p.values[0], p.values[1]) for p in QUICK}]


def _written(tmp_path: Path, seq: str, form: str, builds: Builds, *,
             batch: bool = False) -> tuple[str, dict[str, object], bool]:
    """Write the fix of ``seq`` in ``form`` (and build it; ``batch``: Java and TypeScript with the other
    conventions of the form); (its spec, the load options, degrees)."""
    lang, degrees, batched, compose, decompose = FORMS[form]
    if lang == "python":
        path = tmp_path / "fixed.py"
        path.write_text(write_python(seq, degrees=degrees, batched=batched))
        return str(path), {}, degrees
    if lang in TEMPLATE_LANGUAGES:
        built = builds.batch(lang, seq, degrees) if batch and lang in BATCHED else \
            builds.one(lang, seq, degrees, tmp_path / lang)
        return built, {}, degrees
    _need("cc")
    assert CC is not None
    source, library = tmp_path / "fixed.c", tmp_path / "libfixed.so"
    source.write_text(write_c(seq, degrees=degrees, batched=batched, compose=compose, decompose=decompose))
    subprocess.run([CC, "-O2", "-shared", "-fPIC", "-Wall", "-Werror", "-o", str(library), str(source), "-lm"],
                   check=True)
    return f"lib:{library}", {"compose": compose, "decompose": decompose, "batched": batched}, degrees


def _need(*tools: str) -> None:
    """Skip (fail, under EULERLAB_REQUIRE_TOOLCHAINS) unless every one of ``tools`` is on PATH."""
    settle(toolchain("eulerlab fix", [tool for tool in tools if shutil.which(tool) is None]))


def _write(lang: str, seq: str, degrees: bool, folder: Path) -> templates.Template:
    """``lang``'s template for ``seq`` in ``folder``, its marked region filled with the fix."""
    info = templates.render(lang, seq, folder)
    templates.fill(info.source, template_body(lang, seq, degrees=degrees))
    return info


def _compile(lang: str, folders: list[Path], modules: Path | None) -> dict[Path, str]:
    """Build the filled templates of ``lang`` in ``folders`` (TypeScript's with the packages in
    ``modules``): each folder's compiler output where it failed, ``""`` where it built. Many Java or
    TypeScript folders are compiled in one process, the others one by one (:data:`DIRECT_BUILDS`)."""
    if modules is not None:
        for folder in folders:
            (folder / "node_modules").symlink_to(modules, target_is_directory=True)
    if lang not in BATCHED or len(folders) == 1:
        errors = {}
        for folder in folders:
            for step in DIRECT_BUILDS[lang]:
                if "-o" in step:
                    (folder / step[step.index("-o") + 1]).parent.mkdir(parents=True, exist_ok=True)
            errors[folder] = run_build(DIRECT_BUILDS[lang], folder, f"the {lang} fix").get("fail", "")
        return errors
    if lang == "java":
        pairs = [str(path) for folder in folders
                 for path in (folder / "target" / "classes", templates.describe(lang, "ZYX", folder).source)]
        command = ["java", str(BUILDERS / "JavacEach.java"), *JAVAC_FLAGS, "--", *pairs]
    else:
        assert modules is not None, "TypeScript is built with the template's packages"
        command = ["node", str(BUILDERS / "tsc_each.js"), str(modules / "typescript"), *map(str, folders)]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=600)
    whole = f"`{' '.join(command[:2])} ...` exited {proc.returncode}: {(proc.stdout + proc.stderr)[-3000:]}"
    if lang == "java":  # "=== STATUS SOURCE" and javac's output, a pair after the other
        parts = re.split(r"^=== (\d+) .*\n", proc.stdout, flags=re.MULTILINE)[1:]
        found = {folder: "" if status == "0" else text
                 for folder, status, text in zip(folders, parts[::2], parts[1::2])}
    else:
        found = {} if proc.returncode != 0 else {Path(name): text for name, text in json.loads(proc.stdout).items()}
    return {folder: found.get(folder, whole) for folder in folders}


class Builds:
    """Writes and builds the template languages' fixes (in a folder the xdist workers share): one
    alone, or a form's 24 conventions at once (Java and TypeScript in ``make test-all``), made once a
    session; TypeScript's packages are installed once a session (the template's ``npm install``)."""

    def __init__(self, root: Path):
        self.root = root

    def modules(self) -> Path:
        """The TypeScript template's ``node_modules``, installed once a session."""
        folder = self.root / "typescript-modules"
        settle(json.loads(made_once(self.root / "typescript-modules.json",
                                    lambda: json.dumps(self._install(folder)).encode())))
        return folder / "node_modules"

    @staticmethod
    def _install(folder: Path) -> dict[str, str]:
        info = templates.render("typescript", "ZYX", folder)
        install = tuple(step for step in info.build_steps if step[:2] == ("npm", "install"))
        assert install, f"expected `npm install` among the TypeScript recipe's steps, got {info.build_steps}"
        return run_build(install, folder, "the TypeScript fixes' packages")

    def one(self, lang: str, seq: str, degrees: bool, folder: Path) -> str:
        """The fix of ``seq`` written in ``folder`` and built alone; its target."""
        _need(*TOOLS[lang])
        modules = self.modules() if lang == "typescript" else None
        info = _write(lang, seq, degrees, folder)
        error = _compile(lang, [info.path], modules)[info.path]
        assert not error, f"the {lang} fix of {seq} should build without a warning, but: {error}"
        return info.target

    def batch(self, lang: str, seq: str, degrees: bool) -> str:
        """The fix of ``seq``, built with the 24 conventions of its form in one process; its target."""
        _need(*TOOLS[lang])
        modules = self.modules() if lang == "typescript" else None
        form = self.root / f"{lang}-{'degrees' if degrees else 'radians'}"
        folders = {s: form / f"{k:02d}-{s}" for k, s in enumerate(THREE_AXES)}  # (XYZ and xyz: one folder a case)

        def make() -> bytes:
            written = [_write(lang, s, degrees, folder).path for s, folder in folders.items()]
            errors = _compile(lang, written, modules)
            return json.dumps({s: errors[path] for s, path in zip(folders, written)}).encode()

        error = json.loads(made_once(form.with_name(form.name + ".json"), make))[seq]
        assert not error, f"the {lang} fix of {seq} should build without a warning, but: {error}"
        return templates.describe(lang, seq, folders[seq].absolute()).target


@pytest.fixture(scope="module")
def builds(tmp_path_factory: pytest.TempPathFactory) -> Builds:
    return Builds(shared_folder(tmp_path_factory, "eulerlab-fixes"))


def _assert_passes(spec: str, seq: str, options: dict[str, object], degrees: bool) -> None:
    with load_target(spec, seq=seq, **options) as target:  # type: ignore[arg-type]
        target.degrees = degrees
        report = check(target, [seq], OPTIONS)
    failed = [(r.name, r.severity, r.detail[:160]) for r in report.results if r.status != "pass" and r.status != "skip"]
    assert not failed and report.exit_code == 0, f"the fix of {seq} should pass every property, but: {failed}"
    assert {r.family for r in report.results if r.status == "pass"} == {
        "convention", "validity", "round-trip", "range", "uniqueness", "continuity", "robustness", "precision"}


@pytest.mark.parametrize("seq, form", QUICK)
def test_a_fix_passes_every_family(seq: str, form: str, tmp_path: Path, builds: Builds) -> None:
    spec, options, degrees = _written(tmp_path, seq, form, builds)
    _assert_passes(spec, seq, options, degrees)


@pytest.mark.parametrize("seq, form", REST)
def test_every_conventions_fix_passes_every_family(seq: str, form: str, tmp_path: Path, builds: Builds) -> None:
    spec, options, degrees = _written(tmp_path, seq, form, builds, batch=True)
    _assert_passes(spec, seq, options, degrees)


def _run(argv: list[str]) -> tuple[int, str]:
    buf = io.StringIO()
    code = main(argv, console=Console(file=buf, width=300))
    return code, " ".join(buf.getvalue().split())


def test_fix_of_the_python_example_writes_code_that_passes(tmp_path: Path) -> None:
    out = tmp_path / "mine.py"
    code, text = _run(["fix", str(ROOT / "examples" / "my_euler.py"), "-o", str(out)])
    assert code == 0 and "PASS: no check failed" in text, text
    assert f"check: eulerlab check {out}" in text, text
    with load_target(str(out), isolate=False) as written, load_target(str(ROOT / "examples" / "my_euler.py"),
                                                                      isolate=False) as original:
        assert (written.seq, written.degrees, written.batched) == (original.seq, original.degrees, original.batched), \
            "the fix keeps the example's convention, unit and calling form"


_QUATERNION_TARGET = """
import numpy as np
convention = {seq!r}
quaternion_layout = {layout!r}
degrees = {degrees!r}
batched = True
def from_quaternion(q):  # wrong everywhere: the fix replaces it
    return np.full((len(q), 3), 0.5)
"""


@pytest.mark.parametrize("seq, layout, degrees", [("ZYX", "wxyz", False), ("zxz", "xyzw", True)],
                         ids=["ZYX-wxyz-radians", "zxz-xyzw-degrees"])
def test_fix_of_a_quaternion_target_keeps_its_quaternion_functions(seq: str, layout: str, degrees: bool,
                                                                    tmp_path: Path) -> None:
    """The fix of a quaternion-only target offers from_quaternion and to_quaternion in its layout and
    unit (and compose and decompose beside them), and they pass the quaternion properties."""
    original = tmp_path / "mine.py"
    original.write_text(_QUATERNION_TARGET.format(seq=seq, layout=layout, degrees=degrees))
    out = tmp_path / "mine_fixed.py"
    code, text = _run(["fix", str(original), "-o", str(out)])
    assert code == 0 and "PASS: no check failed" in text, text
    with load_target(str(out), isolate=False) as written:
        offered = [w for w in ("compose", "decompose", "from_quaternion", "to_quaternion") if written.function(w)]
        assert offered == ["compose", "decompose", "from_quaternion", "to_quaternion"], offered
        assert (written.seq, written.quaternion_layout, written.degrees) == (seq, layout, degrees), (
            "the fix keeps the target's convention, layout and unit")
        report = check(written, options=CheckOptions(sweep=2000))
    ran = {r.name.partition("[")[0] for r in report.results if r.status == "pass"}
    assert {"quaternion-round-trip", "quaternion-norm", "to-quaternion-round-trip"} <= ran, sorted(ran)


def test_fix_of_a_program_with_quaternion_functions_says_they_are_not_written(tmp_path: Path) -> None:
    _need("node")
    program = tmp_path / "q.js"
    info = templates.render("javascript", "ZYX", tmp_path / "t")
    templates.fill(info.source, (ROOT / "tests" / "templates" / "javascript" / "correct_quaternion.js")
                   .read_text(encoding="utf-8"), region="quaternion")
    program.write_text(info.source.read_text(encoding="utf-8"))
    code, text = _run(["fix", f"exec:node {program}", "--seq", "ZYX", "--no-check", "-o", str(tmp_path / "out")])
    expected = "has quaternion functions; the JavaScript fix has compose and decompose only"
    assert code == 0 and expected in " ".join(text.split()), text


def test_fix_of_a_c_library_writes_c_that_passes(tmp_path: Path) -> None:
    _need("cc")
    assert CC is not None
    library = tmp_path / "libzyx.so"
    subprocess.run([CC, "-O2", "-shared", "-fPIC", "-o", str(library), str(ROOT / "examples" / "zyx.c"), "-lm"],
                   check=True)
    out = tmp_path / "zyx_fixed.c"
    code, text = _run(["fix", f"lib:{library}", "--seq", "ZYX", "-o", str(out)])
    assert code == 0 and "PASS: no check failed" in text, text
    assert f"eulerlab check lib:{tmp_path / 'libzyx_fixed.so'} --seq ZYX --compose compose --decompose decompose" \
        in text, text
    assert "void decompose(const double *in, double *out)" in out.read_text(), "one row per call, as the original"


def test_fix_of_a_javascript_program_writes_javascript_that_passes(tmp_path: Path) -> None:
    _need("node")
    out = tmp_path / "zyx_js"
    code, text = _run(["fix", f"exec:node {ROOT / 'examples' / 'zyx.js'}", "--seq", "ZYX", "-o", str(out)])
    assert code == 0 and "PASS: no check failed" in text, text
    assert f"eulerlab check exec:'node {out / 'adapter.js'}' --seq ZYX" in text, text


#: the languages with no example program: their fix of examples/zyx.js, built by the recipe (Go's
#: build is quick: make test's share; the others' take 2-9 s, in make test-all)
@pytest.mark.parametrize("lang", [pytest.param(lang, marks=[] if lang == "go" else [pytest.mark.slow])
                                  for lang in ("cpp", "rust", "java", "go", "typescript")])
def test_fix_with_lang_builds_the_template_by_its_recipe_and_it_passes(
        lang: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "zyx_fixed"
    info = templates.describe(lang, "ZYX", out)
    _need("node", *info.tools)
    code, text = _run(["fix", f"exec:node {ROOT / 'examples' / 'zyx.js'}", "--seq", "ZYX", "--lang", lang,
                       "-o", str(out)])
    err = " ".join(capsys.readouterr().err.split())
    if code == 2 and "`npm install" in err and not REQUIRE_TOOLCHAINS:
        pytest.skip(f"`npm install` failed (is the npm registry reachable?): {err}")
    assert code == 0 and "PASS: no check failed" in text, f"expected exit 0 and a pass, got {code}: {text} {err}"
    assert f"build: {info.build_command}" in text and f"check: {info.check_command}" in text, (
        f"expected the recipe's build ({info.build_command}) and the check ({info.check_command}), got: {text}")
    assert template_body(lang, "ZYX") in info.source.read_text(), f"expected the fix in {info.source}"


def _fake_tools(folder: Path, **scripts: str) -> str:
    """A PATH of one folder holding executables named as ``scripts`` says (shell text each)."""
    folder.mkdir()
    for name, script in scripts.items():
        (folder / name).write_text(f"#!/bin/sh\n{script}\n")
        (folder / name).chmod(0o755)
    return str(folder)


@pytest.mark.parametrize("tools, argv, fragment", [
    ({}, ["--lang", "rust"], "cargo not on PATH: the Rust fix is built and run with cargo; install what is missing, "
                             "or pass --no-check to write it only (nothing was written)"),
    ({"go": "echo 'go: the build broke here' >&2; exit 3"}, ["--lang", "go"],
     "`go build -o eulerlab-adapter .` exited 3 building {out}, expected 0: go: the build broke here"),
], ids=["tool-missing", "build-fails"])
def test_fix_says_why_it_cannot_build(tools: dict[str, str], argv: list[str], fragment: str, tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    """A Python target (loaded without PATH) fixed in a language whose tool is missing or fails."""
    monkeypatch.setenv("PATH", _fake_tools(tmp_path / "bin", **tools))
    out = tmp_path / "fixed"
    code = main(["fix", str(ROOT / "examples" / "my_euler.py"), *argv, "-o", str(out)])
    err = " ".join(capsys.readouterr().err.split())
    expected = fragment.format(out=out.absolute())
    assert code == 2 and expected in err, f"expected exit 2 and {expected!r}, got {code}: {err}"
    assert out.exists() == bool(tools), "written where the build was tried, not where a tool is missing"


def test_fix_without_check_writes_the_template_and_needs_no_tool(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("PATH", _fake_tools(tmp_path / "bin"))
    monkeypatch.chdir(tmp_path)
    code, text = _run(["fix", str(ROOT / "examples" / "my_euler.py"), "--lang", "rust", "--no-check"])
    info = templates.describe("rust", "ZYX", tmp_path / "my_euler_fixed_rust")
    assert code == 0, f"expected exit 0, got {code}: {text} {capsys.readouterr().err}"
    assert template_body("rust", "ZYX") in info.source.read_text(), f"expected the fix in {info.source}"
    assert f"build: {info.build_command}" in text and f"check: {info.check_command}" in text, text


@pytest.mark.parametrize("command, lang", [
    ("node zyx.js", "javascript"), ("./run.mjs", "javascript"), ("node project/dist/adapter.js", "typescript"),
    ("node adapter.ts", "typescript"), ("npx tsx adapter.ts", "typescript"), ("ts-node src/adapter.ts", "typescript"),
    ("java -cp target/classes EulerlabAdapter", "java"), ("go run .", "go"), ("cargo run --release", "rust"),
], ids=["node", "js-file", "compiled-typescript", "node-ts-file", "npx-tsx", "ts-node", "java", "go-run", "cargo-run"])
def test_the_language_of_a_program_is_told_from_its_command(command: str, lang: str, tmp_path: Path,
                                                            monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "project").mkdir()
    (tmp_path / "project" / "tsconfig.json").write_text("{}")  # project/dist/adapter.js is its tsc's output
    got = _language(f"exec:{command}")
    assert got == lang, f"exec:{command}: expected {lang}, got {got}"


@pytest.mark.parametrize("command", ["./eulerlab-adapter", "python3 adapter.py", "cargo build", "go test ./..."],
                         ids=["binary", "python-program", "cargo-build", "go-test"])
def test_a_program_whose_command_does_not_tell_its_language_is_refused(command: str) -> None:
    with pytest.raises(ValueError) as caught:
        _language(f"exec:{command}")
    expected = "pass --lang, one of python, c, cpp, rust, java, go, javascript, typescript"
    assert expected in str(caught.value) and command in str(caught.value), (
        f"exec:{command}: expected a message naming it and {expected!r}, got {caught.value}")


@pytest.mark.parametrize("argv, fragment", [
    (["fix", "exec:./eulerlab-adapter"], "pass --lang, one of python, c, cpp, rust, java, go, javascript, "
                                         "typescript"),
    (["fix", "eulerlab", "--seq", "XZ"], "writes three-axis conventions; 'XZ' has 2 axes"),
    (["fix", "lib:./libeuler.so", "--compose", "2bad"], "--compose: '2bad' is not a C identifier"),
], ids=["exec-without-lang", "two-axis", "bad-symbol"])
def test_fix_refuses_what_it_cannot_write(argv: list[str], fragment: str, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    code = main(argv)
    err = " ".join(capsys.readouterr().err.split())
    assert code == 2 and fragment in err, f"expected exit 2 and {fragment!r}, got {code}: {err}"


def test_the_plan_reads_entries_of_r_and_writes_products_of_sines() -> None:
    """ZYX's canonical entries are R's, permuted and signed; its compose is the textbook matrix."""
    p = plan("ZYX")
    assert p.entries["m00"] == "r22" and p.entries["m02"] == "-r20" and p.negate_third
    assert p.compose[6] == "-(s2)" and p.angles == (0, 1, 2) and p.out == ("b1", "b2", "b3")
    assert plan("xyz").out == ("b3", "b2", "b1"), "extrinsic: the outputs in reversed order"
