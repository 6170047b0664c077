"""``eulerlab fix``: eulerlab's algorithm written out for a target's convention, in Python, C or
JavaScript, in the target's calling convention, passes every family of the catalogue.

Every one of the 24 conventions is written and checked in each form (``make test-all``; ``make
test`` checks each form once, on an intrinsic Tait-Bryan or an extrinsic proper Euler sequence), and the
command is run on the repository's own examples: ``examples/my_euler.py``, the C library built
from ``examples/zyx.c`` and the program ``examples/zyx.js``.
"""

from __future__ import annotations

import io
import os
import shutil
import subprocess
from pathlib import Path

import pytest
from rich.console import Console

from eulerlab.adapters import templates
from eulerlab.adapters.fixes import javascript_body, plan, write_c, write_python
from eulerlab.cli import main
from eulerlab.conventions import SEQUENCES
from eulerlab.properties import CheckOptions, check, load_target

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
}
CC = shutil.which("cc")
NODE = shutil.which("node")


#: ``make test``'s share: each form once, the two sample conventions taking turns (each language meets both)
QUICK = [pytest.param(SAMPLE[k % 2], form, id=f"{SAMPLE[k % 2]}-{form}") for k, form in enumerate(FORMS)]
#: the rest, in ``make test-all``
REST = [pytest.param(seq, form, id=f"{seq}-{form}", marks=[pytest.mark.slow])
        for seq in THREE_AXES for form in FORMS if (seq, form) not in {(p.values[0], p.values[1]) for p in QUICK}]


def _written(tmp_path: Path, seq: str, form: str) -> tuple[str, dict[str, object], bool]:
    """Write the fix of ``seq`` in ``form``; (its spec, the load options, degrees)."""
    lang, degrees, batched, compose, decompose = FORMS[form]
    if lang == "python":
        path = tmp_path / "fixed.py"
        path.write_text(write_python(seq, degrees=degrees, batched=batched))
        return str(path), {}, degrees
    if lang == "javascript":
        _need("node", NODE)
        info = templates.render("javascript", seq, tmp_path / "js")
        templates.fill(info.source, javascript_body(seq, degrees=degrees))
        return info.target, {}, degrees
    _need("cc", CC)
    source, library = tmp_path / "fixed.c", tmp_path / "libfixed.so"
    source.write_text(write_c(seq, degrees=degrees, batched=batched, compose=compose, decompose=decompose))
    subprocess.run([CC, "-O2", "-shared", "-fPIC", "-Wall", "-Werror", "-o", str(library), str(source), "-lm"],
                   check=True)
    return f"lib:{library}", {"compose": compose, "decompose": decompose, "batched": batched}, degrees


def _need(tool: str, path: str | None) -> None:
    if path is None:
        if os.environ.get("EULERLAB_REQUIRE_TOOLCHAINS"):
            pytest.fail(f"EULERLAB_REQUIRE_TOOLCHAINS is set but {tool} is not on PATH")
        pytest.skip(f"no {tool} on PATH")


def _assert_passes(spec: str, seq: str, options: dict[str, object], degrees: bool) -> None:
    with load_target(spec, seq=seq, **options) as target:  # type: ignore[arg-type]
        target.degrees = degrees
        report = check(target, [seq], OPTIONS)
    failed = [(r.name, r.severity, r.detail[:160]) for r in report.results if r.status != "pass" and r.status != "skip"]
    assert not failed and report.exit_code == 0, f"the fix of {seq} should pass every property, but: {failed}"
    assert {r.family for r in report.results if r.status == "pass"} == {
        "convention", "validity", "round-trip", "range", "uniqueness", "continuity", "robustness", "precision"}


@pytest.mark.parametrize("seq, form", QUICK)
def test_a_fix_passes_every_family(seq: str, form: str, tmp_path: Path) -> None:
    spec, options, degrees = _written(tmp_path, seq, form)
    _assert_passes(spec, seq, options, degrees)


@pytest.mark.parametrize("seq, form", REST)
def test_every_conventions_fix_passes_every_family(seq: str, form: str, tmp_path: Path) -> None:
    spec, options, degrees = _written(tmp_path, seq, form)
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


def test_fix_of_a_c_library_writes_c_that_passes(tmp_path: Path) -> None:
    _need("cc", CC)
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
    _need("node", NODE)
    out = tmp_path / "zyx_js"
    code, text = _run(["fix", f"exec:node {ROOT / 'examples' / 'zyx.js'}", "--seq", "ZYX", "-o", str(out)])
    assert code == 0 and "PASS: no check failed" in text, text
    assert f"eulerlab check exec:'node {out / 'adapter.js'}' --seq ZYX" in text, text


@pytest.mark.parametrize("argv, fragment", [
    (["fix", "exec:./eulerlab-adapter"], "pass --lang (python, c or javascript"),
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
